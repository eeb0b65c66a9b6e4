# flyloc_module(NAME <m> [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One static library flyloc_<m> from src/<m>/*.cpp, public headers in include/flyloc/<m>/.
# Every module registers itself in the global property FLYLOC_MODULES, which the install rules
# (cmake/FlylocInstall.cmake) read: a new module is installed and exported as flyloc::<m> with no
# list to update.
function(flyloc_module)
  cmake_parse_arguments(M "" "NAME" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(flyloc_${M_NAME} STATIC ${_sources})
  add_library(flyloc::${M_NAME} ALIAS flyloc_${M_NAME})
  # Installed, the same target is flyloc::<m> (EXPORT_NAME under the flyloc:: namespace).
  set_target_properties(flyloc_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME})
  target_include_directories(flyloc_${M_NAME} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(flyloc_${M_NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  flyloc_set_warnings(flyloc_${M_NAME})
  flyloc_module_pch(flyloc_${M_NAME})
  set_property(GLOBAL APPEND PROPERTY FLYLOC_MODULES ${M_NAME})
endfunction()

# flyloc_test(NAME <n> LABELS <l...> SOURCES <glob or files> DEPS <targets> [FIXTURES_REQUIRED <f...>]
#             [SERIAL])
# SERIAL: its tests run alone (RUN_SERIAL), for those that hold real-time bounds (a setpoint
# stream's gaps, a failsafe's delay), which a parallel test loading both cores would break.
function(flyloc_test)
  cmake_parse_arguments(T "SERIAL" "NAME" "LABELS;SOURCES;DEPS;FIXTURES_REQUIRED" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  flyloc_set_warnings(${T_NAME})
  flyloc_test_pch(${T_NAME})
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  # Each test also carries its executable's name as a label, so `ctest -L '^io_test$'` selects one
  # executable's tests (make sanitize-ci). gtest_discover_tests splits a list-valued property, so the
  # labels are set by a CTest script that runs after the discovered tests are included (and the
  # fixtures the tests need, for the same reason).
  set(_fixtures "")
  if(T_FIXTURES_REQUIRED)
    set(_fixtures " FIXTURES_REQUIRED \"${T_FIXTURES_REQUIRED}\"")
  endif()
  if(T_SERIAL)
    string(APPEND _fixtures " RUN_SERIAL TRUE")
  endif()
  set(_labels_file "${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake")
  file(WRITE "${_labels_file}" "foreach(_t IN LISTS ${T_NAME}_TESTS)\n"
       "  set_tests_properties(\"\${_t}\" PROPERTIES LABELS \"${T_LABELS};${T_NAME}\"${_fixtures})\n"
       "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${_labels_file}")
endfunction()
