#include "flyloc/flightlog/ulog.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cmath>
#include <optional>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/flightlog/flight_log.hpp"

// The format: PX4 "ULog File Format" (docs.px4.io, dev_log/ulog_file_format); what is read and
// why: docs/formats.md, "PX4 ULog".

namespace flyloc::flightlog {

std::string UlogOptions::validate() const {
  if (instance < 0 || instance > 255) return "instance must be a multi_id from 0 to 255";
  if (gimbal_instance < 0 || gimbal_instance > 255) {
    return "gimbal_instance must be a multi_id from 0 to 255";
  }
  return {};
}

namespace {

constexpr std::array<std::uint8_t, 7> kMagic{0x55, 0x4C, 0x6F, 0x67, 0x01, 0x12, 0x35};
constexpr std::array<std::uint8_t, 8> kSyncMagic{0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr std::size_t kHeaderSize = 16;
constexpr std::size_t kMessageHeaderSize = 3;
constexpr std::size_t kFlagBitsSize = 40;  // compat[8], incompat[8], appended_offsets[3]
constexpr std::uint8_t kIncompatDataAppended = 0x01;
constexpr int kMaxNesting = 32;               // deeper nested formats are rejected
constexpr std::uint64_t kMaxFormatSize = 1u << 24;  // far above any message (msg_size is 16 bits)
// A header with an unknown type that is 0, empty or this long is corruption, not a message type
// newer than this reader (pyulog's rule); the reader then looks for the next sync message.
constexpr std::uint16_t kMaxUnknownSize = 10000;
// A start time after 1e15 µs (31.7 years since boot) is wall-clock-like (PX4 SITL writes such).
constexpr std::uint64_t kWallClockLikeUs = 1'000'000'000'000'000ULL;

std::uint64_t load_le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

enum class Base : std::uint8_t {
  kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64, kFloat, kDouble, kBool, kChar,
  kNested,
};

struct BaseType {
  std::string_view name;
  Base base;
  std::uint32_t size;
};
constexpr std::array<BaseType, 12> kBaseTypes{{
    {"int8_t", Base::kInt8, 1},     {"uint8_t", Base::kUInt8, 1},   {"int16_t", Base::kInt16, 2},
    {"uint16_t", Base::kUInt16, 2}, {"int32_t", Base::kInt32, 4},   {"uint32_t", Base::kUInt32, 4},
    {"int64_t", Base::kInt64, 8},   {"uint64_t", Base::kUInt64, 8}, {"float", Base::kFloat, 4},
    {"double", Base::kDouble, 8},   {"bool", Base::kBool, 1},       {"char", Base::kChar, 1},
}};

std::optional<BaseType> base_type(std::string_view name) {
  for (const auto& b : kBaseTypes) {
    if (b.name == name) return b;
  }
  return std::nullopt;
}

std::uint32_t base_size(Base b) {
  for (const auto& t : kBaseTypes) {
    if (t.base == b) return t.size;
  }
  return 0;
}

bool is_integer(Base b) { return b <= Base::kUInt64; }
bool is_real(Base b) { return b == Base::kFloat || b == Base::kDouble; }
bool is_flag(Base b) { return b == Base::kBool || b == Base::kUInt8 || b == Base::kInt8; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\0')) s.remove_suffix(1);
  return s;
}

/// One field of an `F` definition: "type name" or "type[count] name".
struct FieldDef {
  std::string_view type;
  std::uint32_t count = 1;
  std::string_view name;
};

/// Parses one field; returns a sentence saying what is wrong, empty when it parsed.
std::string parse_field(std::string_view text, FieldDef& out) {
  text = trim(text);
  const auto space = text.find(' ');
  if (space == std::string_view::npos) return fmt::format("field '{}' is not \"type name\"", text);
  std::string_view type = text.substr(0, space);
  out.name = trim(text.substr(space + 1));
  if (out.name.empty()) return fmt::format("field '{}' has no name", text);
  out.count = 1;
  if (const auto open = type.find('['); open != std::string_view::npos) {
    if (type.back() != ']' || open + 2 >= type.size()) {
      return fmt::format("field '{}': bad array type '{}'", out.name, type);
    }
    const std::string_view digits = type.substr(open + 1, type.size() - open - 2);
    if (digits.empty() || digits.size() > 5 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return fmt::format("field '{}': bad array length in '{}'", out.name, type);
    }
    std::uint32_t n = 0;
    for (const char c : digits) n = n * 10 + static_cast<std::uint32_t>(c - '0');
    out.count = n;
    type = type.substr(0, open);
  }
  if (type.empty()) return fmt::format("field '{}' has no type", out.name);
  out.type = type;
  return {};
}

/// Calls f(field_text) for each ';'-separated field of a definition.
template <typename F>
void for_each_field(std::string_view fields, F&& f) {
  while (!fields.empty()) {
    const auto end = fields.find(';');
    const std::string_view one = fields.substr(0, end);
    if (!trim(one).empty()) f(one);
    if (end == std::string_view::npos) break;
    fields.remove_prefix(end + 1);
  }
}

/// A top-level field of a topic's format, located in its data.
struct FieldRef {
  bool present = false;
  Base base = Base::kNested;
  std::uint32_t offset = 0, count = 0;
};

enum class Role : std::uint8_t { kNone, kAttitude, kGlobal, kLocal, kGimbal };

/// How to decode the data of one subscription that is read.
struct Decoder {
  Role role = Role::kNone;
  std::string topic;
  std::uint64_t format_size = 0;
  FieldRef timestamp, q, lat, lon, alt, lat_lon_valid, alt_valid, x, y, z, ref_lat, ref_lon,
      ref_alt, xy_valid, z_valid, xy_global, z_global, device_flags;
  std::int64_t long_payloads = 0;
};

struct Subscription {
  std::string_view name;
  int multi_id = 0;
  int decoder = -1;  // index into decoders, -1 when not read
  std::int64_t samples = 0;
};

struct LocalSample {
  LogPosition position;
  std::optional<Geodetic> ref;  // the origin this sample announced
};

/// A data payload and the reads of its fields; a read past its end is a missing field.
class Payload {
 public:
  explicit Payload(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}

  bool real(const FieldRef& f, std::uint32_t i, double& out) const {
    const std::uint8_t* p = at(f, i);
    if (p == nullptr) return false;
    if (f.base == Base::kFloat) {
      out = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(load_le(p, 4))));
    } else {
      out = std::bit_cast<double>(load_le(p, 8));
    }
    return true;
  }
  bool integer(const FieldRef& f, std::uint64_t& out) const {
    const std::uint8_t* p = at(f, 0);
    if (p == nullptr) return false;
    out = load_le(p, base_size(f.base));
    return true;
  }
  /// An optional flag: true when the format lacks it; false when the payload lacks it.
  bool flag(const FieldRef& f, bool& out) const {
    if (!f.present) {
      out = true;
      return true;
    }
    std::uint64_t v = 0;
    if (!integer(f, v)) return false;
    out = v != 0;
    return true;
  }

 private:
  const std::uint8_t* at(const FieldRef& f, std::uint32_t i) const {
    const std::uint64_t size = base_size(f.base);
    const std::uint64_t begin = f.offset + static_cast<std::uint64_t>(i) * size;
    if (begin + size > bytes_.size()) return nullptr;
    return bytes_.data() + begin;
  }
  std::span<const std::uint8_t> bytes_;
};

bool same_geodetic(const Geodetic& a, const Geodetic& b) {
  return a.lat_deg == b.lat_deg && a.lon_deg == b.lon_deg && a.alt_m == b.alt_m;
}

class Reader {
 public:
  Reader(std::span<const std::uint8_t> bytes, const std::string& source, const UlogOptions& options)
      : bytes_(bytes), source_(source), options_(options) {
    const std::string suffix = options.ground_truth ? "_groundtruth" : "";
    attitude_topic_ = "vehicle_attitude" + suffix;
    global_topic_ = "vehicle_global_position" + suffix;
    local_topic_ = "vehicle_local_position" + suffix;
    log_.source = source;
    log_.format = "ulog";
    log_.time_axis = LogTime::kBoot;
  }

  FlightLog read(UlogSummary* summary) {
    read_header();
    const std::vector<std::pair<std::size_t, std::size_t>> sections = read_flag_bits();
    for (std::size_t i = 0; i < sections.size(); ++i) {
      read_section(i == 0 ? pos_ : sections[i].first, sections[i].second);
    }
    appended_sections_ = static_cast<int>(sections.size()) - 1;
    finish();
    if (summary != nullptr) fill(*summary);
    return std::move(log_);
  }

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(source_, line(), field, message);
  }
  [[nodiscard]] int line() const {
    return static_cast<int>(std::min<std::int64_t>(message_index_, INT_MAX));
  }

  void read_header() {
    if (bytes_.size() < kHeaderSize) {
      throw InputError(source_, 0, "header",
                       fmt::format("the file is {} bytes, shorter than the 16-byte ULog header",
                                   bytes_.size()));
    }
    if (!std::equal(kMagic.begin(), kMagic.end(), bytes_.begin())) {
      throw InputError(source_, 0, "header", "not a ULog file (its first 7 bytes are not the ULog magic)");
    }
    version_ = bytes_[7];
    if (version_ > 1) {
      throw InputError(source_, 0, "version",
                       fmt::format("ULog version {} is not supported (0 and 1 are)", version_));
    }
    start_time_us_ = load_le(bytes_.data() + 8, 8);
    pos_ = kHeaderSize;
  }

  /// The flag bits message, when the first message is one: checks the incompatible flags and
  /// returns the sections to read, [begin, end) in bytes: the log, then each appended-data
  /// section (the log may end with a cut-off message just before the first of them).
  std::vector<std::pair<std::size_t, std::size_t>> read_flag_bits() {
    std::vector<std::pair<std::size_t, std::size_t>> sections{{pos_, bytes_.size()}};
    if (bytes_.size() - pos_ < kMessageHeaderSize || bytes_[pos_ + 2] != 'B') return sections;
    const std::size_t size = load_le(bytes_.data() + pos_, 2);
    message_index_ = 1;
    ++type_counts_['B'];
    if (size < kFlagBitsSize || pos_ + kMessageHeaderSize + size > bytes_.size()) {
      fail("flag_bits", fmt::format("the flag bits message is {} bytes (of which {} in the file), "
                                    "it needs {}",
                                    size, bytes_.size() - pos_ - kMessageHeaderSize, kFlagBitsSize));
    }
    const std::uint8_t* body = bytes_.data() + pos_ + kMessageHeaderSize;
    const std::uint8_t* incompat = body + 8;
    if ((incompat[0] & ~kIncompatDataAppended) != 0 ||
        std::any_of(incompat + 1, incompat + 8, [](std::uint8_t b) { return b != 0; })) {
      fail("incompat_flags",
           "the log sets incompatible flag bits this reader does not know; it cannot be read safely");
    }
    pos_ += kMessageHeaderSize + size;
    if ((incompat[0] & kIncompatDataAppended) == 0) return sections;
    std::size_t last = pos_;
    for (int i = 0; i < 3; ++i) {
      const std::uint64_t offset = load_le(body + 16 + 8 * i, 8);
      if (offset == 0) continue;
      if (offset <= last || offset > bytes_.size()) {
        count_skip(log_, "bad_appended_offset");
        continue;
      }
      sections.back().second = static_cast<std::size_t>(offset);
      sections.emplace_back(static_cast<std::size_t>(offset), bytes_.size());
      last = static_cast<std::size_t>(offset);
    }
    return sections;
  }

  static bool known_type(std::uint8_t type) {
    constexpr std::string_view kKnown = "BFIMPQARDLCSO";
    return kKnown.find(static_cast<char>(type)) != std::string_view::npos;
  }

  void read_section(std::size_t pos, std::size_t end) {
    while (pos < end) {
      if (end - pos < kMessageHeaderSize) {
        cut_off(pos, end);
        return;
      }
      const auto size = static_cast<std::uint16_t>(load_le(bytes_.data() + pos, 2));
      const std::uint8_t type = bytes_[pos + 2];
      if (!known_type(type) && (type == 0 || size == 0 || size > kMaxUnknownSize)) {
        pos = resync(pos, end);
        continue;
      }
      if (end - pos - kMessageHeaderSize < size) {
        cut_off(pos, end);
        return;
      }
      ++message_index_;
      ++type_counts_[type];
      message(type, bytes_.subspan(pos + kMessageHeaderSize, size));
      pos += kMessageHeaderSize + size;
    }
  }

  /// A message cut off by the end of its section (a log that stopped mid-write).
  void cut_off(std::size_t pos, std::size_t end) {
    count_skip(log_, "truncated");
    notes_truncated_.push_back(fmt::format("the message at byte {} is cut off at byte {}", pos, end));
  }

  /// Corruption at `pos`: continues after the next sync message, or ends the section.
  std::size_t resync(std::size_t pos, std::size_t end) {
    count_skip(log_, "corrupt");
    const auto from = bytes_.begin() + static_cast<std::ptrdiff_t>(pos + 1);
    const auto to = bytes_.begin() + static_cast<std::ptrdiff_t>(end);
    const auto found = std::search(from, to, kSyncMagic.begin(), kSyncMagic.end());
    const std::size_t next =
        found == to ? end : static_cast<std::size_t>(found - bytes_.begin()) + kSyncMagic.size();
    corrupt_bytes_ += static_cast<std::int64_t>(std::min(next, end) - pos);
    if (first_corrupt_ < 0) first_corrupt_ = static_cast<std::int64_t>(pos);
    return std::min(next, end);
  }

  void message(std::uint8_t type, std::span<const std::uint8_t> body) {
    switch (type) {
      case 'F': format(body); break;
      case 'A': add_logged(body); break;
      case 'R': remove_logged(body); break;
      case 'D': data(body); break;
      case 'O':
        if (body.size() < 2) {
          count_skip(log_, "bad_message");
        } else {
          ++dropouts_;
          dropout_s_ += static_cast<double>(load_le(body.data(), 2)) / 1000.0;
        }
        break;
      case 'B': count_skip(log_, "misplaced_flag_bits"); break;  // only valid as the first message
      case 'I': case 'M': case 'P': case 'Q': case 'L': case 'C': case 'S': break;  // not needed
      default: count_skip(log_, "unknown_type"); break;
    }
  }

  static std::string_view text(std::span<const std::uint8_t> body) {
    return {reinterpret_cast<const char*>(body.data()), body.size()};
  }

  void format(std::span<const std::uint8_t> body) {
    const std::string_view s = text(body);
    const auto colon = s.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      count_skip(log_, "bad_format");
      return;
    }
    const std::string_view name = s.substr(0, colon), fields = s.substr(colon + 1);
    const auto [it, inserted] = formats_.emplace(name, fields);
    if (!inserted && it->second != fields) count_skip(log_, "duplicate_format");
  }

  [[nodiscard]] Role role_of(std::string_view name, int multi_id) const {
    if (name == "gimbal_device_attitude_status") {
      return multi_id == options_.gimbal_instance ? Role::kGimbal : Role::kNone;
    }
    if (multi_id != options_.instance) return Role::kNone;
    if (name == attitude_topic_) return Role::kAttitude;
    if (name == global_topic_) return Role::kGlobal;
    if (name == local_topic_) return Role::kLocal;
    return Role::kNone;
  }

  void add_logged(std::span<const std::uint8_t> body) {
    if (body.size() < 4) {
      count_skip(log_, "bad_message");
      return;
    }
    Subscription sub;
    sub.multi_id = body[0];
    const auto msg_id = static_cast<std::uint16_t>(load_le(body.data() + 1, 2));
    sub.name = trim(text(body.subspan(3)));
    if (const Role role = role_of(sub.name, sub.multi_id); role != Role::kNone) {
      decoders_.push_back(make_decoder(role, sub.name));
      sub.decoder = static_cast<int>(decoders_.size()) - 1;
    }
    subscriptions_.push_back(sub);
    by_id_[msg_id] = subscriptions_.size() - 1;
  }

  void remove_logged(std::span<const std::uint8_t> body) {
    if (body.size() < 2) {
      count_skip(log_, "bad_message");
      return;
    }
    by_id_.erase(static_cast<std::uint16_t>(load_le(body.data(), 2)));
  }

  // ---- formats --------------------------------------------------------------------------------

  /// Size in bytes of the format `name` (nested formats included); InputError naming `topic`
  /// when it or a format inside it is undefined, recursive or malformed.
  std::uint64_t format_size(std::string_view name, std::string_view topic, int depth) {
    if (const auto it = sizes_.find(name); it != sizes_.end()) return it->second;
    const auto def = formats_.find(name);
    if (def == formats_.end()) fail(std::string(topic), fmt::format("format '{}' is not defined", name));
    if (depth > kMaxNesting || std::find(stack_.begin(), stack_.end(), name) != stack_.end()) {
      fail(std::string(topic), fmt::format("format '{}' contains itself", name));
    }
    stack_.push_back(name);
    std::uint64_t size = 0;
    for_each_field(def->second, [&](std::string_view field_text) {
      FieldDef field;
      if (const std::string bad = parse_field(field_text, field); !bad.empty()) {
        fail(std::string(topic), fmt::format("format '{}': {}", name, bad));
      }
      const auto base = base_type(field.type);
      const std::uint64_t one = base ? base->size : format_size(field.type, topic, depth + 1);
      size += one * field.count;
      if (size > kMaxFormatSize) fail(std::string(topic), fmt::format("format '{}' is too large", name));
    });
    stack_.pop_back();
    sizes_.emplace(name, size);
    return size;
  }

  Decoder make_decoder(Role role, std::string_view topic) {
    Decoder d;
    d.role = role;
    d.topic = std::string(topic);
    d.format_size = format_size(topic, topic, 0);
    // The top-level fields at their offsets (format_size checked the syntax and nested types).
    std::vector<std::pair<std::string_view, FieldRef>> fields;
    std::uint64_t offset = 0;
    for_each_field(formats_.at(topic), [&](std::string_view field_text) {
      FieldDef field;
      (void)parse_field(field_text, field);
      const auto base = base_type(field.type);
      FieldRef ref{.present = true,
                   .base = base ? base->base : Base::kNested,
                   .offset = static_cast<std::uint32_t>(offset),
                   .count = field.count};
      fields.emplace_back(field.name, ref);
      offset += (base ? base->size : format_size(field.type, topic, 1)) * field.count;
    });
    const auto find = [&](std::string_view name) {
      for (const auto& [n, ref] : fields) {
        if (n == name) return ref;
      }
      return FieldRef{};
    };
    // A field this reader needs, of a kind it can decode.
    const auto need = [&](std::string_view name, bool (*kind)(Base), std::uint32_t count,
                          const char* what, bool required) {
      const FieldRef ref = find(name);
      if (!ref.present) {
        if (required) fail(fmt::format("{}.{}", topic, name), fmt::format("the format has no field '{}'", name));
        return ref;
      }
      if (!kind(ref.base) || ref.count != count) {
        fail(fmt::format("{}.{}", topic, name),
             fmt::format("the field is not {}{}", what, count > 1 ? fmt::format("[{}]", count) : ""));
      }
      return ref;
    };
    d.timestamp = need("timestamp", is_integer, 1, "an integer", true);
    switch (role) {
      case Role::kAttitude:
        d.q = need("q", is_real, 4, "float or double", true);
        break;
      case Role::kGimbal:
        d.q = need("q", is_real, 4, "float or double", true);
        d.device_flags = need("device_flags", is_integer, 1, "an integer", true);
        break;
      case Role::kGlobal:
        d.lat = need("lat", is_real, 1, "float or double", true);
        d.lon = need("lon", is_real, 1, "float or double", true);
        d.alt = need("alt", is_real, 1, "float or double", true);
        d.lat_lon_valid = need("lat_lon_valid", is_flag, 1, "bool", false);
        d.alt_valid = need("alt_valid", is_flag, 1, "bool", false);
        break;
      case Role::kLocal:
        d.x = need("x", is_real, 1, "float or double", true);
        d.y = need("y", is_real, 1, "float or double", true);
        d.z = need("z", is_real, 1, "float or double", true);
        d.xy_valid = need("xy_valid", is_flag, 1, "bool", false);
        d.z_valid = need("z_valid", is_flag, 1, "bool", false);
        d.ref_lat = need("ref_lat", is_real, 1, "float or double", false);
        d.ref_lon = need("ref_lon", is_real, 1, "float or double", false);
        d.ref_alt = need("ref_alt", is_real, 1, "float or double", false);
        d.xy_global = need("xy_global", is_flag, 1, "bool", false);
        d.z_global = need("z_global", is_flag, 1, "bool", false);
        break;
      case Role::kNone: break;
    }
    return d;
  }

  // ---- data -----------------------------------------------------------------------------------

  void data(std::span<const std::uint8_t> body) {
    if (body.size() < 2) {
      count_skip(log_, "bad_message");
      return;
    }
    const auto it = by_id_.find(static_cast<std::uint16_t>(load_le(body.data(), 2)));
    if (it == by_id_.end()) {
      count_skip(log_, "unknown_msg_id");
      return;
    }
    Subscription& sub = subscriptions_[it->second];
    ++sub.samples;
    if (sub.decoder < 0) return;
    Decoder& d = decoders_[static_cast<std::size_t>(sub.decoder)];
    const std::span<const std::uint8_t> payload = body.subspan(2);
    if (payload.size() > d.format_size) ++d.long_payloads;  // decoded as far as the format goes
    decode(d, Payload(payload));
  }

  /// The sample's time, s; false (counted) when the payload lacks it or it is 0 (never set).
  bool time_of(const Decoder& d, const Payload& p, std::map<std::string, std::int64_t>& skips,
               double& t) {
    std::uint64_t us = 0;
    if (!p.integer(d.timestamp, us)) {
      ++skips["short_payload"];
      return false;
    }
    if (us == 0) {
      ++skips["zero_time"];
      return false;
    }
    t = static_cast<double>(us) / 1e6;
    return true;
  }

  /// The unit quaternion (w, x, y, z) of `field`; false (counted) when missing or not near unit.
  static bool quaternion(const FieldRef& field, const Payload& p,
                         std::map<std::string, std::int64_t>& skips, Quat& q) {
    std::array<double, 4> c{};
    for (std::uint32_t i = 0; i < 4; ++i) {
      if (!p.real(field, i, c[i])) {
        ++skips["short_payload"];
        return false;
      }
    }
    q = Quat(c[0], c[1], c[2], c[3]);
    const double norm = q.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 0.01) {  // PX4 writes unit quaternions
      ++skips["bad_quaternion"];
      return false;
    }
    q.normalize();
    return true;
  }

  void decode(Decoder& d, const Payload& p) {
    const LogPlace place{.message = d.topic, .index = message_index_};
    double t = 0;
    switch (d.role) {
      case Role::kAttitude: {
        Quat q;
        if (!time_of(d, p, log_.skipped, t) || !quaternion(d.q, p, log_.skipped, q)) return;
        append(log_, LogAttitude{.time_s = t, .q_ned_frd = q, .place = place});
        break;
      }
      case Role::kGimbal: {
        Quat q;
        std::uint64_t flags = 0;
        if (!time_of(d, p, log_.skipped, t)) return;
        if (!p.integer(d.device_flags, flags)) {
          count_skip(log_, "short_payload");
          return;
        }
        if (!quaternion(d.q, p, log_.skipped, q)) return;
        append(log_, LogGimbal{.time_s = t, .q = q, .reference = gimbal_reference(flags), .place = place});
        break;
      }
      case Role::kGlobal: {
        Geodetic g;
        bool lat_lon_valid = true, alt_valid = true;
        if (!time_of(d, p, global_skips_, t)) return;
        if (!p.real(d.lat, 0, g.lat_deg) || !p.real(d.lon, 0, g.lon_deg) || !p.real(d.alt, 0, g.alt_m) ||
            !p.flag(d.lat_lon_valid, lat_lon_valid) || !p.flag(d.alt_valid, alt_valid)) {
          ++global_skips_["short_payload"];
          return;
        }
        if (!lat_lon_valid || !alt_valid) {
          ++global_skips_["not_valid"];
          return;
        }
        if (!geodetic_problem(g).field.empty()) {
          ++global_skips_["bad_position"];
          return;
        }
        global_.push_back(LogPosition{.time_s = t, .geodetic = g, .place = place});
        break;
      }
      case Role::kLocal: decode_local(d, p, place); break;
      case Role::kNone: break;
    }
  }

  void decode_local(const Decoder& d, const Payload& p, const LogPlace& place) {
    double t = 0;
    Vec3 ned = Vec3::Zero();
    bool xy_valid = true, z_valid = true;
    if (!time_of(d, p, local_skips_, t)) return;
    if (!p.real(d.x, 0, ned.x()) || !p.real(d.y, 0, ned.y()) || !p.real(d.z, 0, ned.z()) ||
        !p.flag(d.xy_valid, xy_valid) || !p.flag(d.z_valid, z_valid)) {
      ++local_skips_["short_payload"];
      return;
    }
    // The origin the estimator announces with this sample (ref_* mean something only when
    // xy_global and z_global say so).
    std::optional<Geodetic> ref;
    if (d.ref_lat.present && d.ref_lon.present && d.ref_alt.present && d.xy_global.present &&
        d.z_global.present) {
      Geodetic g;
      bool xy_global = false, z_global = false;
      if (p.real(d.ref_lat, 0, g.lat_deg) && p.real(d.ref_lon, 0, g.lon_deg) &&
          p.real(d.ref_alt, 0, g.alt_m) && p.flag(d.xy_global, xy_global) &&
          p.flag(d.z_global, z_global) && xy_global && z_global && geodetic_problem(g).field.empty()) {
        ref = g;
        if (!origin_) origin_ = g;
      }
    }
    if (!xy_valid || !z_valid) {
      ++local_skips_["not_valid"];
      return;
    }
    if (!ned.allFinite()) {
      ++local_skips_["bad_position"];
      return;
    }
    local_.push_back(LocalSample{.position = LogPosition{.time_s = t, .local_ned = ned, .place = place},
                                 .ref = ref});
  }

  /// gimbal_device_attitude_status.device_flags (MAVLink GIMBAL_DEVICE_FLAGS): roll and pitch
  /// are always relative to the horizon; yaw is relative to the vehicle's heading with
  /// YAW_IN_VEHICLE_FRAME (32), to north with YAW_IN_EARTH_FRAME (64), and, with neither (older
  /// devices), to north exactly when YAW_LOCK (16) is set.
  static GimbalReference gimbal_reference(std::uint64_t flags) {
    constexpr std::uint64_t kYawLock = 16, kYawInVehicleFrame = 32, kYawInEarthFrame = 64;
    if ((flags & kYawInVehicleFrame) != 0) return GimbalReference::kEarthVehicleYaw;
    if ((flags & kYawInEarthFrame) != 0) return GimbalReference::kEarth;
    return (flags & kYawLock) != 0 ? GimbalReference::kEarth : GimbalReference::kEarthVehicleYaw;
  }

  // ---- the record -----------------------------------------------------------------------------

  void merge(const std::map<std::string, std::int64_t>& skips) {
    for (const auto& [reason, n] : skips) count_skip(log_, reason, n);
  }

  void finish() {
    log_.local_origin = origin_;
    if (!global_.empty()) {
      for (auto& s : global_) append(log_, std::move(s));
      merge(global_skips_);
      log_.notes.push_back(fmt::format("positions from {} (WGS84, altitude above mean sea level)",
                                       global_topic_));
    } else {
      for (auto& s : local_) {
        if (s.ref && origin_ && !same_geodetic(*s.ref, *origin_)) {
          count_skip(log_, "origin_changed");  // in another local frame than local_origin's
          continue;
        }
        append(log_, std::move(s.position));
      }
      merge(local_skips_);
      if (!log_.positions.empty()) {
        log_.notes.push_back(fmt::format("positions from {} (local NED{})", local_topic_,
                                         origin_ ? ", origin from ref_lat/ref_lon/ref_alt" : ", no origin"));
      } else {
        log_.notes.push_back(fmt::format("no positions: {} has no usable sample and {} none valid",
                                         global_topic_, local_topic_));
      }
    }
    if (options_.ground_truth) log_.notes.push_back("the simulator's ground truth (*_groundtruth topics)");
    if (start_time_us_ > kWallClockLikeUs) {
      log_.notes.push_back("timestamps look like wall-clock time (a simulator log), not time since boot");
    }
    for (const Decoder& d : decoders_) {
      if (d.long_payloads > 0) {
        log_.notes.push_back(fmt::format("{}: {} payloads longer than the format; its fields decoded",
                                         d.topic, d.long_payloads));
      }
    }
    if (dropouts_ > 0) {
      log_.notes.push_back(fmt::format("{} logger dropouts, {:.3f} s in total", dropouts_, dropout_s_));
    }
    if (appended_sections_ > 0) {
      log_.notes.push_back(fmt::format("{} appended-data sections read", appended_sections_));
    }
    if (corrupt_bytes_ > 0) {
      log_.notes.push_back(fmt::format("{} bytes that are not ULog messages skipped, from byte {}",
                                       corrupt_bytes_, first_corrupt_));
    }
    for (auto& note : notes_truncated_) log_.notes.push_back(std::move(note));
    if (log_.positions.empty() && log_.attitudes.empty()) {
      std::string skipped;
      for (const auto& [reason, n] : log_.skipped) skipped += fmt::format(" {} {},", reason, n);
      if (!skipped.empty()) skipped = "; skipped:" + skipped.substr(0, skipped.size() - 1);
      throw InputError(source_, 0, "",
                       fmt::format("no usable samples of {}, {} or {} with multi_id {}{}", global_topic_,
                                   local_topic_, attitude_topic_, options_.instance, skipped));
    }
  }

  void fill(UlogSummary& s) const {
    s.version = version_;
    s.start_time_us = start_time_us_;
    s.messages.clear();
    for (std::size_t t = 0; t < type_counts_.size(); ++t) {
      if (type_counts_[t] > 0) s.messages[static_cast<char>(t)] = type_counts_[t];
    }
    s.samples.clear();
    for (const Subscription& sub : subscriptions_) {
      s.samples[{std::string(sub.name), sub.multi_id}] += sub.samples;
    }
    s.appended_sections = appended_sections_;
    s.dropouts = dropouts_;
    s.dropout_s = dropout_s_;
    s.corrupt_bytes = corrupt_bytes_;
    s.first_corrupt_byte = first_corrupt_;
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& source_;
  UlogOptions options_;
  std::string attitude_topic_, global_topic_, local_topic_;
  FlightLog log_;

  std::size_t pos_ = 0;
  int version_ = 0;
  std::uint64_t start_time_us_ = 0;
  std::int64_t message_index_ = 0;  // 1-based number of the message being read
  std::array<std::int64_t, 256> type_counts_{};
  int appended_sections_ = 0;
  std::int64_t dropouts_ = 0;
  double dropout_s_ = 0;
  std::int64_t corrupt_bytes_ = 0, first_corrupt_ = -1;
  std::vector<std::string> notes_truncated_;

  std::unordered_map<std::string_view, std::string_view> formats_;  // name -> fields, into bytes_
  std::unordered_map<std::string_view, std::uint64_t> sizes_;
  std::vector<std::string_view> stack_;
  std::vector<Subscription> subscriptions_;
  std::unordered_map<std::uint16_t, std::size_t> by_id_;  // msg_id -> subscription
  std::vector<Decoder> decoders_;

  std::vector<LogPosition> global_;
  std::vector<LocalSample> local_;
  std::optional<Geodetic> origin_;
  std::map<std::string, std::int64_t> global_skips_, local_skips_;
};

}  // namespace

FlightLog parse_ulog(std::span<const std::uint8_t> bytes, const std::string& source,
                     const UlogOptions& options, UlogSummary* summary) {
  if (const std::string bad = options.validate(); !bad.empty()) throw InputError(bad);
  return Reader(bytes, source, options).read(summary);
}

FlightLog read_ulog(const std::filesystem::path& path, const UlogOptions& options, UlogSummary* summary) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_ulog(bytes, path.string(), options, summary);
}

}  // namespace flyloc::flightlog
