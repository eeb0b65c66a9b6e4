#include "flyloc/flightlog/dataflash.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string_view>
#include <utility>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

constexpr std::uint8_t kHead1 = 0xA3, kHead2 = 0x95, kFmtType = 128;
constexpr std::size_t kHeaderSize = 3, kFmtSize = 89;
// Where FMT's fields sit in its record (header included): Type, Length, Name[4], Format[16], Columns[64].
constexpr std::size_t kFmtTypeAt = 3, kFmtLengthAt = 4, kFmtNameAt = 5, kFmtFormatAt = 9, kFmtColumnsAt = 25;

/// Bytes of one value of a format character (README of the samples, pymavlink's DFReader); 0 for
/// a character the format does not have. 'g' (a half float) is newer than the samples' firmware.
std::size_t value_size(char c) {
  switch (c) {
    case 'b': case 'B': case 'M': return 1;
    case 'h': case 'H': case 'c': case 'C': case 'g': return 2;
    case 'i': case 'I': case 'f': case 'e': case 'E': case 'L': case 'n': return 4;
    case 'd': case 'q': case 'Q': return 8;
    case 'N': return 16;
    case 'Z': case 'a': return 64;
    default: return 0;
  }
}
bool is_number(char c) { return c != 'n' && c != 'N' && c != 'Z' && c != 'a'; }

std::uint64_t load_le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < n; ++k) v |= std::uint64_t{p[k]} << (8 * k);
  return v;
}

double half_to_double(std::uint16_t h) {
  const int exponent = (h >> 10) & 0x1f;
  const int mantissa = h & 0x3ff;
  double v = 0;
  if (exponent == 0) {
    v = std::ldexp(mantissa, -24);
  } else if (exponent == 31) {
    v = mantissa != 0 ? std::numeric_limits<double>::quiet_NaN() : std::numeric_limits<double>::infinity();
  } else {
    v = std::ldexp(mantissa + 1024, exponent - 25);
  }
  return (h & 0x8000) != 0 ? -v : v;
}

/// One column of a definition: its format character and where it sits in the record.
struct Column {
  char type = 0;  ///< 0: the message has no such column
  std::uint16_t offset = 0;
  [[nodiscard]] bool present() const { return type != 0; }
};

/// The value of a numeric column, scaled to its unit (c/C/e/E ×0.01, L ×1e-7 deg).
double value(const std::uint8_t* record, Column c) {
  const std::uint8_t* p = record + c.offset;
  switch (c.type) {
    case 'b': return static_cast<std::int8_t>(p[0]);
    case 'B': case 'M': return p[0];
    case 'h': return static_cast<std::int16_t>(load_le(p, 2));
    case 'H': return static_cast<double>(load_le(p, 2));
    case 'c': return static_cast<std::int16_t>(load_le(p, 2)) * 0.01;
    case 'C': return static_cast<double>(load_le(p, 2)) * 0.01;
    case 'g': return half_to_double(static_cast<std::uint16_t>(load_le(p, 2)));
    case 'i': return static_cast<std::int32_t>(load_le(p, 4));
    case 'I': return static_cast<double>(load_le(p, 4));
    case 'e': return static_cast<std::int32_t>(load_le(p, 4)) * 0.01;
    case 'E': return static_cast<double>(load_le(p, 4)) * 0.01;
    case 'L': return static_cast<std::int32_t>(load_le(p, 4)) * 1e-7;
    case 'f': return std::bit_cast<float>(static_cast<std::uint32_t>(load_le(p, 4)));
    case 'd': return std::bit_cast<double>(load_le(p, 8));
    case 'q': return static_cast<double>(static_cast<std::int64_t>(load_le(p, 8)));
    case 'Q': return static_cast<double>(load_le(p, 8));
    default: return std::numeric_limits<double>::quiet_NaN();  // never: roles take numbers only
  }
}

/// What the reader takes from a message.
enum class Role { kNone, kAttitude, kPos, kGps };

/// A type as its FMT defines it, with the columns its role needs resolved once.
struct Definition {
  bool defined = false;
  std::size_t length = 0;
  std::string name;
  Role role = Role::kNone;
  /// Why its records cannot be decoded, the FMT field that says so; empty when they can.
  std::string problem, problem_field;
  std::int64_t fmt_record = 0;
  std::size_t fmt_offset = 0;
  std::int64_t count = 0;  ///< records of this definition so far
  Column time, roll, pitch, yaw, lat, lng, alt, relative_alt, status, instance;
  double time_scale = 0;  ///< s per unit of `time`
};

std::string c_string(const std::uint8_t* p, std::size_t n) {
  const auto* begin = reinterpret_cast<const char*>(p);
  return {begin, static_cast<std::size_t>(std::find(begin, begin + n, '\0') - begin)};
}

std::vector<std::string_view> split_columns(std::string_view s) {
  std::vector<std::string_view> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const auto comma = s.find(',', start);
    out.push_back(s.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

int to_line(std::int64_t record) {
  return static_cast<int>(std::min<std::int64_t>(record, std::numeric_limits<int>::max()));
}

class Parser {
 public:
  Parser(std::span<const std::uint8_t> bytes, const std::string& source, const DataflashOptions& options)
      : bytes_(bytes), source_(source), options_(options) {
    log_.source = source;
    log_.format = "dataflash";
    log_.time_axis = LogTime::kBoot;
    pos_.source = gps_.source = source;
  }

  FlightLog run(DataflashCounts* counts) {
    frame_records();
    for (auto& d : definitions_) flush_count(d);
    if (resync_bytes_ > 0) count_skip(log_, "resync_bytes", resync_bytes_);
    if (unknown_types_ > 0) count_skip(log_, "unknown_type", unknown_types_);
    if (counts != nullptr) {
      counts_.bytes = static_cast<std::int64_t>(bytes_.size());
      *counts = counts_;
    }
    if (counts_.fmt_definitions == 0) {
      throw InputError(source_, 0, "", "not a DataFlash log: no FMT record (0xA3 0x95 0x80)");
    }
    choose_positions();
    if (log_.positions.empty() && log_.attitudes.empty()) {
      throw InputError(
          source_, 0, "",
          fmt::format("no usable position (POS, or GPS with a 3D fix) and no {} attitude in {} records",
                      attitude_name(), record_));
    }
    return std::move(log_);
  }

 private:
  [[nodiscard]] const char* attitude_name() const {
    return options_.attitude == DataflashAttitudeSource::kAtt ? "ATT" : "AHR2";
  }

  void frame_records() {
    const std::size_t n = bytes_.size();
    std::size_t i = 0;
    while (i < n) {
      if (n - i < kHeaderSize) {
        // A header cut off by the end of the file is a truncated record, anything else garbage.
        const bool header = bytes_[i] == kHead1 && (n - i == 1 || bytes_[i + 1] == kHead2);
        if (header) {
          count_skip(log_, "truncated");
        } else {
          resync_bytes_ += static_cast<std::int64_t>(n - i);
        }
        return;
      }
      if (bytes_[i] != kHead1 || bytes_[i + 1] != kHead2) {
        ++resync_bytes_;
        ++i;
        continue;
      }
      const std::uint8_t type = bytes_[i + 2];
      const Definition& d = definitions_[type];
      if (type != kFmtType && !d.defined) {
        ++unknown_types_;
        ++resync_bytes_;
        ++i;
        continue;
      }
      const std::size_t length = type == kFmtType ? kFmtSize : d.length;
      if (n - i < length) {
        count_skip(log_, "truncated");  // the end of the file
        return;
      }
      ++record_;
      const std::uint8_t* r = bytes_.data() + i;
      if (type == kFmtType) {
        read_fmt(r, i);
      } else {
        decode(definitions_[type], r);
      }
      i += length;
    }
  }

  void flush_count(Definition& d) {
    if (d.defined && d.count > 0) counts_.records[d.name] += d.count;
    d.count = 0;
  }

  [[nodiscard]] InputError fmt_error(std::size_t offset, const std::string& field,
                                     const std::string& message) const {
    return InputError(source_, to_line(record_), field, fmt::format("FMT at byte {}: {}", offset, message));
  }

  void read_fmt(const std::uint8_t* r, std::size_t offset) {
    ++counts_.fmt_definitions;
    ++counts_.records["FMT"];
    const std::uint8_t type = r[kFmtTypeAt];
    const std::size_t length = r[kFmtLengthAt];
    // Length is one byte, so it is never over 255; it must hold the header at least.
    if (type == kFmtType) {
      if (length != kFmtSize) {
        throw fmt_error(offset, "Length", fmt::format("FMT's own length is {}, not {}", length, kFmtSize));
      }
      return;  // FMT's layout is fixed; its own definition says nothing new
    }
    if (length < kHeaderSize) {
      throw fmt_error(
          offset, "Length",
          fmt::format("type {} has Length {}, less than the {}-byte header", type, length, kHeaderSize));
    }
    Definition& d = definitions_[type];
    flush_count(d);
    d = Definition{};
    d.defined = true;
    d.length = length;
    d.name = c_string(r + kFmtNameAt, 4);
    d.fmt_record = record_;
    d.fmt_offset = offset;
    const std::string format = c_string(r + kFmtFormatAt, 16);
    const std::string columns_text = c_string(r + kFmtColumnsAt, 64);

    if (d.name == attitude_name()) {
      d.role = Role::kAttitude;
    } else if (d.name == "POS" && options_.position != DataflashPositionSource::kGps) {
      d.role = Role::kPos;
    } else if (d.name == "GPS" && options_.position != DataflashPositionSource::kPos) {
      d.role = Role::kGps;
    }

    std::size_t size = kHeaderSize;
    for (const char c : format) {
      const std::size_t s = value_size(c);
      if (s == 0) {
        d.problem_field = "Format";
        d.problem = fmt::format("unknown format character '{}' in '{}'", c, format);
        return;
      }
      size += s;
    }
    if (size != length) {
      d.problem_field = "Length";
      d.problem =
          fmt::format("Length {} is not the {} bytes of the header and Format '{}'", length, size, format);
      return;
    }
    const auto names = split_columns(columns_text);
    if (names.size() != format.size()) {
      d.problem_field = "Columns";
      d.problem = fmt::format("{} column names for the {} values of Format '{}'", names.size(), format.size(),
                              format);
      return;
    }
    if (d.role != Role::kNone) resolve_columns(d, format, names);
  }

  /// Finds the columns of `d`'s role by name, or sets its problem.
  void resolve_columns(Definition& d, const std::string& format, const std::vector<std::string_view>& names) {
    auto find = [&](std::string_view wanted) {
      std::size_t offset = kHeaderSize;
      for (std::size_t k = 0; k < names.size(); ++k) {
        if (names[k] == wanted)
          return Column{.type = format[k], .offset = static_cast<std::uint16_t>(offset)};
        offset += value_size(format[k]);
      }
      return Column{};
    };
    std::string missing;
    auto need = [&](std::string_view wanted) {
      const Column c = find(wanted);
      if (!c.present() && missing.empty()) missing = wanted;
      if (c.present() && !is_number(c.type) && d.problem.empty()) {
        d.problem_field = "Format";
        d.problem = fmt::format("{}.{} has format '{}', not a number", d.name, wanted, c.type);
      }
      return c;
    };
    auto optional = [&](std::string_view wanted) {
      const Column c = find(wanted);
      return is_number(c.type) ? c : Column{};
    };

    // The boot clock: TimeUS (µs) since 2015; before it TimeMS (ms), but GPS's TimeMS was the GPS
    // time of week and its `T` the ms since boot.
    if (const Column us = optional("TimeUS"); us.present()) {
      d.time = us;
      d.time_scale = 1e-6;
    } else if (const Column ms = optional(d.role == Role::kGps ? "T" : "TimeMS"); ms.present()) {
      d.time = ms;
      d.time_scale = 1e-3;
    } else {
      missing = d.role == Role::kGps ? "TimeUS' or 'T" : "TimeUS' or 'TimeMS";
    }
    if (d.role == Role::kAttitude) {
      d.roll = need("Roll");
      d.pitch = need("Pitch");
      d.yaw = need("Yaw");
    } else {
      d.lat = need("Lat");
      d.lng = need("Lng");
      d.alt = need("Alt");
      // Height above home; POS's RelOriginAlt is above the EKF origin, which is not home.
      d.relative_alt = optional(d.role == Role::kPos ? "RelHomeAlt" : "RelAlt");
      if (d.role == Role::kPos && !d.relative_alt.present()) d.relative_alt = optional("RelAlt");
      if (d.role == Role::kGps) {
        d.status = need("Status");
        d.instance = optional("I");  // ArduPilot 4.x logs both receivers as GPS, told apart by I
      }
    }
    if (!missing.empty() && d.problem.empty()) {
      d.problem_field = "Columns";
      d.problem = fmt::format("{} has no column '{}'", d.name, missing);
    }
  }

  void decode(Definition& d, const std::uint8_t* r) {
    ++d.count;
    if (d.role == Role::kNone) {
      if (!d.problem.empty()) count_skip(log_, "bad_format");
      return;
    }
    if (!d.problem.empty()) {
      throw InputError(source_, to_line(d.fmt_record), d.problem_field,
                       fmt::format("FMT at byte {} (used by {} at record {}): {}", d.fmt_offset, d.name,
                                   record_, d.problem));
    }
    const double time_s = value(r, d.time) * d.time_scale;
    const LogPlace place{.message = d.name, .index = record_};
    if (d.role == Role::kAttitude) {
      const double roll = value(r, d.roll), pitch = value(r, d.pitch), yaw = value(r, d.yaw);
      // Degrees; anything past a turn (or pitch past the vertical) is not an attitude.
      if (!(std::abs(roll) <= 360 && std::abs(pitch) <= 90 && std::abs(yaw) <= 360)) {
        count_skip(log_, "bad_attitude");
        return;
      }
      append(log_, LogAttitude{.time_s = time_s,
                               .q_ned_frd =
                                   vehicle::q_ned_frd_from_euler(deg2rad(roll), deg2rad(pitch), deg2rad(yaw)),
                               .place = place});
      return;
    }
    FlightLog& out = d.role == Role::kPos ? pos_ : gps_;
    if (d.role == Role::kGps) {
      if (d.instance.present() && value(r, d.instance) != 0) {
        count_skip(out, "gps_instance");
        return;
      }
      if (!(value(r, d.status) >= 3)) {  // 3: 3D fix; above: DGPS, RTK
        count_skip(out, "no_fix");
        return;
      }
    }
    const Geodetic g{.lat_deg = value(r, d.lat), .lon_deg = value(r, d.lng), .alt_m = value(r, d.alt)};
    if (g.lat_deg == 0 && g.lon_deg == 0) {  // POS before the EKF has an origin
      count_skip(out, "no_position");
      return;
    }
    if (!geodetic_problem(g).field.empty()) {
      count_skip(out, "bad_position");
      return;
    }
    LogPosition p{.time_s = time_s, .geodetic = g, .place = place};
    if (d.relative_alt.present()) {
      const double rel = value(r, d.relative_alt);
      if (std::isfinite(rel)) p.relative_alt_m = rel;
    }
    append(out, std::move(p));
  }

  void choose_positions() {
    const bool use_pos = options_.position == DataflashPositionSource::kPos ||
                         (options_.position == DataflashPositionSource::kAuto && !pos_.positions.empty());
    FlightLog& chosen = use_pos ? pos_ : gps_;
    log_.positions = std::move(chosen.positions);
    for (const auto& [reason, n] : chosen.skipped) count_skip(log_, reason, n);
    log_.notes.emplace_back(use_pos ? "dataflash: positions from POS (the EKF's estimate)"
                                 : "dataflash: positions from GPS records with a 3D fix (the receiver's)");
    if (options_.attitude == DataflashAttitudeSource::kAhr2) {
      log_.notes.emplace_back("dataflash: attitude from AHR2 (the secondary estimate), not ATT");
    }
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& source_;
  DataflashOptions options_;
  std::vector<Definition> definitions_ = std::vector<Definition>(256);  // by type
  FlightLog log_, pos_, gps_;  // POS and GPS positions apart until one is chosen
  DataflashCounts counts_;
  std::int64_t record_ = 0, resync_bytes_ = 0, unknown_types_ = 0;
};

}  // namespace

FlightLog parse_dataflash(std::span<const std::uint8_t> bytes, const std::string& source,
                          const DataflashOptions& options, DataflashCounts* counts) {
  return Parser(bytes, source, options).run(counts);
}

FlightLog read_dataflash(const std::filesystem::path& path, const DataflashOptions& options,
                         DataflashCounts* counts) {
  const auto bytes = read_file_bytes(path);
  return parse_dataflash(bytes, path.string(), options, counts);
}

}  // namespace flyloc::flightlog
