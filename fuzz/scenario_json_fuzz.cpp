// Scenario JSON (docs/simulator.md): parse_scenario_json takes the text and a name for messages.
#include "flyloc/io/scenario_json.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(flyloc::fuzz::as_text(data, size));
  const std::string source = "scenario.json";
  flyloc::fuzz::expect_only_input_error(
      [&] { (void)flyloc::io::parse_scenario_json(text, source); }, source, text);
  return 0;
}
