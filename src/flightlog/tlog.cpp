// MAVLink tlogs (docs/formats.md, "MAVLink tlog"). Two passes: the records are framed here (the
// layout is the tlog's: a stamp, then one frame whose header gives its length) and each known
// frame is checked and decoded by mavlink::Parser, so every frame pairs with its own record's
// stamp; then the vehicle's samples are chosen, split into boots and put on the time axis.
#include "flyloc/flightlog/tlog.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <variant>
#include <vector>

#include "flyloc/core/error.hpp"
#include "flyloc/flightlog/flight_log.hpp"
#include "flyloc/mavlink/messages.hpp"
#include "flyloc/mavlink/parser.hpp"
#include "mavlink_samples.hpp"

namespace flyloc::flightlog {
namespace {

namespace mav = flyloc::mavlink;

constexpr std::size_t kStampLength = 8;
// time_boot_ms going back by more than this is a reboot; less (the SITL log's 1.4 s) is a clock
// step whose samples `append` drops until the clock passes its old value again.
constexpr std::int64_t kRebootStepMs = 5000;
// Records a ground station writes one after another are stamped well within an hour.
constexpr std::uint64_t kFollowerWindowUs = 3600ull * 1000000;
using detail::PoseMessage;

// One decoded frame the reader may use.
struct Record {
  std::int64_t index = 0;  // 1-based record number
  double stamp_s = 0;      // receive time, UNIX s
  std::uint8_t sysid = 0, compid = 0;
  PoseMessage payload;
};

bool is_start(std::uint8_t b) { return b == mav::kStxV2 || b == mav::kStxV1; }

std::uint64_t big_endian_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = v << 8 | p[i];
  return v;
}

struct Candidate {
  std::size_t length = 0;  // the whole frame, start byte to signature
  std::uint32_t msgid = 0;
  bool v2 = false, is_signed = false;
};

// The frame starting at bytes[at] (a start byte) as its header describes it; nullopt when the
// header or the frame runs past the end.
std::optional<Candidate> frame_at(std::span<const std::uint8_t> bytes, std::size_t at) {
  Candidate c;
  c.v2 = bytes[at] == mav::kStxV2;
  const std::size_t header = c.v2 ? mav::kHeaderLengthV2 : mav::kHeaderLengthV1;
  if (bytes.size() - at < header) return std::nullopt;
  const std::size_t payload = bytes[at + 1];
  if (c.v2) {
    c.is_signed = (bytes[at + 2] & mav::kIncompatFlagSigned) != 0;
    c.msgid = static_cast<std::uint32_t>(bytes[at + 7] | bytes[at + 8] << 8 | bytes[at + 9] << 16);
  } else {
    c.msgid = bytes[at + 5];
  }
  c.length = header + payload + mav::kChecksumLength + (c.is_signed ? mav::kSignatureLength : 0);
  if (bytes.size() - at < c.length) return std::nullopt;
  return c;
}

// Whether a record can follow one stamped `stamp_us` at `at`: the end of the file, or a stamp
// within kFollowerWindowUs of it followed by a start byte.
bool record_can_follow(std::span<const std::uint8_t> bytes, std::size_t at,
                       std::uint64_t stamp_us) {
  if (at == bytes.size()) return true;
  if (at + kStampLength >= bytes.size() || !is_start(bytes[at + kStampLength])) return false;
  const std::uint64_t next_us = big_endian_u64(&bytes[at]);
  return (next_us > stamp_us ? next_us - stamp_us : stamp_us - next_us) <= kFollowerWindowUs;
}

// Pass 1: every record framed, the frames of a known id checked by the parser (CRC_EXTRA), the
// ones the reader uses kept with their stamps. Garbage is passed over a byte at a time.
std::vector<Record> scan(std::span<const std::uint8_t> bytes, TlogStats& st) {
  std::vector<Record> out;
  mav::Parser parser;
  const std::size_t n = bytes.size();
  std::size_t pos = 0;
  std::size_t expected = 0;  // where the record after the last one taken starts
  // A record right after the last one taken that runs past the end: the file's last record cut
  // short, unless a record is found after it (then it was a false start in garbage).
  std::optional<std::size_t> cut_at;
  while (pos < n) {
    const std::size_t at = pos + kStampLength;
    const std::optional<Candidate> c =
        at < n && is_start(bytes[at]) ? frame_at(bytes, at) : std::nullopt;
    if (!c) {
      if (pos == expected && !cut_at && (at >= n || is_start(bytes[at]))) cut_at = pos;
      ++st.garbage_bytes, ++pos;
      continue;
    }
    const std::size_t next = at + c->length;
    const mav::MessageInfo* info = mav::find_message_info(c->msgid);
    std::optional<mav::Frame> frame;
    if (info == nullptr) {
      // No CRC_EXTRA to check it with (the dronekit log's obsolete id 142, or any of the dozens
      // of messages flyloc does not read): skip it by its length, but only where a record follows,
      // so that a start byte in garbage cannot make the reader jump over real records.
      if (!record_can_follow(bytes, next, big_endian_u64(&bytes[pos]))) {
        ++st.garbage_bytes, ++pos;
        continue;
      }
      ++st.unknown_ids[c->msgid];
    } else {
      const mav::ParserStats before = parser.stats();
      std::vector<mav::Frame> frames = parser.push(bytes.subspan(at, c->length));
      const mav::ParserStats& after = parser.stats();
      if (frames.size() != 1 || parser.buffered() != 0 || after.bad_crc != before.bad_crc ||
          after.malformed != before.malformed) {
        // A rejected candidate may leave a partial frame in the parser: start a clean one, so the
        // next frame pairs with its own record.
        parser = mav::Parser();
        ++st.bad_crc, ++st.garbage_bytes, ++pos;
        continue;
      }
      frame = std::move(frames.front());
      ++st.decoded[info->name];
    }
    ++st.records;
    ++(c->v2 ? st.v2_records : st.v1_records);
    if (c->is_signed) ++st.signed_records;
    if (frame) {
      Record r{.index = st.records,
               .stamp_s = static_cast<double>(big_endian_u64(&bytes[pos])) / 1e6,
               .sysid = frame->header.sysid,
               .compid = frame->header.compid,
               .payload = {}};
      if (frame->msgid == mav::GlobalPositionInt::kId) ++st.positions_by_sysid[r.sysid];
      if (std::optional<PoseMessage> m = detail::pose_message(*frame)) {
        r.payload = std::move(*m);
        out.push_back(std::move(r));
      }
    }
    pos = expected = next;
    cut_at.reset();
  }
  if (cut_at) {
    st.truncated_bytes = static_cast<std::int64_t>(n - *cut_at);
    st.garbage_bytes -= st.truncated_bytes;  // every byte from there on was passed over
  }
  return out;
}

template <class M>
bool holds(const Record& r) {
  return std::holds_alternative<M>(r.payload);
}
bool is_attitude(const Record& r) { return detail::is_attitude(r.payload); }
bool is_gimbal(const Record& r) { return detail::is_gimbal(r.payload); }

// The key with the largest count (the smallest key among equals); nullopt for an empty map.
template <class K>
std::optional<K> most(const std::map<K, std::int64_t>& counts) {
  std::optional<K> best;
  std::int64_t best_n = 0;
  for (const auto& [k, count] : counts) {
    if (count > best_n) best = k, best_n = count;
  }
  return best;
}

std::string systems_list(const TlogStats& st) {
  if (st.positions_by_sysid.empty()) return "none";
  std::string s;
  for (const auto& [sysid, count] : st.positions_by_sysid) {
    s += fmt::format("{}{} ({})", s.empty() ? "" : ", ", sysid, count);
  }
  return s;
}

// The vehicle: options.sysid, or the system with the most positions (attitudes when none); then
// its component with the most positions (attitudes), the autopilot.
std::pair<int, int> choose_vehicle(const std::vector<Record>& records, const TlogOptions& options,
                                   const TlogStats& st, const std::string& source) {
  std::map<int, std::int64_t> attitudes_by_sysid;
  for (const Record& r : records) {
    if (is_attitude(r)) ++attitudes_by_sysid[r.sysid];
  }
  std::optional<int> sysid = options.sysid;
  if (!sysid) sysid = most(st.positions_by_sysid);
  if (!sysid) sysid = most(attitudes_by_sysid);
  if (!sysid) {
    throw InputError(source, 0, "",
                     "no GLOBAL_POSITION_INT, ATTITUDE or ATTITUDE_QUATERNION from any system");
  }
  std::map<int, std::int64_t> positions_by_compid, attitudes_by_compid;
  for (const Record& r : records) {
    if (r.sysid != *sysid) continue;
    if (holds<mav::GlobalPositionInt>(r)) ++positions_by_compid[r.compid];
    if (is_attitude(r)) ++attitudes_by_compid[r.compid];
  }
  std::optional<int> compid = most(positions_by_compid);
  if (!compid) compid = most(attitudes_by_compid);
  if (!compid) {
    throw InputError(source, 0, "sysid",
                     fmt::format("system {} sent no GLOBAL_POSITION_INT, ATTITUDE or "
                                 "ATTITUDE_QUATERNION; GLOBAL_POSITION_INT by system: {}",
                                 *sysid, systems_list(st)));
  }
  return {*sysid, *compid};
}

std::uint32_t time_boot_ms(const Record& r) { return detail::time_boot_ms(r.payload); }

// A vehicle sample on its way into the log: the record, its boot segment and, for a gimbal
// sample, the autopilot's clock at its receive time (kBoot).
struct Placed {
  const Record* record = nullptr;
  int boot = 0;
  double boot_clock_offset_s = std::nan("");  // receive stamp - time_boot of the last timed sample
};

}  // namespace

std::string TlogOptions::validate() const {
  if (sysid && (*sysid < 1 || *sysid > 255)) {
    return fmt::format("sysid must be a MAVLink system id from 1 to 255, not {}", *sysid);
  }
  return {};
}

FlightLog parse_tlog(std::span<const std::uint8_t> bytes, const std::string& source,
                     const TlogOptions& options, TlogStats* stats_out) {
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw InputError(source, 0, "sysid", problem);
  }
  TlogStats st;
  const std::vector<Record> records = scan(bytes, st);
  if (st.records == 0) {
    throw InputError(source, 0, "",
                     bytes.empty()
                         ? "the file is empty"
                         : "no MAVLink record (an 8-byte stamp, then a frame): not a tlog");
  }
  const std::pair<int, int> vehicle = choose_vehicle(records, options, st, source);
  // Plain variables, not a structured binding: clang 14 cannot capture one in a lambda.
  const int sysid = vehicle.first, compid = vehicle.second;
  st.sysid = sysid, st.compid = compid;

  FlightLog log;
  log.source = source;
  log.format = "tlog";
  log.time_axis = options.clock == TlogClock::kBoot ? LogTime::kBoot : LogTime::kUnix;
  const auto from_autopilot = [&](const Record& r) {
    return r.sysid == sysid && r.compid == compid;
  };

  // Which messages: ATTITUDE_QUATERNION over ATTITUDE, GIMBAL_DEVICE_ATTITUDE_STATUS (frame
  // flags) over MOUNT_STATUS, each gimbal message from the component that sends it most.
  bool quaternions = false;
  std::map<int, std::int64_t> device_by_compid, mount_by_compid;
  for (const Record& r : records) {
    if (r.sysid != sysid) continue;
    if (holds<mav::AttitudeQuaternion>(r) && from_autopilot(r)) quaternions = true;
    if (holds<mav::GimbalDeviceAttitudeStatus>(r)) ++device_by_compid[r.compid];
    if (holds<mav::MountStatus>(r)) ++mount_by_compid[r.compid];
  }
  const bool device_gimbal = !device_by_compid.empty();
  const std::optional<int> gimbal_compid =
      device_gimbal ? most(device_by_compid) : most(mount_by_compid);
  const auto wanted = [&](const Record& r) {
    if (r.sysid != sysid) return false;
    if (holds<mav::GlobalPositionInt>(r)) return from_autopilot(r);
    if (holds<mav::AttitudeQuaternion>(r)) return quaternions && from_autopilot(r);
    if (holds<mav::Attitude>(r)) return !quaternions && from_autopilot(r);
    if (r.compid != gimbal_compid) return false;
    return device_gimbal ? holds<mav::GimbalDeviceAttitudeStatus>(r) : holds<mav::MountStatus>(r);
  };

  // Boot segments: the autopilot's time_boot_ms going back by more than kRebootStepMs. A gimbal's
  // own time_boot_ms is another component's clock, so gimbal samples carry the autopilot's clock
  // offset at their receive time instead.
  std::vector<Placed> placed;
  {
    int boot = 0;
    std::optional<std::int64_t> boot_max_ms;
    double offset_s = std::nan("");
    for (const Record& r : records) {
      if (!wanted(r)) continue;
      if (!is_gimbal(r)) {
        const std::int64_t t_ms = time_boot_ms(r);
        if (boot_max_ms && t_ms + kRebootStepMs < *boot_max_ms) {
          ++boot, boot_max_ms = t_ms;
        } else {
          boot_max_ms = std::max(boot_max_ms.value_or(t_ms), t_ms);
        }
        offset_s = r.stamp_s - static_cast<double>(t_ms) / 1e3;
      }
      placed.push_back({.record = &r, .boot = boot, .boot_clock_offset_s = offset_s});
    }
    st.boots = placed.empty() ? 0 : placed.back().boot + 1;
  }

  // Early in each boot ArduPilot reports alt == relative_alt: no AMSL origin yet. Such samples are
  // skipped up to the boot's first one with alt != relative_alt; a boot without one keeps them
  // (a home at sea level reads the same, and nothing tells the two apart).
  std::vector<std::int64_t> first_amsl(static_cast<std::size_t>(st.boots), -1);
  for (const Placed& p : placed) {
    if (const auto* g = std::get_if<mav::GlobalPositionInt>(&p.record->payload)) {
      auto& first = first_amsl[static_cast<std::size_t>(p.boot)];
      if (first < 0 && (g->lat != 0 || g->lon != 0) && g->alt != g->relative_alt) {
        first = p.record->index;
      }
    }
  }

  // The samples, each boot's apart (kBoot keeps one boot).
  struct Boot {
    std::vector<LogPosition> positions;
    std::vector<LogAttitude> attitudes;
    std::vector<LogGimbal> gimbal;
  };
  std::vector<Boot> boots(static_cast<std::size_t>(st.boots));
  const bool boot_clock = options.clock == TlogClock::kBoot;
  for (const Placed& p : placed) {
    const Record& r = *p.record;
    Boot& b = boots[static_cast<std::size_t>(p.boot)];
    const double t_s =
        boot_clock ? (is_gimbal(r) ? r.stamp_s - p.boot_clock_offset_s
                                   : static_cast<double>(time_boot_ms(r)) / 1e3)
                   : r.stamp_s;
    if (boot_clock && is_gimbal(r) && !std::isfinite(t_s)) {
      count_skip(log, "no_clock");  // a gimbal sample before any autopilot time in its boot
      continue;
    }
    if (const auto* g = std::get_if<mav::GlobalPositionInt>(&r.payload)) {
      const std::int64_t first = first_amsl[static_cast<std::size_t>(p.boot)];
      if (!(g->lat == 0 && g->lon == 0) && g->alt == g->relative_alt && first >= 0 && r.index < first) {
        count_skip(log, "no_amsl");
        continue;
      }
    }
    detail::Sample sample = detail::sample_of(r.payload, t_s, r.index, options.mount_status_reference);
    if (auto* s = std::get_if<LogPosition>(&sample.value)) {
      b.positions.push_back(std::move(*s));
    } else if (auto* a = std::get_if<LogAttitude>(&sample.value)) {
      b.attitudes.push_back(std::move(*a));
    } else if (auto* g = std::get_if<LogGimbal>(&sample.value)) {
      b.gimbal.push_back(std::move(*g));
    } else {
      count_skip(log, sample.skipped);
    }
  }

  // kBoot: one boot, the one with the most positions (attitudes when none has any); the later
  // one among equals, as a log usually ends with the flight that matters.
  std::size_t keep_from = 0, keep_to = boots.size();
  if (boot_clock && boots.size() > 1) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < boots.size(); ++i) {
      const auto key = [&](std::size_t k) {
        return std::pair(boots[k].positions.size(), boots[k].attitudes.size());
      };
      if (key(i) >= key(best)) best = i;
    }
    keep_from = best, keep_to = best + 1;
    std::size_t others = 0;
    for (std::size_t i = 0; i < boots.size(); ++i) {
      if (i == best) continue;
      others += boots[i].positions.size() + boots[i].attitudes.size() + boots[i].gimbal.size();
    }
    if (others > 0) count_skip(log, "other_boot", static_cast<std::int64_t>(others));
    log.notes.push_back(fmt::format(
        "time_boot_ms: the vehicle rebooted; boot {} of {} kept ({} positions), the others "
        "skipped",
        best + 1, boots.size(), boots[best].positions.size()));
  }
  if (boot_clock) st.boot_kept = st.boots > 0 ? static_cast<int>(keep_from) + 1 : 0;
  for (std::size_t i = keep_from; i < keep_to; ++i) {
    for (LogPosition& s : boots[i].positions) append(log, std::move(s));
    for (LogAttitude& s : boots[i].attitudes) append(log, std::move(s));
    for (LogGimbal& s : boots[i].gimbal) append(log, std::move(s));
    if (first_amsl[i] < 0 && !boots[i].positions.empty()) {
      log.notes.push_back(fmt::format(
          "boot {}: GLOBAL_POSITION_INT alt equals relative_alt throughout; taken as above mean "
          "sea level (a home at sea level, or no AMSL origin at all)",
          i + 1));
    }
  }

  if (!options.sysid && st.positions_by_sysid.size() > 1) {
    log.notes.push_back(fmt::format(
        "vehicle: system {}, which sends the most GLOBAL_POSITION_INT (by system: {})", sysid,
        systems_list(st)));
  }
  if (!log.gimbal.empty() && !device_gimbal) {
    log.notes.push_back(fmt::format(
        "gimbal from MOUNT_STATUS (pointing_a pitch, pointing_b roll, pointing_c yaw), taken as "
        "relative to {}",
        options.mount_status_reference == GimbalReference::kBody ? "the airframe"
        : options.mount_status_reference == GimbalReference::kEarth
            ? "north and the horizon"
            : "the horizon and the vehicle's heading"));
  }
  for (const auto& [msgid, count] : st.unknown_ids) count_skip(log, "unknown_id", count);
  if (st.bad_crc > 0) count_skip(log, "bad_crc", st.bad_crc);
  if (st.garbage_bytes > 0) count_skip(log, "garbage_bytes", st.garbage_bytes);
  if (st.truncated_bytes > 0) count_skip(log, "truncated", 1);
  if (stats_out != nullptr) *stats_out = std::move(st);
  return log;
}

FlightLog read_tlog(const std::filesystem::path& path, const TlogOptions& options,
                    TlogStats* stats) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_tlog(bytes, path.string(), options, stats);
}

}  // namespace flyloc::flightlog
