#pragma once
/// MOTChallenge detections (docs/formats.md): no header,
/// frame,id,bb_left,bb_top,bb_width,bb_height,conf[,x,y,z]; pixels as in the camera file.
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc::io {

/// Reads detections in file order, with Detection::source_line set. Throws InputError naming
/// file, line and MOT column on malformed rows, and on a file without rows.
[[nodiscard]] std::vector<Detection> read_detections(const std::string& path);

/// MOT text: 10 fields per row, x,y,z as -1,-1,-1, numbers in shortest round-trip form.
[[nodiscard]] std::string detections_to_csv(std::span<const Detection> detections);
void write_detections(const std::string& path, std::span<const Detection> detections);

}  // namespace flyloc::io
