# Set-up fixture of the MAVLink cross tests (tests/CMakeLists.txt, docs/mavlink.md "Cross tests"):
# copies the node peers (package.json, the committed lock, the scripts) into the build tree and
# installs node-mavlink there with `npm ci`, so the source tree stays clean. Skips the install while
# the lock is the one last installed. Without npm or the registry it fails when CI=true and warns
# elsewhere; the tests then fail or skip as FLYLOC_REQUIRE_INSTALLED does.
#   cmake -DSOURCE_DIR=tests/peers/node -DBINARY_DIR=build/tests/peers/node -P npm_ci.cmake
file(MAKE_DIRECTORY "${BINARY_DIR}")
file(GLOB _scripts "${SOURCE_DIR}/*.js")  # mavlink_peer.js, autopilot.js
file(COPY "${SOURCE_DIR}/package.json" "${SOURCE_DIR}/package-lock.json" ${_scripts}
     DESTINATION "${BINARY_DIR}")

set(_stamp "${BINARY_DIR}/node_modules/.flyloc-installed-lock")
file(READ "${SOURCE_DIR}/package-lock.json" _lock)
if(EXISTS "${_stamp}" AND EXISTS "${BINARY_DIR}/node_modules/node-mavlink/package.json")
  file(READ "${_stamp}" _installed)
  if(_installed STREQUAL _lock)
    return()
  endif()
endif()

function(_give_up why)
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "node-mavlink for the MAVLink cross tests: ${why}; CI=true, where no test may skip")
  endif()
  message(WARNING "node-mavlink for the MAVLink cross tests: ${why}; the cross tests will skip")
endfunction()

find_program(NPM npm)
if(NOT NPM)
  _give_up("npm is missing: scripts/install-deps.sh installs it (Debian packages nodejs, npm)")
  return()
endif()
# --ignore-scripts: nothing of node-mavlink needs an install script, and none should run here.
execute_process(COMMAND "${NPM}" ci --no-audit --no-fund --ignore-scripts
                WORKING_DIRECTORY "${BINARY_DIR}" RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  _give_up("npm ci failed (exit ${_rc}) in ${BINARY_DIR}: it needs the npm registry")
  return()
endif()
file(WRITE "${_stamp}" "${_lock}")
