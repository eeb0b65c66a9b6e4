// flyloc --completion-words [COMMAND...]: what follows COMMAND on a command line, one word per
// line, read at build time by the bash completion and man page generators
// (cmake/flyloc_bash_completion.cmake, cmake/flyloc_man_pages.cmake). Hidden from --help.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "common.hpp"

namespace flyloc::cli {

int print_completion_words(const CLI::App& app, const std::vector<std::string>& path) {
  const CLI::App* cmd = &app;
  for (const std::string& name : path) {
    const auto subs = cmd->get_subcommands([&](const CLI::App* s) { return s->get_name() == name; });
    if (subs.empty()) {
      std::fprintf(stderr, "flyloc: error: --completion-words: no command '%s'\n", name.c_str());
      return 2;
    }
    cmd = subs.front();
  }
  // "command NAME DESCRIPTION": a subcommand; "flag -x" / "option --name": an option without or
  // with a value (the completion offers file names after an option).
  for (const CLI::App* s : cmd->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); })) {
    std::printf("command %s %s\n", s->get_name().c_str(), s->get_description().c_str());
  }
  for (const CLI::Option* o : cmd->get_options([](const CLI::Option* o) { return !o->get_group().empty(); })) {
    const char* kind = o->get_items_expected_max() == 0 ? "flag" : "option";
    for (const std::string& n : o->get_lnames()) std::printf("%s --%s\n", kind, n.c_str());
    for (const std::string& n : o->get_snames()) std::printf("%s -%s\n", kind, n.c_str());
  }
  return 0;
}

}  // namespace flyloc::cli
