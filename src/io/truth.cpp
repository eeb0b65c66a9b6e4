#include "flyloc/io/truth.hpp"

#include <fmt/format.h>

#include <array>

#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/csv.hpp"

namespace flyloc::io {

std::vector<TruthRow> read_truth(const std::string& path) {
  const CsvFile csv = CsvFile::with_header(path);
  std::array<std::size_t, 9> c{};
  const std::array<const char*, 9> names{"frame", "id",     "time_s", "x_m",   "y_m",
                                         "z_m",   "vx_mps", "vy_mps", "vz_mps"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    c[i] = csv.require(names[i], "truth needs frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps");
  }
  std::vector<TruthRow> truth;
  for (const CsvRow& row : csv.rows()) {
    const auto num = [&](std::size_t i) { return csv.number(row, c[i]); };
    truth.push_back({csv.integer(row, c[0]), csv.integer(row, c[1]), num(2),
                     Vec3(num(3), num(4), num(5)), Vec3(num(6), num(7), num(8))});
  }
  return truth;
}

std::string truth_to_csv(std::span<const TruthRow> truth) {
  std::string out = "frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps\n";
  for (const TruthRow& t : truth) {
    out += fmt::format("{},{},{},{},{},{},{},{},{}\n", t.frame, t.id, t.time_s, t.p_world.x(),
                       t.p_world.y(), t.p_world.z(), t.v_world.x(), t.v_world.y(), t.v_world.z());
  }
  return out;
}

void write_truth(const std::string& path, std::span<const TruthRow> truth) {
  write_file_atomic(path, truth_to_csv(truth));
}

std::string false_detections_to_csv(std::span<const std::pair<int, int>> rows) {
  std::string out = "frame,id\n";
  for (const auto& [frame, id] : rows) out += fmt::format("{},{}\n", frame, id);
  return out;
}

}  // namespace flyloc::io
