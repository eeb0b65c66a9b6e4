// DJI SRT telemetry (include/flyloc/flightlog/dji_srt.hpp; docs/formats.md, "DJI SRT"). One pass
// over the text with string_views: lines, blank-line separated cues, and in each cue's text the
// tokens the six layout families use. Nothing is allocated per cue but the samples themselves.
#include "flyloc/flightlog/dji_srt.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <system_error>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/vehicle/ned_enu.hpp"

namespace flyloc::flightlog {
namespace {

constexpr std::size_t kNpos = std::string_view::npos;

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_ident(char c) { return is_digit(c) || is_alpha(c) || c == '_'; }
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::size_t skip_blanks(std::string_view s, std::size_t pos) {
  while (pos < s.size() && is_blank(s[pos])) ++pos;
  return pos;
}

// A short printable piece of the input for messages (the input may be binary).
std::string excerpt(std::string_view s) {
  constexpr std::size_t kMax = 24;
  std::string out;
  for (const char c : s.substr(0, kMax)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (s.size() > kMax) out += "...";
  return out;
}

struct Line {
  std::string_view text;
  int number = 0;
};

// What a cue can give; the last cue of a file is kept only if it gives all the cue before it did.
enum Kind : unsigned { kPosition = 1, kAltitude = 2, kAttitude = 4, kGimbal = 8 };

// How a cue's altitude is referenced (the notes say which ones the file had).
enum class AltitudeRef { kNone, kAbsolute, kAboveTakeoff, kUndocumented };

// A date line's time: whole seconds since 1970 as if UTC, and the fraction (kept apart: a double
// of seconds since 1970 would keep only 0.2 µs).
struct DateTime {
  std::int64_t seconds = 0;
  double fraction = 0;
};

struct Cue {
  std::int64_t number = 0;
  int line = 0;  // the cue number's line
  double time_s = 0;
  std::optional<DateTime> date;  // kDateLine: the date line
  bool has_position = false, no_fix = false, no_height = false;
  const char* position_message = "";
  Geodetic geodetic{};
  std::optional<double> relative_alt_m;
  AltitudeRef altitude_ref = AltitudeRef::kNone;
  std::optional<std::array<double, 3>> aircraft_pry_deg, gimbal_pry_deg;
  const char* gimbal_message = "";
  unsigned kinds = 0;
};

// Howard Hinnant's days_from_civil: days from 1970-01-01 of a proleptic Gregorian date.
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

class SrtReader {
 public:
  SrtReader(const std::string& source, const DjiSrtOptions& options) : source_(source), options_(options) {
    log_.source = source;
    log_.format = "dji-srt";
    log_.time_axis = LogTime::kRelative;
  }

  FlightLog read(std::string_view text) {
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
    const std::size_t estimate = text.size() / 128 + 1;  // cues are 60..600 bytes
    log_.positions.reserve(estimate);
    std::vector<Line> block;
    std::string_view rest = text;
    int number = 0;
    while (!rest.empty()) {
      ++number;
      const auto nl = rest.find('\n');
      std::string_view line = rest.substr(0, nl);
      rest = nl == kNpos ? std::string_view{} : rest.substr(nl + 1);
      if (line.ends_with('\r')) line.remove_suffix(1);
      if (trim(line).empty()) {
        if (!block.empty()) take(block, /*open=*/false);
        block.clear();
        continue;
      }
      block.push_back({line, number});
    }
    if (!block.empty()) take(block, /*open=*/true);
    if (cues_ == 0) {
      if (log_.skipped.contains("truncated")) {
        throw InputError(source_, last_line_, "", "the only cue is cut short (no complete cue)");
      }
      throw InputError(source_, 0, "",
                       "no SubRip cues (a cue is a number, a timecode line and text, then a blank line)");
    }
    add_notes();
    return std::move(log_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& field, const std::string& message) const {
    throw InputError(source_, line, field, message);
  }

  // A block of non-blank lines is one cue. A cue with a line that leaves a '[' or '(' open was cut
  // short (broken_incomplete2.SRT has one in the middle): dropped and counted as truncated. The
  // last cue, when no blank line follows it, may be cut anywhere: dropped too when it fails to
  // parse or gives less than the cue before it.
  void take(const std::vector<Line>& block, bool open) {
    last_line_ = block.front().number;
    if (cut_short(block)) {  // a line cut off inside a bracket, anywhere in the file
      count_skip(log_, "truncated");
      return;
    }
    if (!open) {
      use(parse(block));
      return;
    }
    Cue cue;
    try {
      cue = parse(block);
    } catch (const InputError&) {
      if (cues_ == 0) throw;  // the only cue: its own error says more than "cut short"
      count_skip(log_, "truncated");
      return;
    }
    if (cues_ > 0 && (previous_kinds_ & ~cue.kinds) != 0) {
      count_skip(log_, "truncated");
      return;
    }
    use(cue);
  }

  Cue parse(const std::vector<Line>& block) {
    Cue cue;
    cue.line = block.front().number;
    const std::string_view number_text = trim(block.front().text);
    const auto [end, ec] = std::from_chars(number_text.data(), number_text.data() + number_text.size(), cue.number);
    if (number_text.empty() || ec != std::errc() || end != number_text.data() + number_text.size() || cue.number < 0) {
      fail(cue.line, "cue", "expected the cue's number, got '" + excerpt(number_text) + "'");
    }
    std::size_t first_text = 1;
    std::optional<double> timecode;
    if (block.size() > 1 && block[1].text.find("-->") != kNpos) {
      timecode = parse_timecode_line(block[1]);
      first_text = 2;
    }
    if (!time_mode_) {  // the first cue decides
      time_mode_ = timecode ? options_.time : DjiSrtTime::kDateLine;
      no_timecodes_ = !timecode;
    }
    if (*time_mode_ == DjiSrtTime::kTimecode) {
      if (!timecode) fail(cue.line, "timecode", "cue " + std::to_string(cue.number) + " has no timecode line");
      cue.time_s = *timecode;
    }
    std::optional<double> barometer, hb, h, rel_alt, abs_alt, altitude;
    std::optional<double> latitude, longitude, gb_yaw, gb_pitch, gb_roll;
    int latitude_line = 0, longitude_line = 0, gimbal_line = 0, position_line = 0;
    std::optional<std::array<double, 3>> gps;
    bool gps_lat_first = false;
    bool fix_na = false, height_na = false, gimbal_na = false;  // a value that reads N/A
    for (std::size_t i = first_text; i < block.size(); ++i) {
      const std::string_view s = block[i].text;
      const int ln = block[i].number;
      if (*time_mode_ == DjiSrtTime::kDateLine && !cue.date) cue.date = find_date(s, ln);
      // key: value pairs (the bracket families, BAROMETER:, Hb:)
      for (std::size_t c = s.find(':'); c != kNpos; c = s.find(':', c + 1)) {
        std::size_t e = c;
        while (e > 0 && s[e - 1] == ' ') --e;
        std::size_t b = e;
        while (b > 0 && is_ident(s[b - 1])) --b;
        const std::string_view key = s.substr(b, e - b);
        std::optional<double>* slot = nullptr;
        bool height = false;
        if (key == "latitude") {
          slot = &latitude;
          if (!latitude) latitude_line = ln;
        } else if (key == "longitude" || key == "longtitude") {
          slot = &longitude;
          if (!longitude) longitude_line = ln;
        } else if (key == "rel_alt") {
          slot = &rel_alt;
        } else if (key == "abs_alt") {
          slot = &abs_alt;
        } else if (key == "altitude") {
          slot = &altitude;
        } else if (key == "gb_yaw") {
          slot = &gb_yaw;
        } else if (key == "gb_pitch") {
          slot = &gb_pitch;
        } else if (key == "gb_roll") {
          slot = &gb_roll;
        } else if (key == "BAROMETER") {
          slot = &barometer;
          height = true;
        } else if (key == "Hb") {
          slot = &hb;
          height = true;
        }
        if (slot == nullptr || slot->has_value()) continue;  // unknown key, or a repeat: the first wins
        if (key.starts_with("gb_") && gimbal_line == 0) gimbal_line = ln;
        std::size_t pos = skip_blanks(s, c + 1);
        if (is_na(s, pos)) {
          if (slot == &latitude || slot == &longitude) {
            fix_na = true;
          } else if (key.starts_with("gb_")) {
            gimbal_na = true;
          } else {
            height_na = true;
          }
          continue;
        }
        const double v = number_at(s, pos, ln, key);
        if (height && pos < s.size() && (s[pos] == 'M' || s[pos] == 'm')) ++pos;
        if (pos < s.size() && !is_blank(s[pos]) && s[pos] != ']' && s[pos] != ',') {
          fail(ln, std::string(key), "not a number: '" + excerpt(s.substr(c + 1)) + "'");
        }
        *slot = v;
      }
      // GPS(..), F.PRY (..), G.PRY (..) tuples (families 1-3)
      if (const auto at = find_tuple(s, "GPS"); at != kNpos && !gps) {
        bool metres = false;
        const auto t = tuple_at(s, at, ln, "GPS", 2, &metres);
        // GPS(N/A,N/A,3) before a lock (mavic_pro_buggy.SRT): no fix, like 0, 0
        gps = std::array<double, 3>{t[0].value_or(0.0), t[1].value_or(0.0), t[2].value_or(0.0)};
        if (!t[0] || !t[1]) fix_na = true;
        gps_lat_first = metres;  // Matrice 300: GPS(lat,lon,altM)
        position_line = ln;
        if (const auto hat = find_height_h(s); hat != kNpos && is_na(s, hat)) {
          height_na = true;
        } else if (hat != kNpos) {  // family 2: ", H 85.80m,"
          std::size_t pos = hat;
          h = number_at(s, pos, ln, "H");
          if (pos < s.size() && (s[pos] == 'm' || s[pos] == 'M')) ++pos;
          if (pos < s.size() && !is_blank(s[pos]) && s[pos] != ',') {
            fail(ln, "H", "not a number: '" + excerpt(s.substr(hat)) + "'");
          }
        }
      }
      if (const auto at = find_tuple(s, "F.PRY"); at != kNpos && !cue.aircraft_pry_deg) {
        cue.aircraft_pry_deg = angles(tuple_at(s, at, ln, "F.PRY", 3, nullptr), ln, "F.PRY");
      }
      if (const auto at = find_tuple(s, "G.PRY"); at != kNpos && !cue.gimbal_pry_deg) {
        cue.gimbal_pry_deg = angles(tuple_at(s, at, ln, "G.PRY", 3, nullptr), ln, "G.PRY");
        if (cue.gimbal_pry_deg) cue.gimbal_message = "G.PRY";
      }
    }
    if (*time_mode_ == DjiSrtTime::kDateLine && !cue.date) {
      fail(cue.line, "date", "cue " + std::to_string(cue.number) + " has no date line (YYYY-MM-DD hh:mm:ss) to time it");
    }

    // The position: bracket keys first, else the GPS tuple.
    const bool bracket = latitude || longitude || fix_na;
    if (bracket) {
      if (!fix_na && !latitude) fail(longitude_line, "latitude", "a longitude without a latitude");
      if (!fix_na && !longitude) fail(latitude_line, "longitude", "a latitude without a longitude");
      cue.geodetic.lat_deg = latitude.value_or(0.0);
      cue.geodetic.lon_deg = longitude.value_or(0.0);
      cue.position_message = "latitude";
      position_line = latitude_line;
      cue.relative_alt_m = rel_alt;
      if (abs_alt) {
        cue.geodetic.alt_m = *abs_alt;
        cue.altitude_ref = AltitudeRef::kAbsolute;
      } else if (rel_alt) {
        cue.geodetic.alt_m = *rel_alt;
        cue.altitude_ref = AltitudeRef::kAboveTakeoff;
      } else if (altitude) {
        cue.geodetic.alt_m = *altitude;
        cue.altitude_ref = AltitudeRef::kUndocumented;
      }
    } else if (gps) {
      cue.geodetic.lat_deg = gps_lat_first ? (*gps)[0] : (*gps)[1];
      cue.geodetic.lon_deg = gps_lat_first ? (*gps)[1] : (*gps)[0];
      cue.position_message = "GPS";
      // The GPS tuple's third number is the satellite count (families 1, 2) or an altitude that
      // reads 0.0M throughout the Matrice 300 sample: the height is BAROMETER, Hb or H.
      cue.relative_alt_m = barometer ? barometer : hb ? hb : h;
      if (cue.relative_alt_m) {
        cue.geodetic.alt_m = *cue.relative_alt_m;
        cue.altitude_ref = AltitudeRef::kAboveTakeoff;
      }
    }
    if (bracket || gps) {
      cue.kinds |= kPosition;
      if (cue.altitude_ref != AltitudeRef::kNone || height_na) cue.kinds |= kAltitude;
      if (fix_na || (cue.geodetic.lat_deg == 0 && cue.geodetic.lon_deg == 0)) {
        cue.no_fix = true;  // DJI writes 0, 0 (or N/A) before a GPS lock
      } else if (height_na) {
        cue.no_height = true;  // a height of N/A: the position would sit at another altitude
      } else {
        if (const auto bad = geodetic_problem(cue.geodetic); !bad.field.empty()) {
          const char* field = bad.field == "lat_deg" ? "latitude" : bad.field == "lon_deg" ? "longitude" : "altitude";
          fail(position_line, field, bad.message);
        }
        if (cue.relative_alt_m && !(std::abs(*cue.relative_alt_m) <= kMaxAltitudeM)) {
          fail(position_line, "height", fmt::format("height {} m above take-off is not plausible", *cue.relative_alt_m));
        }
        cue.has_position = true;
      }
    }
    if ((gb_yaw || gb_pitch || gb_roll) && !gimbal_na) {
      if (!gb_yaw || !gb_pitch) fail(gimbal_line, "gb_yaw", "gimbal angles need gb_yaw and gb_pitch");
      if (!cue.gimbal_pry_deg) {
        cue.gimbal_pry_deg = angles({{*gb_pitch, gb_roll.value_or(0.0), *gb_yaw}}, gimbal_line, "gb_yaw");
        cue.gimbal_message = "gb_yaw";
      }
    }
    if (cue.aircraft_pry_deg) cue.kinds |= kAttitude;
    if (cue.gimbal_pry_deg) cue.kinds |= kGimbal;
    return cue;
  }

  void use(const Cue& cue) {
    ++cues_;
    previous_kinds_ = cue.kinds;
    double t = cue.time_s;
    if (*time_mode_ == DjiSrtTime::kDateLine) {
      if (!first_date_) first_date_ = cue.date;
      t = static_cast<double>(cue.date->seconds - first_date_->seconds) + (cue.date->fraction - first_date_->fraction);
    }
    if (cue.no_fix) {
      count_skip(log_, "no_fix");
    } else if (cue.no_height) {
      count_skip(log_, "no_height");
    } else if (cue.has_position) {
      if (append(log_, LogPosition{.time_s = t,
                                   .geodetic = cue.geodetic,
                                   .local_ned = std::nullopt,
                                   .relative_alt_m = cue.relative_alt_m,
                                   .place = {cue.position_message, cue.number}})) {
        altitude_refs_ |= 1u << static_cast<unsigned>(cue.altitude_ref);
      }
    } else {
      count_skip(log_, "no_position");
    }
    if (cue.aircraft_pry_deg) {
      ++attitude_cues_;
      const auto& a = *cue.aircraft_pry_deg;  // pitch, roll, yaw
      append(log_, LogAttitude{.time_s = t,
                               .q_ned_frd = vehicle::q_ned_frd_from_euler(deg2rad(a[1]), deg2rad(a[0]), deg2rad(a[2])),
                               .place = {"F.PRY", cue.number}});
    }
    if (cue.gimbal_pry_deg) {
      ++gimbal_cues_;
      if (cue.gimbal_message[0] == 'g') gb_gimbal_ = true;
      const auto& g = *cue.gimbal_pry_deg;
      append(log_, LogGimbal{.time_s = t,
                             .q = vehicle::q_ned_frd_from_euler(deg2rad(g[1]), deg2rad(g[0]), deg2rad(g[2])),
                             .reference = GimbalReference::kEarth,
                             .place = {cue.gimbal_message, cue.number}});
    }
  }

  // "HH:MM:SS,mmm --> HH:MM:SS,mmm": the start, s (the end is checked, not used). Seconds may
  // read 60.
  double parse_timecode_line(const Line& line) const {
    const std::string_view s = line.text;
    const auto arrow = s.find("-->");
    const auto start = timecode(trim(s.substr(0, arrow)));
    const auto stop = timecode(trim(s.substr(arrow + 3)));
    if (!start || !stop) {
      fail(line.number, "timecode", "expected 'HH:MM:SS,mmm --> HH:MM:SS,mmm', got '" + excerpt(s) + "'");
    }
    return *start;
  }

  static std::optional<unsigned> digits(std::string_view s, std::size_t& pos, std::size_t min, std::size_t max) {
    std::size_t n = 0;
    unsigned v = 0;
    while (pos + n < s.size() && n < max && is_digit(s[pos + n])) v = v * 10 + static_cast<unsigned>(s[pos + n++] - '0');
    if (n < min) return std::nullopt;
    pos += n;
    return v;
  }

  // Decimal digits after a separator, as a fraction of a second.
  static double fraction(std::string_view s, std::size_t& pos) {
    double f = 0, scale = 0.1;
    for (std::size_t n = 0; pos < s.size() && is_digit(s[pos]); ++pos, ++n, scale /= 10) {
      if (n < 9) f += (s[pos] - '0') * scale;
    }
    return f;
  }

  static std::optional<double> timecode(std::string_view s) {
    std::size_t pos = 0;
    const auto h = digits(s, pos, 1, 6);
    if (!h || pos >= s.size() || s[pos++] != ':') return std::nullopt;
    const auto m = digits(s, pos, 2, 2);
    if (!m || *m > 59 || pos >= s.size() || s[pos++] != ':') return std::nullopt;
    const auto sec = digits(s, pos, 2, 2);
    if (!sec || *sec > 60) return std::nullopt;  // the Matrice 300 ends cues at "00:00:60,000"
    double f = 0;
    if (pos < s.size() && (s[pos] == ',' || s[pos] == '.')) {
      ++pos;
      if (pos >= s.size() || !is_digit(s[pos])) return std::nullopt;
      f = fraction(s, pos);
    }
    if (pos != s.size()) return std::nullopt;
    return *h * 3600.0 + *m * 60.0 + *sec + f;
  }

  // The first "YYYY-MM-DD hh:mm:ss[.fff | ,mmm[,uuu]]" (or with '.' between the date's parts) in
  // the line, as if UTC (DJI writes local time without a zone; only differences are used).
  // nullopt when the line has none.
  std::optional<DateTime> find_date(std::string_view s, int ln) const {
    for (std::size_t i = 0; i + 4 < s.size(); ++i) {
      if (!is_digit(s[i]) || (i > 0 && is_ident(s[i - 1]))) continue;
      std::size_t pos = i;
      const auto y = digits(s, pos, 4, 4);
      if (!y || pos >= s.size() || (s[pos] != '-' && s[pos] != '.')) continue;
      const char sep = s[pos++];
      const auto mo = digits(s, pos, 1, 2);
      if (!mo || pos >= s.size() || s[pos++] != sep) continue;
      const auto d = digits(s, pos, 1, 2);
      if (!d || pos >= s.size() || (s[pos] != ' ' && s[pos] != 'T')) continue;
      pos = skip_blanks(s, pos + 1);
      const auto h = digits(s, pos, 1, 2);
      if (!h || pos >= s.size() || s[pos++] != ':') continue;
      const auto mi = digits(s, pos, 2, 2);
      if (!mi || pos >= s.size() || s[pos++] != ':') continue;
      const auto sec = digits(s, pos, 2, 2);
      if (!sec) continue;
      if (*mo < 1 || *mo > 12 || *d < 1 || *d > 31 || *h > 23 || *mi > 59 || *sec > 60) {
        fail(ln, "date", "not a date and time: '" + excerpt(s.substr(i)) + "'");
      }
      double f = 0;
      if (pos + 1 < s.size() && (s[pos] == ',' || s[pos] == '.') && is_digit(s[pos + 1])) {
        ++pos;
        f = fraction(s, pos);
        // ",mmm,uuu" (Mavic 2 era): the microseconds after the milliseconds
        std::size_t p = pos + 1;
        if (pos < s.size() && s[pos] == ',' && digits(s, p, 3, 3) && (p == s.size() || !is_digit(s[p]))) {
          std::size_t q = pos + 1;
          f += fraction(s, q) / 1000;
        }
      }
      return DateTime{.seconds = days_from_civil(*y, *mo, *d) * 86400 + *h * 3600 + *mi * 60 + *sec, .fraction = f};
    }
    return std::nullopt;
  }

  // A number at s[pos] (a leading '+' allowed), pos moved past it; InputError when there is none
  // or it is not finite.
  double number_at(std::string_view s, std::size_t& pos, int ln, std::string_view field) const {
    std::size_t p = pos;
    if (p < s.size() && s[p] == '+') ++p;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data() + p, s.data() + s.size(), v);
    if (ec == std::errc::invalid_argument || end == s.data() + p || (p > pos && p < s.size() && s[p] == '-')) {
      fail(ln, std::string(field), "not a number: '" + excerpt(s.substr(pos)) + "'");
    }
    if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
      fail(ln, std::string(field), "not a finite number: '" + excerpt(s.substr(pos)) + "'");
    }
    pos = static_cast<std::size_t>(end - s.data());
    return v;
  }

  // DJI writes N/A (or n/a) for a value it does not have.
  static bool is_na(std::string_view s, std::size_t pos) {
    const std::string_view v = s.substr(std::min(pos, s.size()), 3);
    return v == "N/A" || v == "n/a";
  }

  // Where `name` followed by optional blanks and '(' starts in s (at the '('), as a word.
  static std::size_t find_tuple(std::string_view s, std::string_view name) {
    for (std::size_t at = s.find(name); at != kNpos; at = s.find(name, at + 1)) {
      if (at > 0 && (is_ident(s[at - 1]) || s[at - 1] == '.')) continue;
      const std::size_t open = skip_blanks(s, at + name.size());
      if (open < s.size() && s[open] == '(') return open;
    }
    return kNpos;
  }

  // Family 2's height token "H 85.80m": where its number starts, or npos.
  static std::size_t find_height_h(std::string_view s) {
    for (std::size_t at = s.find("H "); at != kNpos; at = s.find("H ", at + 1)) {
      if (at > 0 && (is_ident(s[at - 1]) || s[at - 1] == '.')) continue;
      const std::size_t num = skip_blanks(s, at + 1);
      if (num < s.size() && (is_digit(s[num]) || s[num] == '-' || s[num] == '+' || is_na(s, num))) return num;
    }
    return kNpos;
  }

  // "(a, b[, c])" at s[open]: each number may carry a unit (m, M, °), or be N/A (nullopt);
  // `metres` says whether the third one was in metres ("0.0M"). At least `min_count` values.
  using Tuple = std::array<std::optional<double>, 3>;
  Tuple tuple_at(std::string_view s, std::size_t open, int ln, const char* field, int min_count, bool* metres) const {
    Tuple v{};
    int count = 0;
    std::size_t pos = open + 1;
    for (;;) {
      pos = skip_blanks(s, pos);
      if (count == 3) fail(ln, field, "more than 3 numbers in '" + excerpt(s.substr(open)) + "'");
      if (is_na(s, pos)) {
        pos += 3;
      } else {
        v[static_cast<std::size_t>(count)] = number_at(s, pos, ln, field);
      }
      ++count;
      if (pos < s.size() && (s[pos] == 'm' || s[pos] == 'M')) {
        if (count == 3 && metres != nullptr) *metres = true;
        ++pos;
      } else if (s.substr(pos).starts_with("\xC2\xB0")) {  // UTF-8 degree sign
        pos += 2;
      }
      pos = skip_blanks(s, pos);
      if (pos < s.size() && s[pos] == ',') {
        ++pos;
        continue;
      }
      if (pos < s.size() && s[pos] == ')') break;
      fail(ln, field, "expected ',' or ')' in '" + excerpt(s.substr(open)) + "'");
    }
    if (count < min_count) fail(ln, field, fmt::format("expected {} numbers in '{}'", min_count, excerpt(s.substr(open))));
    return v;
  }

  // Pitch, roll, yaw in degrees, each within a turn of zero; nullopt when one is N/A.
  std::optional<std::array<double, 3>> angles(const Tuple& pry, int ln, const char* field) const {
    std::array<double, 3> out{};
    for (std::size_t i = 0; i < 3; ++i) {
      if (!pry[i]) return std::nullopt;
      if (!(std::abs(*pry[i]) <= 360)) fail(ln, field, fmt::format("angle {} deg is outside [-360, 360]", *pry[i]));
      out[i] = *pry[i];
    }
    return out;
  }

  static bool cut_short(const std::vector<Line>& block) {
    for (const Line& line : block) {
      int square = 0, round = 0;
      for (const char c : line.text) {
        square += c == '[' ? 1 : c == ']' ? -1 : 0;
        round += c == '(' ? 1 : c == ')' ? -1 : 0;
      }
      if (square > 0 || round > 0) return true;
    }
    return false;
  }

  void add_notes() {
    auto& notes = log_.notes;
    if (*time_mode_ == DjiSrtTime::kDateLine) {
      notes.emplace_back(no_timecodes_ ? "time from the cues' date lines, relative to the first cue (the file has no timecodes)"
                                    : "time from the cues' date lines, relative to the first cue (not the video's timecodes)");
    }
    const auto had = [&](AltitudeRef r) { return (altitude_refs_ & (1u << static_cast<unsigned>(r))) != 0; };
    if (had(AltitudeRef::kAboveTakeoff)) {
      notes.emplace_back("alt_m is the height above take-off or home (BAROMETER, Hb, H or rel_alt), not above sea level");
    }
    if (had(AltitudeRef::kUndocumented)) {
      notes.emplace_back("alt_m is the cues' 'altitude', which DJI does not document as above take-off or above sea level");
    }
    if (had(AltitudeRef::kNone)) notes.emplace_back("positions without any altitude have alt_m 0 (horizontal only)");
    if (log_.positions.empty()) notes.emplace_back("no position in the file");
    if (attitude_cues_ == 0 && gimbal_cues_ == 0) {
      notes.emplace_back("no attitude in the file: neither the aircraft's (F.PRY) nor the gimbal's angles");
    } else if (attitude_cues_ == 0) {
      notes.emplace_back("no aircraft attitude in the file: only the gimbal's angles (relative to north and the horizon)");
    } else if (attitude_cues_ < cues_) {
      notes.emplace_back(fmt::format("aircraft attitude (F.PRY) in {} of {} cues", attitude_cues_, cues_));
    }
    if (attitude_cues_ > 0 && gimbal_cues_ == 0) {
      notes.emplace_back("no gimbal angles in the file: only the aircraft's attitude (F.PRY)");
    } else if (gimbal_cues_ > 0 && gimbal_cues_ < cues_) {
      notes.emplace_back(fmt::format("gimbal angles in {} of {} cues", gimbal_cues_, cues_));
    }
    if (gb_gimbal_) {
      notes.emplace_back("gb_yaw is taken as a heading from north, like G.PRY's yaw (DJI does not document it)");
    }
  }

  const std::string& source_;
  const DjiSrtOptions& options_;
  FlightLog log_;
  std::optional<DjiSrtTime> time_mode_;
  bool no_timecodes_ = false;
  std::optional<DateTime> first_date_;
  std::int64_t cues_ = 0, attitude_cues_ = 0, gimbal_cues_ = 0;
  unsigned previous_kinds_ = 0, altitude_refs_ = 0;
  bool gb_gimbal_ = false;
  int last_line_ = 0;
};

}  // namespace

FlightLog parse_dji_srt(std::string_view text, const std::string& source, const DjiSrtOptions& options) {
  return SrtReader(source, options).read(text);
}

FlightLog read_dji_srt(const std::filesystem::path& path, const DjiSrtOptions& options) {
  const auto bytes = read_file_bytes(path);
  return parse_dji_srt(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string(),
                       options);
}

}  // namespace flyloc::flightlog
