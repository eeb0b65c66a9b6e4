file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(flyloc ${_sources})
target_link_libraries(flyloc PRIVATE flyloc::io flyloc::eval flyloc::mission flyloc::vehicle flyloc::flightlog flyloc::geodesy flyloc::report flyloc::pipeline flyloc::detection flyloc::calibration
                      flyloc::render CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(flyloc PRIVATE FLYLOC_VERSION="${PROJECT_VERSION}")  # flyloc --version
flyloc_set_warnings(flyloc)
# Every command includes CLI11 and most fmt (cmake/FlylocPch.cmake): parsed once for the CLI.
if(FLYLOC_PCH)
  target_precompile_headers(flyloc PRIVATE ${FLYLOC_PCH_LIBRARY_HEADERS} <cstdio> <filesystem> <CLI/CLI.hpp>
                                           <fmt/format.h>)
endif()
install(TARGETS flyloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The man pages (flyloc(1), flyloc-<command>(1) for every command and subcommand) and the bash
# completion, generated from the CLI itself when it changes: help2man on each command's --help,
# and the commands and options that `flyloc --completion-words` lists (docs/packaging.md).
option(FLYLOC_MAN_PAGES "Generate and install the man pages (needs help2man)" ON)
if(FLYLOC_MAN_PAGES)
  find_program(FLYLOC_HELP2MAN help2man)
  if(NOT FLYLOC_HELP2MAN)
    message(FATAL_ERROR "the man pages need help2man (scripts/install-deps.sh installs it), "
                        "or configure with -DFLYLOC_MAN_PAGES=OFF")
  endif()
  set(_man_dir ${CMAKE_CURRENT_BINARY_DIR}/man)
  add_custom_command(
    OUTPUT ${_man_dir}/stamp
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/gen-man-pages.sh $<TARGET_FILE:flyloc> ${_man_dir} ${PROJECT_DESCRIPTION}
    DEPENDS flyloc ${PROJECT_SOURCE_DIR}/scripts/gen-man-pages.sh ${PROJECT_SOURCE_DIR}/scripts/cli-commands.sh
    COMMENT "Man pages from flyloc --help (help2man)" VERBATIM)
  add_custom_target(flyloc_man ALL DEPENDS ${_man_dir}/stamp)
  install(DIRECTORY ${_man_dir}/man1 DESTINATION ${CMAKE_INSTALL_MANDIR} FILES_MATCHING PATTERN "*.1.gz")
endif()

set(_completion ${CMAKE_CURRENT_BINARY_DIR}/completion/flyloc)
add_custom_command(
  OUTPUT ${_completion}
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/gen-bash-completion.sh $<TARGET_FILE:flyloc> ${_completion}
  DEPENDS flyloc ${PROJECT_SOURCE_DIR}/scripts/gen-bash-completion.sh ${PROJECT_SOURCE_DIR}/scripts/cli-commands.sh
  COMMENT "Bash completion from flyloc --completion-words" VERBATIM)
add_custom_target(flyloc_completion ALL DEPENDS ${_completion})
# Where bash-completion loads it on demand (the first time `flyloc` is completed).
install(FILES ${_completion} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bash-completion/completions)
