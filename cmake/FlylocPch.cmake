# Precompiled headers (FLYLOC_PCH, on by default). Nearly every translation unit includes Eigen
# (flyloc/core/types.hpp) and a wide slice of the standard library, and every test GoogleTest:
# parsing them was about 60 % of a test TU's compile time. Each is parsed once per build instead:
# every library module reuses flyloc_core's PCH, every test executable the one of
# flyloc_test_pch, a target with the tests' flags (REUSE_FROM needs the same PIC/PIE kind and the
# same definitions where the headers read them; gcc's -Winvalid-pch, which CMake adds, warns if not).
# The PCH makes its headers visible in every TU, so a missing #include of one of them compiles
# here: -DFLYLOC_PCH=OFF builds without it.
option(FLYLOC_PCH "Precompiled headers for the library modules and the tests (cmake/FlylocPch.cmake)" ON)

# What the library's public headers and most sources include.
set(FLYLOC_PCH_LIBRARY_HEADERS
    <algorithm> <array> <cmath> <cstddef> <cstdint> <functional> <limits> <map> <memory>
    <optional> <span> <string> <string_view> <utility> <vector>
    <Eigen/Core> <Eigen/Geometry>)
# The tests also include these, nearly all of them GoogleTest.
set(FLYLOC_PCH_TEST_HEADERS ${FLYLOC_PCH_LIBRARY_HEADERS}
    <filesystem> <fstream> <random> <sstream> <gtest/gtest.h>)

# Called by flyloc_module(): flyloc_core owns the library PCH, the other modules reuse it.
function(flyloc_module_pch target)
  if(NOT FLYLOC_PCH)
    return()
  endif()
  if(target STREQUAL "flyloc_core")
    target_precompile_headers(flyloc_core PRIVATE ${FLYLOC_PCH_LIBRARY_HEADERS})
  else()
    target_precompile_headers(${target} REUSE_FROM flyloc_core)
  endif()
endfunction()

# Called by flyloc_test(): the first call makes flyloc_test_pch, an empty executable (gtest_main's
# main) compiled as the tests are, and every test executable reuses its PCH.
function(flyloc_test_pch target)
  if(NOT FLYLOC_PCH)
    return()
  endif()
  if(NOT TARGET flyloc_test_pch)
    set(_src ${PROJECT_BINARY_DIR}/tests/flyloc_test_pch.cpp)
    file(WRITE ${_src} "// The owner of the tests' precompiled header (cmake/FlylocPch.cmake).\n")
    add_executable(flyloc_test_pch EXCLUDE_FROM_ALL ${_src})
    target_link_libraries(flyloc_test_pch PRIVATE Eigen3::Eigen GTest::gtest GTest::gtest_main GTest::gmock)
    flyloc_set_warnings(flyloc_test_pch)
    target_precompile_headers(flyloc_test_pch PRIVATE ${FLYLOC_PCH_TEST_HEADERS})
  endif()
  target_precompile_headers(${target} REUSE_FROM flyloc_test_pch)
endfunction()
