# Makes the imported target GeographicLib::GeographicLib, however GeographicLib was installed:
# upstream's CMake package defines it; Debian ships only a find module that sets variables (and an
# absolute library path in geodesy's link interface would tie the installed flyloc package to one
# machine's layout). Used by the build and, installed beside flylocConfig.cmake, by consumers.
if(NOT TARGET GeographicLib::GeographicLib)
  find_package(GeographicLib CONFIG QUIET)
endif()
if(NOT TARGET GeographicLib::GeographicLib)
  find_library(FLYLOC_GEOGRAPHICLIB_LIBRARY NAMES GeographicLib)
  find_path(FLYLOC_GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Config.h)
  if(FLYLOC_GEOGRAPHICLIB_LIBRARY AND FLYLOC_GEOGRAPHICLIB_INCLUDE_DIR)
    add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
    set_target_properties(GeographicLib::GeographicLib PROPERTIES
      IMPORTED_LOCATION "${FLYLOC_GEOGRAPHICLIB_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${FLYLOC_GEOGRAPHICLIB_INCLUDE_DIR}")
  endif()
endif()
if(TARGET GeographicLib::GeographicLib)
  set(GeographicLib_FOUND TRUE)
else()
  set(GeographicLib_FOUND FALSE)
endif()
