// MOTChallenge detections (docs/formats.md, "Detections").
#include "flyloc/io/detections.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flyloc::fuzz::MemFile file("det.txt");
  const auto text = flyloc::fuzz::as_text(data, size);
  const std::string& path = file.write(text);
  flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::read_detections(path); }, path,
                                        text);
  return 0;
}
