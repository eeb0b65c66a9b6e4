// flyloc: localize a moving target from one flying camera. Thin: parse, call the library, map
// errors to exit codes (2: bad input, 1: internal error).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string_view>

#include "common.hpp"
#include "flyloc/core/error.hpp"

namespace flyloc::cli {
void add_report(CLI::App& app);  // cmd_report.cpp
}

int main(int argc, char** argv) {
  CLI::App app{"flyloc: position, velocity and an honest error bar for a moving target seen by "
               "one flying camera (Yow & Kim 2020, corrected and extended)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "flyloc " FLYLOC_VERSION);  // project(VERSION) in CMakeLists.txt
  flyloc::cli::add_localize(app);
  flyloc::cli::add_simulate(app);
  flyloc::cli::add_render(app);
  flyloc::cli::add_calibrate(app);
  flyloc::cli::add_eval(app);
  flyloc::cli::add_demo(app);
  flyloc::cli::add_mission(app);
  flyloc::cli::add_report(app);
  // Hidden, for the build's completion and man page generators (completion_words.cpp).
  if (argc >= 2 && std::string_view(argv[1]) == "--completion-words") {
    return flyloc::cli::print_completion_words(app, {argv + 2, argv + argc});
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const flyloc::InputError& e) {
    std::fprintf(stderr, "flyloc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flyloc: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
