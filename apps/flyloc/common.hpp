#pragma once
// Shared helpers of the CLI: parsing list flags, the progress bar, the output table.
#include <cstdio>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/sim/scenario.hpp"

namespace CLI {
class App;
}

namespace flyloc::cli {

/// "1,2,18,19" -> {1,2,18,19}; throws InputError naming `flag` on a malformed list.
std::vector<int> parse_int_list(const std::string& text, const std::string& flag);
/// "lat,lon,alt" -> Geodetic; throws InputError naming `flag`.
Geodetic parse_origin(const std::string& text, const std::string& flag);

/// A one-line progress bar on stderr, only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void update(int done, int total);

 private:
  std::string label_;
  bool tty_ = false;
  int last_percent_ = -1;
};

/// Human-readable table of a result (id, status, position, range +- 1 sigma).
std::string result_table(const LocalizeResult& result);

/// The scenario flags shared by simulate, render and demo.
struct ScenarioArgs {
  std::string preset = "paper", scenario, origin;
  std::optional<std::uint64_t> seed;
  std::optional<double> pixel_sigma, dropout, direction_deg, depth_m, speed_mps;
  bool toward = false, brief = false;
};
void add_scenario_flags(CLI::App& command, ScenarioArgs& args);
/// Preset or scenario file plus overrides, validated; throws InputError naming the flag or field.
sim::Scenario scenario_from(const ScenarioArgs& args);

void add_localize(CLI::App& app);
void add_render(CLI::App& app);
void add_simulate(CLI::App& app);
void add_eval(CLI::App& app);
void add_demo(CLI::App& app);
void add_calibrate(CLI::App& app);

}  // namespace flyloc::cli
