cmake_minimum_required(VERSION 3.25)
project(flyloc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Moving-object localization from a single flying camera")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLYLOC_BUILD_TESTS "Build the tests" ON)
option(FLYLOC_BUILD_BENCHMARKS "Build the benchmarks" ON)
set(FLYLOC_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined (empty: none)")
option(FLYLOC_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see make fuzz)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
# Libraries in lib/<multiarch triplet> on Debian whatever the prefix (GNUInstallDirs does so only
# for /usr): the .deb made from any build tree then has them, the CMake package and flyloc.pc
# where Debian puts them (lintian: pkg-config-unavailable-for-cross-compilation); CMake and
# pkg-config search there. -DCMAKE_INSTALL_LIBDIR=lib overrides it.
if(CMAKE_LIBRARY_ARCHITECTURE AND NOT DEFINED CACHE{CMAKE_INSTALL_LIBDIR})
  set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "Object code libraries (LIBDIR)")
endif()
include(GNUInstallDirs)  # before the modules: their installed include folder
include(FlylocWarnings)
include(FlylocModule)
include(FlylocPch)  # option FLYLOC_PCH
include(FlylocPython)  # option FLYLOC_PYTHON; before the libraries: they need -fPIC for it

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs videoio video objdetect dnn)
include(FlylocGeographicLib)  # GeographicLib::GeographicLib (Debian has no CMake package for it)
if(NOT GeographicLib_FOUND)
  message(FATAL_ERROR "GeographicLib not found: scripts/install-deps.sh installs libgeographiclib-dev")
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math (chi-square tails)

if(FLYLOC_SANITIZE)
  # -fno-sanitize-recover=all: every finding aborts the program (UBSan would otherwise print and
  # carry on, and no test could fail on undefined behaviour).
  add_compile_options(-fsanitize=${FLYLOC_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FLYLOC_SANITIZE} -fno-sanitize-recover=all)
endif()

# Fuzzing (fuzz/README.md): every library instrumented for libFuzzer, ASan and UBSan; the fuzz
# targets add -fsanitize=fuzzer. Asserts stay on (no NDEBUG with the RelWithDebInfo flags make fuzz sets).
if(FLYLOC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FLYLOC_FUZZ needs clang (CXX=clang++): libFuzzer comes with clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

# Modules, dependencies pointing one way (docs/architecture in README).
add_subdirectory(src/core)
add_subdirectory(src/geometry)
add_subdirectory(src/geodesy)
add_subdirectory(src/estimation)
add_subdirectory(src/sim)
add_subdirectory(src/render)
add_subdirectory(src/detection)
add_subdirectory(src/calibration)
add_subdirectory(src/tracking)
add_subdirectory(src/pipeline)
add_subdirectory(src/io)
add_subdirectory(src/mission)
add_subdirectory(src/report)
add_subdirectory(src/eval)
add_subdirectory(src/mavlink)
add_subdirectory(src/vehicle)
add_subdirectory(src/flightlog)
add_subdirectory(apps/flyloc)
# Installs and exports every module flyloc_module() made (docs/packaging.md).
include(FlylocInstall)

if(FLYLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(FLYLOC_PYTHON)
  add_subdirectory(python)  # after enable_testing: it adds the pytest suite
endif()

if(FLYLOC_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FLYLOC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# make package: the Debian package of everything installed (CPack; docs/packaging.md). Last, so
# that it sees every install rule.
include(FlylocPackage)
