#pragma once
/// DJI video subtitle telemetry (.SRT) into a FlightLog (docs/formats.md, "DJI SRT"). DJI writes
/// a SubRip file next to each video: one cue per frame (newer models) or per second (older ones),
/// the cue's text holding the aircraft's position and, on some models, its attitude and the
/// gimbal's. DJI does not publish the layout; the reader knows the six families of
/// ../shared/data/flightlogs/README.md section 4 and tells them apart cue by cue (one file may
/// mix them):
///   1. `GPS(lon,lat,sats) BAROMETER:h` (or `Hb:h`)      Mavic Pro, Phantom 4
///   2. `GPS (lon, lat, sats), ... H hm, ... F.PRY (p°, r°, y°), G.PRY (p°, r°, y°)`  P4 Pro/RTK
///   3. `GPS(lat,lon,altM) BAROMETER:hM`                  Matrice 300 (an `M` after the third
///      number marks this order)
///   4. `[latitude : ..] [longtitude : ..] [altitude: ..]` Mavic 2 era (`longitude` later)
///   5. `[latitude: ..] [longitude: ..] [rel_alt: .. abs_alt: ..]`  Mavic 3 era
///   6. as 5 plus `[gb_yaw: .. gb_pitch: .. gb_roll: ..]`  Avata 360, Neo 2
/// Time: the cue's start timecode in seconds (LogTime::kRelative), which is the video's own time,
/// so a frame at video time t is posed at t with no clock offset.
#include <filesystem>
#include <string>
#include <string_view>

#include "flyloc/core/flight_log.hpp"

namespace flyloc::flightlog {

/// Which clock times the cues.
enum class DjiSrtTime {
  kTimecode,  ///< the cue's start timecode, s: the video's time (the default)
  kDateLine,  ///< the cue's date line minus the first cue's, s (the aircraft's clock; 1 s
              ///< resolution in families 1 and 3)
};

struct DjiSrtOptions {
  /// A file without timecodes (no `-->` line in its first cue) is timed by its date lines
  /// whatever this says.
  DjiSrtTime time = DjiSrtTime::kTimecode;
};

/// Reads SRT text (UTF-8, with or without a BOM; LF or CRLF). `source` names the text in errors
/// and FlightLog::source. Per cue: a geodetic position (lat/lon in degrees; alt_m the absolute
/// altitude where the cue has one, else the height above take-off, else 0, and a note says which),
/// relative_alt_m where the cue gives a height above take-off or home; an aircraft attitude from
/// F.PRY (q_ned_frd); a gimbal attitude from G.PRY or gb_yaw/gb_pitch/gb_roll (relative to north
/// and the horizon, GimbalReference::kEarth). Skipped and counted: `no_fix` (lat = lon = 0, or
/// N/A), `no_height` (a height of N/A), `no_position` (a cue with no position: exposure only),
/// `truncated` (a cue cut short: a line ending inside a bracket, or the last cue incomplete), and
/// the shared `time_back` / `bad_time`. Throws InputError naming the source,
/// the line and the field for a malformed cue (timecode, number, a value out of range), and for
/// text with no complete cue. A file without any position is not an error here.
[[nodiscard]] FlightLog parse_dji_srt(std::string_view text, const std::string& source,
                                      const DjiSrtOptions& options = {});

/// parse_dji_srt on a file's bytes, named by its path.
[[nodiscard]] FlightLog read_dji_srt(const std::filesystem::path& path, const DjiSrtOptions& options = {});

}  // namespace flyloc::flightlog
