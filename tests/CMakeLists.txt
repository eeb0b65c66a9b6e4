# One test executable per module folder; labels select what `make test` runs (all but `slow`).
set(_all_libs flyloc::core flyloc::geometry flyloc::geodesy flyloc::estimation flyloc::sim
    flyloc::render flyloc::detection flyloc::tracking flyloc::pipeline flyloc::io flyloc::report
    flyloc::eval flyloc::vehicle flyloc::mission flyloc::flightlog)

# Each module's tests link only that module (and what it depends on), so one module's
# half-finished change never blocks another's tests.
foreach(_dir core geometry geodesy estimation sim render detection calibration tracking pipeline io report eval
             mavlink vehicle mission flightlog)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/*_test.cpp)
  if(_srcs)
    flyloc_test(NAME ${_dir}_test LABELS unit SOURCES ${_srcs} DEPS flyloc::${_dir})
    if(_dir STREQUAL "pipeline" OR _dir STREQUAL "report")
      target_link_libraries(${_dir}_test PRIVATE flyloc::sim)  # scenarios for the tests
    endif()
    if(_dir STREQUAL "io")
      target_link_libraries(io_test PRIVATE flyloc::pipeline)  # streams read, then synced
    endif()
    if(_dir STREQUAL "calibration")
      # Baseline calibration is tested on rendered wall flights, and localized (tests/calibration/baseline_test.cpp).
      target_link_libraries(calibration_test PRIVATE flyloc::render flyloc::pipeline)
    endif()
    if(_dir STREQUAL "detection")
      # Real pedestrians from vtest.avi (videoio) and MOG2 foreground as a weak reference (video).
      target_link_libraries(detection_test PRIVATE opencv_videoio opencv_video)
    endif()
  endif()
endforeach()
target_compile_definitions(io_test PRIVATE FLYLOC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The KITTI dev cases are read in place (their licence keeps them out of the repository).
set(FLYLOC_KITTI_DEV_DIR "${PROJECT_SOURCE_DIR}/../shared/data/kitti-dev" CACHE PATH
    "The KITTI dev cases for the eval cases tests (tests/eval/synthetic_control_test.cpp, tests/e2e/eval_cases_test.cpp)")
target_compile_definitions(eval_test PRIVATE FLYLOC_KITTI_DEV_DIR="${FLYLOC_KITTI_DEV_DIR}")
# The flight-log samples, read in place like the dev cases (tests/flightlog/; their README has the
# decoded first records the readers are checked against).
set(FLYLOC_FLIGHTLOGS_DIR "${PROJECT_SOURCE_DIR}/../shared/data/flightlogs" CACHE PATH
    "The flight-log samples for the readers' tests (tests/flightlog/)")
target_compile_definitions(flightlog_test PRIVATE FLYLOC_FLIGHTLOGS_DIR="${FLYLOC_FLIGHTLOGS_DIR}")

file(GLOB _stat CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/statistical/*_test.cpp)
if(_stat)
  flyloc_test(NAME statistical_test LABELS statistical SOURCES ${_stat} DEPS ${_all_libs})
endif()

file(GLOB _slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slow/*_test.cpp)
if(_slow)
  flyloc_test(NAME slow_test LABELS slow SOURCES ${_slow} DEPS ${_all_libs})
endif()

# Rendered flights through the detector and tracker (label pixels: slower, but in `make test`).
file(GLOB _pixels CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pixels/*_test.cpp)
if(_pixels)
  flyloc_test(NAME pixels_test LABELS pixels SOURCES ${_pixels} DEPS ${_all_libs})
endif()

# End-to-end: the real binary, run by gtest through std::system.
file(GLOB _e2e CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cpp)
if(_e2e)
  flyloc_test(NAME e2e_test LABELS e2e SOURCES ${_e2e} DEPS ${_all_libs})
  target_compile_definitions(e2e_test PRIVATE FLYLOC_BINARY="$<TARGET_FILE:flyloc>"
                             FLYLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(e2e_test flyloc)
  target_compile_definitions(e2e_test PRIVATE FLYLOC_KITTI_DEV_DIR="${FLYLOC_KITTI_DEV_DIR}")
  target_compile_definitions(e2e_test PRIVATE FLYLOC_FLIGHTLOGS_DIR="${FLYLOC_FLIGHTLOGS_DIR}")
endif()

# The MAVLink codec against node-mavlink, both ways (label peers; docs/mavlink.md, "Cross tests").
# A fixture copies the pinned node package into the build tree and runs `npm ci` there.
set(_node_peer_dir ${CMAKE_CURRENT_BINARY_DIR}/peers/node)
add_test(NAME mavlink_peers_npm_ci
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/peers/node
                 -DBINARY_DIR=${_node_peer_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/peers/npm_ci.cmake)
set_tests_properties(mavlink_peers_npm_ci PROPERTIES FIXTURES_SETUP node_mavlink LABELS peers
                     TIMEOUT 600)
flyloc_test(NAME peers_test LABELS peers SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/peers/mavlink_node_test.cpp
            DEPS flyloc::mavlink nlohmann_json::nlohmann_json FIXTURES_REQUIRED node_mavlink)
target_compile_definitions(peers_test PRIVATE FLYLOC_NODE_PEER_DIR="${_node_peer_dir}")

# The MAVLink offboard vehicle against the node-mavlink autopilot on 127.0.0.1 (label peers;
# docs/mavlink.md, "The test autopilot"), on the same fixture.
flyloc_test(NAME vehicle_peers_test LABELS peers SERIAL
            SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/peers/vehicle_node_test.cpp
            DEPS flyloc::vehicle nlohmann_json::nlohmann_json FIXTURES_REQUIRED node_mavlink)
target_compile_definitions(vehicle_peers_test PRIVATE FLYLOC_NODE_PEER_DIR="${_node_peer_dir}")

# flyloc mission --mavlink, the real binary, against the same autopilot (label peers;
# docs/mission.md, "Next to an autopilot (MAVLink)").
flyloc_test(NAME mission_peers_test LABELS peers SERIAL
            SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/peers/mission_node_test.cpp
            DEPS nlohmann_json::nlohmann_json FIXTURES_REQUIRED node_mavlink)
target_compile_definitions(mission_peers_test PRIVATE FLYLOC_NODE_PEER_DIR="${_node_peer_dir}"
                           FLYLOC_BINARY="$<TARGET_FILE:flyloc>")
add_dependencies(mission_peers_test flyloc)

# What may include what (docs/architecture.md): a module including a header of a module it does
# not depend on fails here, before it becomes a cycle.
add_test(NAME architecture_includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/includes.cmake)
set_tests_properties(architecture_includes PROPERTIES LABELS unit)
# The library's InputError messages name fields, not flags; the second run proves the check bites.
add_test(NAME architecture_no_flags
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/no_flags.cmake)
add_test(NAME architecture_no_flags_catches
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/architecture/flag_fixture
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/no_flags.cmake)
add_test(NAME architecture_no_flags_catches_status
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/architecture/status_flag_fixture
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/no_flags.cmake)
set_tests_properties(architecture_no_flags architecture_no_flags_catches architecture_no_flags_catches_status
                     PROPERTIES LABELS unit)
set_tests_properties(architecture_no_flags_catches architecture_no_flags_catches_status PROPERTIES WILL_FAIL TRUE)

# Packaging as code (docs/packaging.md): the installed tree used by an outside project, the .deb.
add_subdirectory(package)
