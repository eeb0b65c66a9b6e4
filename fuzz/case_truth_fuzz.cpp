// truth.json of a labelled case (docs/formats.md, "Labelled cases"): parse_case_truth takes the
// text and a name for messages.
#include "flyloc/io/case_truth.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(flyloc::fuzz::as_text(data, size));
  const std::string source = "truth.json";
  flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::parse_case_truth(text, source); }, source, text);
  return 0;
}
