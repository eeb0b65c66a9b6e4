# libFuzzer targets, one per parser (fuzz/README.md); configured only with -DFLYLOC_FUZZ=ON and
# clang, where the top-level CMakeLists instruments every library with
# -fsanitize=fuzzer-no-link,address,undefined. Each target links only the module it fuzzes (io,
# mavlink for mavlink_parser, flightlog for the flight-log readers) and what that depends on.
set(FLYLOC_FUZZ_TARGETS camera_file telemetry streams baselines detections truth scenario_json
    result_json case_truth geofence mavlink_parser dataflash ulog dji_srt tlog)
foreach(_t ${FLYLOC_FUZZ_TARGETS})
  add_executable(fuzz_${_t} ${_t}_fuzz.cpp)
  if(_t STREQUAL "mavlink_parser")
    target_link_libraries(fuzz_${_t} PRIVATE flyloc::mavlink)
  elseif(_t MATCHES "^(dataflash|ulog|tlog|dji_srt)$")  # the flight-log readers
    target_link_libraries(fuzz_${_t} PRIVATE flyloc::flightlog)
  else()
    target_link_libraries(fuzz_${_t} PRIVATE flyloc::io)
  endif()
  target_compile_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${_t} PRIVATE -fsanitize=fuzzer,address,undefined)
  flyloc_set_warnings(fuzz_${_t})
  list(APPEND _fuzz_all fuzz_${_t})
endforeach()
add_custom_target(fuzz_all DEPENDS ${_fuzz_all})
