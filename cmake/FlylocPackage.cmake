# make package: flyloc_<version>_amd64.deb, everything `cmake --install` installs (CPack; every
# subdirectory's install rules included), under /usr (docs/packaging.md).
# Dependencies are computed, not kept here: dpkg-shlibdeps finds the CLI's shared libraries'
# packages; the packages whose files the CLI reads at run time (Depends) and the libraries a
# consumer of the headers and static libraries needs (Recommends) are groups of the one package
# list, scripts/install-deps.sh.
set(FLYLOC_PACKAGE_MAINTAINER "flyloc maintainers <flyloc@example.org>" CACHE STRING
    "The Maintainer field of the Debian package (and its changelog's signature)")

function(flyloc_deps_group group out)
  execute_process(COMMAND ${PROJECT_SOURCE_DIR}/scripts/install-deps.sh --list ${group}
                  OUTPUT_VARIABLE _list RESULT_VARIABLE _rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "scripts/install-deps.sh --list ${group} failed")
  endif()
  string(REPLACE "\n" ", " _list "${_list}")
  set(${out} "${_list}" PARENT_SCOPE)
endfunction()
flyloc_deps_group(runtime _runtime)
flyloc_deps_group(dev _dev)

# Debian wants a changelog and a copyright file in /usr/share/doc/flyloc; only the package gets
# them (component deb, left out of a plain `cmake --install`). A native package (no Debian
# revision): the changelog is changelog.gz, compressed without a timestamp.
string(TIMESTAMP FLYLOC_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)  # honours SOURCE_DATE_EPOCH
configure_file(${PROJECT_SOURCE_DIR}/cmake/debian/changelog.in ${PROJECT_BINARY_DIR}/debian/changelog @ONLY)
execute_process(COMMAND gzip -9n -c ${PROJECT_BINARY_DIR}/debian/changelog
                OUTPUT_FILE ${PROJECT_BINARY_DIR}/debian/changelog.gz RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "gzip of debian/changelog failed")
endif()
install(FILES ${PROJECT_SOURCE_DIR}/cmake/debian/copyright ${PROJECT_BINARY_DIR}/debian/changelog.gz
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT deb EXCLUDE_FROM_ALL)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME flyloc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${FLYLOC_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
# The long description, in lines Debian keeps under 80 characters.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "flyloc estimates the position and velocity of a moving person, vehicle or
animal, with an honest error bar, from one camera on a flying drone (Yow & Kim
2020, corrected and extended). This package has the flyloc command (localize,
simulate, render, calibrate, eval, report, mission) with its man pages and bash
completion, and the library: static archives, headers, a CMake package and a
pkg-config file.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # flyloc_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${_runtime}")  # dpkg-shlibdeps' list is added to it
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "${_dev}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)  # the CLI; static archives are never stripped by CMake
# The whole project, then the Debian-only files.
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};flyloc;ALL;/" "${PROJECT_BINARY_DIR};flyloc;deb;/")
# make package_source must not pack build folders or the repository.
set(CPACK_SOURCE_IGNORE_FILES "/\\\\.git/" "/build[^/]*/")
include(CPack)
