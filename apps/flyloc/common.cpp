#include "common.hpp"

#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <unistd.h>

#include "flyloc/core/error.hpp"

namespace flyloc::cli {
namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    out.push_back(s.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

std::vector<int> parse_int_list(const std::string& text, const std::string& flag) {
  std::vector<int> out;
  for (const auto& item : split(text)) {
    int v = 0;
    const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || p != item.data() + item.size() || item.empty()) {
      throw InputError(flag, 0, "", fmt::format("'{}' is not a comma-separated list of frame numbers", text));
    }
    out.push_back(v);
  }
  return out;
}

Geodetic parse_origin(const std::string& text, const std::string& flag) {
  const auto items = split(text);
  double v[3];
  bool ok = items.size() == 3;
  for (std::size_t i = 0; ok && i < 3; ++i) {
    const auto [p, ec] = std::from_chars(items[i].data(), items[i].data() + items[i].size(), v[i]);
    ok = ec == std::errc() && p == items[i].data() + items[i].size() && std::isfinite(v[i]);
  }
  if (!ok || std::abs(v[0]) > 90 || std::abs(v[1]) > 180) {
    throw InputError(flag, 0, "", fmt::format("'{}' is not lat,lon,alt in degrees and metres", text));
  }
  return {v[0], v[1], v[2]};
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() {
  if (tty_ && last_percent_ >= 0) std::fputs("\n", stderr);
}

void Progress::update(int done, int total) {
  if (!tty_ || total <= 0) return;
  const int percent = 100 * done / total;
  if (percent == last_percent_) return;
  last_percent_ = percent;
  const int width = 30, filled = width * done / total;
  std::fprintf(stderr, "\r%s [%s%s] %3d%% (%d/%d)", label_.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), percent, done, total);
  std::fflush(stderr);
}

std::string result_table(const LocalizeResult& result) {
  std::string s = fmt::format("{:>4}  {:<12} {:<7} {:>6}  {:>28}  {:>18}  {}\n", "id", "status", "method",
                              "frame", "position m (x, y, z)", "range m, sigma m", "message");
  for (const auto& t : result.targets) {
    const auto& e = t.estimate;
    if (e.ok()) {
      const auto& p = e.state.position;
      // sqrt(trace) of the position covariance: one number for the size of the error ellipsoid.
      const double sr = std::sqrt(e.state.covariance.topLeftCorner<3, 3>().trace());
      s += fmt::format("{:>4}  {:<12} {:<7} {:>6}  {:>8.2f} {:>8.2f} {:>8.2f}  {:>8.2f} +- {:<6.2f}  {}\n", t.id,
                       to_string(e.status), e.method, e.state.frame, p.x(), p.y(), p.z(), e.range_m,
                       sr, e.message);
    } else {
      s += fmt::format("{:>4}  {:<12} {:<7} {:>6}  {:>28}  {:>18}  {}\n", t.id, to_string(e.status),
                       e.method, e.state.frame, "-", "-", e.message);
    }
  }
  return s;
}

}  // namespace flyloc::cli
