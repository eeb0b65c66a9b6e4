# What `cmake --install` puts where (docs/packaging.md): the module libraries and the umbrella
# target flyloc::flyloc, exported for find_package(flyloc CONFIG); the public headers; flyloc.pc;
# the documentation. The CLI, its man pages and its bash completion install from apps/flyloc.
# Included after every module's add_subdirectory: the modules come from the FLYLOC_MODULES
# property that flyloc_module() fills, so a new module needs no change here.
include(CMakePackageConfigHelpers)

get_property(_flyloc_modules GLOBAL PROPERTY FLYLOC_MODULES)

# Each module's flyloc modules (public and private: the libraries are static, so a consumer links
# both) and its other link items.
foreach(_m IN LISTS _flyloc_modules)
  get_target_property(_items flyloc_${_m} LINK_LIBRARIES)
  set(_flyloc_deps_${_m} "")
  foreach(_item IN LISTS _items)
    if(_item MATCHES "^flyloc::(.+)$")
      list(APPEND _flyloc_deps_${_m} ${CMAKE_MATCH_1})
    elseif(_item)
      list(APPEND _flyloc_external ${_item})
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES _flyloc_external)

# Link order for flyloc.pc (a static library must come before the libraries it uses): repeatedly
# take a module that no remaining module depends on. The module graph is acyclic
# (docs/architecture.md), so every round takes one.
set(_remaining ${_flyloc_modules})
set(FLYLOC_LINK_ORDER "")
while(_remaining)
  set(_taken "")
  foreach(_m IN LISTS _remaining)
    set(_needed FALSE)
    foreach(_other IN LISTS _remaining)
      if(${_m} IN_LIST _flyloc_deps_${_other})
        set(_needed TRUE)
        break()
      endif()
    endforeach()
    if(NOT _needed)
      set(_taken ${_m})
      break()
    endif()
  endforeach()
  if(NOT _taken)
    message(FATAL_ERROR "flyloc modules depend on each other in a cycle: ${_remaining}")
  endif()
  list(APPEND FLYLOC_LINK_ORDER ${_taken})
  list(REMOVE_ITEM _remaining ${_taken})
endwhile()

# The external link items, as a consumer finds them: find_dependency() in flylocConfig.cmake and
# the pkg-config names in flyloc.pc. Libraries in Requires, not Requires.private: the modules are
# static archives, so their users link what they link (pkg-config --libs leaves out
# Requires.private). Header-only libraries used only inside the modules go to Requires.private
# (nlohmann_json) or nowhere (Boost has no .pc). A new dependency stops the configure here until it
# is added to this table.
set(_flyloc_find_deps "")
set(_flyloc_pc_requires "")
set(_flyloc_pc_requires_private "")
set(_flyloc_opencv_components "")
foreach(_item IN LISTS _flyloc_external)
  if(_item STREQUAL "Eigen3::Eigen")
    list(APPEND _flyloc_find_deps "find_dependency(Eigen3 3.4 NO_MODULE)")
    list(APPEND _flyloc_pc_requires eigen3)
  elseif(_item MATCHES "^opencv_(.+)$")
    list(APPEND _flyloc_opencv_components ${CMAKE_MATCH_1})
    list(APPEND _flyloc_pc_requires opencv4)
  elseif(_item STREQUAL "fmt::fmt")
    list(APPEND _flyloc_find_deps "find_dependency(fmt)")
    list(APPEND _flyloc_pc_requires fmt)
  elseif(_item STREQUAL "GeographicLib::GeographicLib")
    # Not find_dependency: Debian has no GeographicLib CMake package (FlylocGeographicLib.cmake).
    list(APPEND _flyloc_find_deps "include(\"\${CMAKE_CURRENT_LIST_DIR}/FlylocGeographicLib.cmake\")"
         "if(NOT GeographicLib_FOUND)\n  set(flyloc_FOUND FALSE)\n  set(flyloc_NOT_FOUND_MESSAGE \"flyloc needs GeographicLib (libgeographiclib-dev)\")\n  return()\nendif()")
    list(APPEND _flyloc_pc_requires geographiclib)
  elseif(_item STREQUAL "nlohmann_json::nlohmann_json")
    list(APPEND _flyloc_find_deps "find_dependency(nlohmann_json 3.10)")
    list(APPEND _flyloc_pc_requires_private nlohmann_json)
  elseif(_item STREQUAL "Boost::headers")
    list(APPEND _flyloc_find_deps "find_dependency(Boost 1.74)")
  else()
    message(FATAL_ERROR "cmake/FlylocInstall.cmake: a flyloc module links '${_item}', which the installed "
                        "package does not know how to find: add it to the table there")
  endif()
endforeach()
if(_flyloc_opencv_components)
  list(REMOVE_DUPLICATES _flyloc_opencv_components)
  list(JOIN _flyloc_opencv_components " " _c)
  list(APPEND _flyloc_find_deps "find_dependency(OpenCV 4 COMPONENTS ${_c})")
endif()
list(REMOVE_DUPLICATES _flyloc_find_deps)
list(REMOVE_DUPLICATES _flyloc_pc_requires)
list(JOIN _flyloc_find_deps "\n" FLYLOC_FIND_DEPENDENCIES)
list(JOIN _flyloc_pc_requires " " FLYLOC_PC_REQUIRES)
list(JOIN _flyloc_pc_requires_private " " FLYLOC_PC_REQUIRES_PRIVATE)

# flyloc::flyloc: every module.
add_library(flyloc_all INTERFACE)
add_library(flyloc::flyloc ALIAS flyloc_all)
set_target_properties(flyloc_all PROPERTIES EXPORT_NAME flyloc)
set(_flyloc_targets "")
foreach(_m IN LISTS _flyloc_modules)
  target_link_libraries(flyloc_all INTERFACE flyloc::${_m})
  list(APPEND _flyloc_targets flyloc_${_m})
endforeach()

set(FLYLOC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/flyloc)
install(TARGETS ${_flyloc_targets} flyloc_all EXPORT flylocTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT flylocTargets NAMESPACE flyloc:: DESTINATION ${FLYLOC_CMAKE_DIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/flyloc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

list(JOIN _flyloc_modules " " FLYLOC_MODULE_NAMES)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/flylocConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/flylocConfig.cmake INSTALL_DESTINATION ${FLYLOC_CMAKE_DIR})
# 0.x: a minor version may break the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flylocConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/flylocConfig.cmake ${PROJECT_BINARY_DIR}/flylocConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FlylocGeographicLib.cmake
        DESTINATION ${FLYLOC_CMAKE_DIR})

# flyloc.pc, relocatable: the prefix is found from the file's own folder, so the same file works
# in /usr, /usr/local or the test's temporary prefix.
set(_pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH FLYLOC_PC_PREFIX_FROM_PCDIR /${_pcdir} /)
string(REGEX REPLACE "/$" "" FLYLOC_PC_PREFIX_FROM_PCDIR "${FLYLOC_PC_PREFIX_FROM_PCDIR}")
list(TRANSFORM FLYLOC_LINK_ORDER PREPEND "-lflyloc_" OUTPUT_VARIABLE _libs)
list(JOIN _libs " " FLYLOC_PC_LIBS)
configure_file(${PROJECT_SOURCE_DIR}/cmake/flyloc.pc.in ${PROJECT_BINARY_DIR}/flyloc.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/flyloc.pc DESTINATION ${_pcdir})

# The documentation, laid out as in the repository so that README's links resolve.
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
