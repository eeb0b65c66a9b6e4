// Telemetry CSV in all its column variants (docs/formats.md, "Telemetry", "Telemetry streams").
// First byte: '0' + k with k % 4 the reader (read_telemetry; read_telemetry_streams with
// kPosition, kAttitude, kBoth) and k / 4 % 2 whether an origin is given.
#include "flyloc/io/telemetry.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using flyloc::io::StreamContent;
  static flyloc::fuzz::MemFile file("telemetry.csv");
  const auto input = flyloc::fuzz::split_variant(flyloc::fuzz::as_text(data, size), 8);
  const unsigned variant = input.index;
  const std::string_view text = input.rest;
  flyloc::io::TelemetryReadOptions options;
  if (variant / 4 % 2 == 1) options.origin = flyloc::Geodetic{45.0, 7.0, 300.0};
  const std::string& path = file.write(text);
  flyloc::fuzz::expect_only_input_error(
      [&] {
        constexpr StreamContent kContent[] = {StreamContent::kPosition, StreamContent::kAttitude,
                                              StreamContent::kBoth};
        if (variant % 4 == 0) {
          (void)flyloc::io::read_telemetry(path, options);
        } else {
          (void)flyloc::io::read_telemetry_streams(path, kContent[variant % 4 - 1], options);
        }
      },
      path, text);
  return 0;
}
