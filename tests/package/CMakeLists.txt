# Packaging as code (docs/packaging.md; label package, in `make test`). Each test works in its own
# folder under this build folder and needs the whole build (the library, the CLI, its man pages and
# completion); they run one at a time (both install the build tree).
# Not in sanitizer or fuzzing builds: their archives need the sanitizer runtime at every link (the
# consumer has none), and nobody packages them.
if(NOT FLYLOC_MAN_PAGES OR FLYLOC_SANITIZE OR FLYLOC_FUZZ)
  return()  # without man pages the installed tree has none to check
endif()
get_property(_modules GLOBAL PROPERTY FLYLOC_MODULES)
list(JOIN _modules " " _modules)

# cmake --install into a temporary prefix; examples/consumer built against it with find_package,
# and its main.cpp again with pkg-config; both run on a simulated flight, answer checked against
# the truth.
add_test(NAME package_install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install_consumer ${CMAKE_INSTALL_LIBDIR} "${_modules}"
                 ${PROJECT_VERSION})
set_tests_properties(package_install_consumer PROPERTIES LABELS package TIMEOUT 300
                     RESOURCE_LOCK flyloc_install)

# cpack builds the .deb (what `make package` does, into this folder), then its contents, man
# pages, completion and lintian are checked.
add_test(NAME package_deb_build
         COMMAND ${CMAKE_CPACK_COMMAND} -G DEB --config ${PROJECT_BINARY_DIR}/CPackConfig.cmake
                 -B ${CMAKE_CURRENT_BINARY_DIR}/deb)
set_tests_properties(package_deb_build PROPERTIES LABELS package TIMEOUT 300 FIXTURES_SETUP flyloc_deb
                     RESOURCE_LOCK flyloc_install)
add_test(NAME package_deb_contents
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_contents.sh ${CMAKE_CURRENT_BINARY_DIR}/deb ${PROJECT_VERSION}
                 "$<$<BOOL:${FLYLOC_PYTHON}>:${Python3_EXECUTABLE}>")
set_tests_properties(package_deb_contents PROPERTIES LABELS package TIMEOUT 300 FIXTURES_REQUIRED flyloc_deb)
