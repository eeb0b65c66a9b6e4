#include "flyloc/io/detections.hpp"

#include <fmt/format.h>

#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/csv.hpp"

namespace flyloc::io {

std::vector<Detection> read_detections(const std::string& path) {
  enum Col : std::size_t { kFrame, kId, kLeft, kTop, kWidth, kHeight, kConf };
  const CsvFile csv = CsvFile::without_header(
      path, {"frame", "id", "bb_left", "bb_top", "bb_width", "bb_height", "conf", "x", "y", "z"});
  std::vector<Detection> detections;
  for (const CsvRow& row : csv.rows()) {
    csv.require_fields(row, 7, 10);  // x, y, z (world coordinates in MOT) are not used
    Detection d;
    d.frame = csv.integer(row, kFrame);
    d.id = csv.integer(row, kId);
    if (d.id == 0 || d.id < -1) {
      throw InputError(path, row.line, "id",
                       fmt::format("must be >= 1, or -1 for unassociated, not {}", d.id));
    }
    d.box = {csv.number(row, kLeft), csv.number(row, kTop), csv.number(row, kWidth),
             csv.number(row, kHeight)};
    if (!(d.box.width > 0)) throw InputError(path, row.line, "bb_width", "must be positive");
    if (!(d.box.height > 0)) throw InputError(path, row.line, "bb_height", "must be positive");
    d.confidence = csv.number(row, kConf);
    d.source_line = row.line;
    detections.push_back(d);
  }
  return detections;
}

std::string detections_to_csv(std::span<const Detection> detections) {
  std::string out;
  for (const Detection& d : detections) {
    out += fmt::format("{},{},{},{},{},{},{},-1,-1,-1\n", d.frame, d.id, d.box.left, d.box.top,
                       d.box.width, d.box.height, d.confidence);
  }
  return out;
}

void write_detections(const std::string& path, std::span<const Detection> detections) {
  write_file_atomic(path, detections_to_csv(detections));
}

}  // namespace flyloc::io
