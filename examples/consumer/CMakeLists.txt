# A project outside flyloc's tree that uses an installed flyloc (docs/packaging.md):
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<flyloc's prefix>
# tests/package/install_consumer.sh builds it against a temporary install.
cmake_minimum_required(VERSION 3.25)
project(flyloc_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)  # flyloc's headers are C++20
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(flyloc CONFIG REQUIRED)

add_executable(flyloc_consumer main.cpp)
# flyloc::flyloc is every module; flyloc::io and flyloc::pipeline would do as well.
target_link_libraries(flyloc_consumer PRIVATE flyloc::flyloc)
