// Telemetry streams in two files and the frames file (docs/formats.md, "Telemetry streams",
// "Frame times"). First byte: '0' the GPS and attitude files (split at "\n===\n"), '1' the same
// with an origin, '2' a frames file (read_frame_times).
#include "flyloc/io/telemetry.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static flyloc::fuzz::MemFile gps("gps.csv"), attitude("attitude.csv"), frames("frames.csv");
  const auto [variant, text] = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 3);
  if (variant == 2) {
    const std::string& path = frames.write(text);
    flyloc::fuzz::expect_only_input_error([&] { (void)flyloc::io::read_frame_times(path); }, path,
                                          text);
    return 0;
  }
  const auto [gps_text, attitude_text] = flyloc::fuzz::split_two(text);
  flyloc::io::TelemetryReadOptions options;
  if (variant == 1) options.origin = flyloc::Geodetic{45.0, 7.0, 300.0};
  const std::string& gps_path = gps.write(gps_text);
  const std::string& attitude_path = attitude.write(attitude_text);
  flyloc::fuzz::expect_only_input_error(
      [&] { (void)flyloc::io::read_telemetry_streams(gps_path, attitude_path, options); }, gps_path,
      gps_text, attitude_path, attitude_text);
  return 0;
}
