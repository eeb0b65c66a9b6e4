#pragma once
/// Simulator ground truth (docs/formats.md): truth.csv,
/// frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps (world ENU frame), and false_detections.csv,
/// frame,id of the detections whose box is a simulated false one.
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "flyloc/core/records.hpp"

namespace flyloc::io {

/// Reads truth.csv (columns by name, any order). Throws InputError as read_telemetry.
[[nodiscard]] std::vector<TruthRow> read_truth(const std::string& path);

[[nodiscard]] std::string truth_to_csv(std::span<const TruthRow> truth);
void write_truth(const std::string& path, std::span<const TruthRow> truth);

/// false_detections.csv: header frame,id, then one row per pair (sim::SimulationOutput's
/// false_detections); just the header when there are none.
[[nodiscard]] std::string false_detections_to_csv(std::span<const std::pair<int, int>> rows);

}  // namespace flyloc::io
