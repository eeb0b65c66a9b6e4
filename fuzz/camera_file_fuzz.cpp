// Camera files (docs/formats.md, "Camera file"): OpenCV FileStorage YAML (also XML/JSON, and
// YAML without the %YAML directive) and the paper's R_px model; read_camera_file tells the forms
// apart by content, so the whole input is the file.
#include "flyloc/io/camera_file.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flyloc::fuzz::MemFile file("camera.yaml");
  const auto text = flyloc::fuzz::as_text(data, size);
  const std::string& path = file.write(text);
  flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::read_camera_file(path); }, path,
                                        text);
  return 0;
}
