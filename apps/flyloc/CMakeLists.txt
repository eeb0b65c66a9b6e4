file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(flyloc ${_sources})
target_link_libraries(flyloc PRIVATE flyloc::io flyloc::eval flyloc::mission flyloc::vehicle flyloc::geodesy flyloc::report flyloc::pipeline flyloc::detection flyloc::calibration
                      flyloc::render CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(flyloc PRIVATE FLYLOC_VERSION="${PROJECT_VERSION}")  # flyloc --version
flyloc_set_warnings(flyloc)
install(TARGETS flyloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

