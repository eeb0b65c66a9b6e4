# The Ceres peer (ceres_peer_bench.cpp) is a benchmark-only dependency: nothing else links it.
find_package(Ceres REQUIRED)
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(_benches)
  # No benchmark_main: ceres_peer_bench.cpp has main() (the agreement check and the ratio).
  add_executable(flyloc_bench ${_benches})
  target_link_libraries(flyloc_bench PRIVATE flyloc::estimation flyloc::sim flyloc::pipeline
                        flyloc::detection flyloc::calibration flyloc::report flyloc::render
                        benchmark::benchmark Ceres::ceres)
  flyloc_set_warnings(flyloc_bench)
endif()
if(TARGET flyloc_bench)
  target_include_directories(flyloc_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# The long-video fixture of benchmarks/video_memory.sh (`make bench-memory`).
add_executable(flyloc_long_video_fixture long_video_fixture.cpp)
target_link_libraries(flyloc_long_video_fixture PRIVATE opencv_imgcodecs opencv_videoio opencv_core)
flyloc_set_warnings(flyloc_long_video_fixture)
