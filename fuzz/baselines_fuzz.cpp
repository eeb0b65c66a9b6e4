// baselines.csv (docs/formats.md, "Baselines"). First byte: '0' flying left, '1' right.
#include "flyloc/io/telemetry.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flyloc::fuzz::MemFile file("baselines.csv");
  const auto [variant, text] = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 2);
  const auto side = variant == 0 ? flyloc::FlightSide::kLeft : flyloc::FlightSide::kRight;
  const std::string& path = file.write(text);
  flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::read_baselines(path, side); }, path,
                                        text);
  return 0;
}
