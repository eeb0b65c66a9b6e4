// The result JSON as `flyloc report` reads it (docs/formats.md, "Result JSON").
#include "flyloc/io/result_json.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flyloc::fuzz::MemFile file("result.json");
  const auto text = flyloc::fuzz::as_text(data, size);
  const std::string& path = file.write(text);
  flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::read_result_file(path); }, path,
                                        text);
  return 0;
}
