file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(_benches)
  add_executable(flyloc_bench ${_benches})
  target_link_libraries(flyloc_bench PRIVATE flyloc::estimation flyloc::sim flyloc::pipeline
                        benchmark::benchmark benchmark::benchmark_main)
  flyloc_set_warnings(flyloc_bench)
endif()
