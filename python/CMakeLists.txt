# The flyloc Python module (docs/python.md): the package folder flyloc/ in this build folder holds
# __init__.py, the type stub, py.typed and the compiled _flyloc extension, so that
# PYTHONPATH=<build>/python python3 -c "import flyloc" works without installing.
set(FLYLOC_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where `install` puts the flyloc package, relative to CMAKE_INSTALL_PREFIX (Debian's path for /usr)")

file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimization (the libraries are not LTO objects, and lto-wrapper warns
# without make's jobserver) and no strip (packaging strips).
pybind11_add_module(_flyloc NO_EXTRAS ${_sources})
target_link_libraries(_flyloc PRIVATE flyloc::io flyloc::pipeline flyloc::detection flyloc::report flyloc::eval flyloc::sim flyloc::estimation flyloc::flightlog
                      flyloc::geodesy flyloc::core fmt::fmt)
flyloc_set_warnings(_flyloc)
if(FLYLOC_PCH)  # pybind11 in every file (cmake/FlylocPch.cmake)
  target_precompile_headers(_flyloc PRIVATE ${FLYLOC_PCH_LIBRARY_HEADERS} <pybind11/pybind11.h> <pybind11/numpy.h>
                                            <pybind11/stl.h> <fmt/format.h>)
endif()
target_compile_definitions(_flyloc PRIVATE FLYLOC_VERSION="${PROJECT_VERSION}")
set(_package_dir ${CMAKE_CURRENT_BINARY_DIR}/flyloc)
set_target_properties(_flyloc PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_package_dir})

set(_package_files __init__.py _flyloc.pyi py.typed)
foreach(_f IN LISTS _package_files)
  configure_file(flyloc/${_f} ${_package_dir}/${_f} COPYONLY)  # copied again when it changes
  list(APPEND _installed ${CMAKE_CURRENT_SOURCE_DIR}/flyloc/${_f})
endforeach()
install(TARGETS _flyloc LIBRARY DESTINATION ${FLYLOC_PYTHON_INSTALL_DIR}/flyloc)
install(FILES ${_installed} DESTINATION ${FLYLOC_PYTHON_INSTALL_DIR}/flyloc)

if(FLYLOC_BUILD_TESTS)
  # The pytest suite (python/tests/), on the package in the build folder and the CLI beside it;
  # test_install.py installs the build into a scratch prefix with this cmake. No .pyc or pytest
  # cache is written into the source tree.
  add_test(NAME python
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR} PYTHONDONTWRITEBYTECODE=1
                   FLYLOC_BINARY=$<TARGET_FILE:flyloc> FLYLOC_CMAKE=${CMAKE_COMMAND} FLYLOC_BUILD_DIR=${CMAKE_BINARY_DIR}
                   FLYLOC_PYTHON_INSTALL_DIR=${FLYLOC_PYTHON_INSTALL_DIR} FLYLOC_FLIGHTLOGS_DIR=${FLYLOC_FLIGHTLOGS_DIR}
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python PROPERTIES LABELS python TIMEOUT 600)
endif()
