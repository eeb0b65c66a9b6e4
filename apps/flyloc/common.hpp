#pragma once
// Shared helpers of the CLI: parsing list flags, checking flags and outputs, the progress bar,
// the output table.
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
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
/// `n` finite comma-separated numbers; InputError naming `flag` ("'...' is not <what>") otherwise.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& flag,
                                  const std::string& what);

/// Whether `flag` ("--model") was given on the command line of `command`.
bool given(const CLI::App& command, const std::string& flag);
/// An option that cannot take effect in the given combination is exit 2: throws
/// InputError(flag, 0, "", why) when `flag` was given. `why` says why, e.g. "configures the
/// detector of --video and --images; --detections are not detected again".
void reject_if_given(const CLI::App& command, const std::string& flag, const std::string& why);

/// A library option's field, as its validate() sentence names it, and the flag that sets it.
struct FieldFlag {
  std::string field, flag;
};
/// Maps a library validate() sentence ("pixel_sigma must be positive") to the flag: nothing when
/// `problem` is empty; else throws InputError(flag, 0, "", rest of the sentence) for the longest
/// field the sentence starts with, or InputError(source, 0, "", problem) when none does. An
/// entry with an empty flag (a field no flag set this time) is skipped.
void check_valid(const std::string& problem, std::initializer_list<FieldFlag> fields,
                 const std::string& source = "");
/// Runs `body`; an InputError the library raised about one of its fields (no file, no line, the
/// field named: "'at_frame': frame 5 has no telemetry row") is rethrown naming the field's flag
/// ("--at-frame: frame 5 has no telemetry row"). Any other error passes unchanged.
void with_field_flags(std::initializer_list<FieldFlag> fields, const std::function<void()>& body);

/// Outputs are checked before any work (docs/cli.md, "Outputs"): exit 2 naming `flag` and the
/// path unless `path` can be written as a file (its folder exists) ...
void check_output_file(const std::string& flag, const std::string& path);
/// ... or as a folder (it is a folder, or it is missing and its parent folder exists).
void check_output_folder(const std::string& flag, const std::string& path);
/// check_output_file for each (flag, path) with a non-empty path, and no file given twice. A file
/// directly in one of `new_folders` (output folders this run creates, already checked by
/// check_output_folder) passes even though its folder does not exist yet.
void check_output_files(std::initializer_list<std::pair<std::string, std::string>> outputs,
                        std::initializer_list<std::string> new_folders = {});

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

/// The estimation flags of `localize`, shared with `eval cases` (docs/cli.md, "localize").
struct EstimateFlags {
  std::string method = "auto";
  std::string frames;
  std::optional<int> at_frame;
  double pixel_sigma = 3.0;
  std::string loss = "none";
  double loss_scale = 2.0;
  double max_range_sigma_ratio = 1.0;
  std::optional<double> agl_m;
  std::string size_prior_m;
  std::optional<double> ground_slope_deg;
  std::optional<double> speed_sigma_mps;
  std::optional<double> velocity_change_sigma_mps;
  bool no_manoeuvre_windows = false;
};
/// "a,b,,c" -> {"a", "b", "", "c"} (one item for an empty string).
std::vector<std::string> split_commas(const std::string& s);

/// --method --frames --at-frame --pixel-sigma --loss --loss-scale --max-range-sigma --agl-m
/// --size-prior-m --ground-slope-deg --speed-sigma-mps --velocity-change-sigma-mps
/// --no-manoeuvre-windows, bound to `f`
/// (which must outlive `c`).
void add_estimate_flags(CLI::App& c, EstimateFlags& f);
/// The LocalizeOptions the flags ask for (target unset), parsed and validated. Throws
/// InputError naming the flag: a malformed or out-of-range value, or a flag that cannot take
/// effect with the method given (--loss with a closed form; --agl-m, --size-prior-m,
/// --ground-slope-deg with a bearing-only method; --speed-sigma-mps, --velocity-change-sigma-mps without
/// auto).
LocalizeOptions localize_options(const EstimateFlags& f, const CLI::App& c);
/// The checks that need the telemetry (`source` names it in messages): --agl-m when the telemetry
/// has an agl_m column (nothing is silently preferred), --ground-slope-deg without a ground cue
/// (no --agl-m and no agl_m column). Throws InputError naming the flag.
void check_ground_flags(const EstimateFlags& f, const CLI::App& c, const Telemetry& telemetry,
                        const std::string& source);
/// The same when the poses are streams: `agl_column` says whether they carry agl_m.
void check_ground_flags(const EstimateFlags& f, const CLI::App& c, bool agl_column, const std::string& source);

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
void add_mission(CLI::App& app);

/// `flyloc --completion-words [COMMAND...]` (completion_words.cpp): the subcommands and options
/// after COMMAND, one per line, for the generated bash completion and man pages. Returns the exit
/// code (2: no such command).
int print_completion_words(const CLI::App& app, const std::vector<std::string>& path);

}  // namespace flyloc::cli
