#pragma once
/// Simulator scenario files, schema "flyloc.scenario/1" (docs/simulator.md sec. 8).
#include <string>

#include "flyloc/sim/scenario.hpp"

namespace flyloc::io {

inline constexpr const char* kScenarioSchema = "flyloc.scenario/1";

/// Parses a scenario. Every key is optional: values start from the named "preset" (or from the
/// struct defaults) and the file overrides them; a "targets" entry starts from the preset's target
/// of the same id. Throws InputError(source_name, line, field, ...) naming the key's path
/// ("flight.num_frames", "targets[1].motion") for an unknown key, a wrong type, a non-finite
/// number, an unknown enum name or preset, or a scenario that fails Scenario::validate(); a JSON
/// syntax error names the line and byte offset instead.
[[nodiscard]] sim::Scenario parse_scenario_json(const std::string& text,
                                                const std::string& source_name);

/// Reads and parses a scenario file; throws InputError naming the file.
[[nodiscard]] sim::Scenario read_scenario_file(const std::string& path);

/// Every field written explicitly (no preset), so that parse_scenario_json gives the scenario
/// back exactly (doubles are written with round-trip precision). Ends with a newline.
[[nodiscard]] std::string scenario_to_json(const sim::Scenario& scenario);

}  // namespace flyloc::io
