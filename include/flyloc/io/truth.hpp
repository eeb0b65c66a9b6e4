#pragma once
/// Simulator ground truth (docs/formats.md): truth.csv,
/// frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps (world ENU frame).
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc::io {

/// Reads truth.csv (columns by name, any order). Throws InputError as read_telemetry.
[[nodiscard]] std::vector<TruthRow> read_truth(const std::string& path);

[[nodiscard]] std::string truth_to_csv(std::span<const TruthRow> truth);
void write_truth(const std::string& path, std::span<const TruthRow> truth);

}  // namespace flyloc::io
