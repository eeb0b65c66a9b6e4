// The DJI SRT reader on every sample of ../shared/data/flightlogs/dji_srt/ (expected values from
// its README section 4 and CONTENTS.md, or read off the files by hand) and on hand-made bad input.
#include "flyloc/flightlog/dji_srt.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::flightlog {
namespace {

std::string sample(const std::string& name) { return std::string(FLYLOC_FLIGHTLOGS_DIR) + "/dji_srt/" + name; }

std::int64_t skipped(const FlightLog& log, const std::string& reason) {
  const auto it = log.skipped.find(reason);
  return it == log.skipped.end() ? 0 : it->second;
}

bool has_note(const FlightLog& log, const std::string& part) {
  return std::any_of(log.notes.begin(), log.notes.end(),
                     [&](const std::string& n) { return n.find(part) != std::string::npos; });
}

// A unit vector's components from a quaternion: the frame's x axis (forward, or the optical
// axis) and y axis (right) in NED.
Vec3 x_axis(const Quat& q) { return q.toRotationMatrix().col(0); }
Vec3 y_axis(const Quat& q) { return q.toRotationMatrix().col(1); }

// ---- every sample file ---------------------------------------------------------------------

struct FileCounts {
  const char* name;
  std::int64_t cues;  // README table / CONTENTS.md
  std::size_t positions, attitudes, gimbal;
  std::int64_t no_fix, no_position, truncated, time_back;
};

TEST(DjiSrt, EverySampleAccountsForEveryCue) {
  const FileCounts files[] = {
      {"juanirache/p4_rtk.SRT", 55, 55, 55, 55, 0, 0, 0, 0},
      {"juanirache/mix_p4rtk_mavic2pro.srt", 12, 12, 6, 6, 0, 0, 0, 0},
      {"juanirache/p4p_sample.SRT", 5, 5, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_mini.SRT", 117, 117, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_pro.SRT", 468, 468, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_pro_buggy.SRT", 546, 530, 0, 0, 16, 0, 0, 0},  // GPS(N/A,N/A,n)
      {"juanirache/old_format.SRT", 468, 468, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_2_style.SRT", 468, 463, 0, 0, 0, 0, 0, 5},  // 1-s dates repeat
      {"juanirache/m2zoom.first200.SRT", 200, 200, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_2pro_new.first200.SRT", 200, 200, 0, 0, 0, 0, 0, 0},
      {"juanirache/air2s.srt", 17, 17, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_air2.srt", 25, 25, 0, 0, 0, 0, 0, 0},
      {"juanirache/mavic_air.SRT", 2, 0, 0, 0, 0, 2, 0, 0},
      {"juanirache/matrice_300.srt", 381, 381, 0, 0, 0, 0, 0, 0},
      {"juanirache/MAVIC3.srt", 12318, 12318, 0, 0, 0, 0, 0, 0},
      {"juanirache/broken_incomplete.SRT", 20, 19, 0, 0, 0, 0, 1, 0},
      {"juanirache/broken_incomplete2.SRT", 6, 4, 0, 0, 0, 0, 2, 0},  // cues 3 and 6 cut
      {"callmarcus/Avata360_clip.SRT", 5, 5, 0, 5, 0, 0, 0, 0},
      {"callmarcus/Neo2_clip.SRT", 5, 5, 0, 0, 0, 0, 0, 0},
      {"callmarcus/Neo2_nogps_clip.SRT", 6, 3, 0, 0, 3, 0, 0, 0},
      {"callmarcus/Air3S_clip.SRT", 5, 5, 0, 0, 0, 0, 0, 0},
      {"callmarcus/Mini5Pro_clip.SRT", 5, 5, 0, 0, 0, 0, 0, 0},
  };
  for (const auto& f : files) {
    SCOPED_TRACE(f.name);
    const FlightLog log = read_dji_srt(sample(f.name));
    EXPECT_EQ(log.format, "dji-srt");
    EXPECT_EQ(log.time_axis, LogTime::kRelative);
    EXPECT_EQ(log.positions.size(), f.positions);
    EXPECT_EQ(log.attitudes.size(), f.attitudes);
    EXPECT_EQ(log.gimbal.size(), f.gimbal);
    EXPECT_EQ(skipped(log, "no_fix"), f.no_fix);
    EXPECT_EQ(skipped(log, "no_position"), f.no_position);
    EXPECT_EQ(skipped(log, "truncated"), f.truncated);
    EXPECT_EQ(skipped(log, "time_back"), f.time_back);
    EXPECT_EQ(static_cast<std::int64_t>(log.positions.size()) + f.no_fix + f.no_position + f.truncated + f.time_back,
              f.cues);
    for (const auto& p : log.positions) ASSERT_TRUE(p.geodetic.has_value());
  }
}

// ---- first positions, family by family -----------------------------------------------------

struct FirstPosition {
  const char* name;
  double time_s, lat, lon, alt;
  double rel_alt;  // NaN: none
  const char* message;
};

TEST(DjiSrt, FirstPositionOfEachLayout) {
  const double none = std::nan("");
  const FirstPosition files[] = {
      // family 1: GPS(lon,lat,sats) BAROMETER (README's example), Hb in old_format
      {"juanirache/mavic_pro.SRT", 1.0, -20.2533, 149.0251, 1.9, 1.9, "GPS"},
      {"juanirache/mavic_pro_buggy.SRT", 1.0, 42.4668, -1.2218, 0.0, 0.0, "GPS"},
      {"juanirache/old_format.SRT", 1.0, -20.2533, 149.0251, 1.9, 1.9, "GPS"},
      {"juanirache/broken_incomplete.SRT", 1.0, -34.7383, -58.4563, 20.1, 20.1, "GPS"},
      // family 2: GPS (lon, lat, sats), H above home
      {"juanirache/p4_rtk.SRT", 0.0, -34.237922, -58.851745, 85.80, 85.80, "GPS"},
      {"juanirache/p4p_sample.SRT", 0.0, 47.4692, 8.2090, 45.60, 45.60, "GPS"},
      {"juanirache/mavic_mini.SRT", 0.0, 48.0771, -121.7458, 200.70, 200.70, "GPS"},
      {"juanirache/mix_p4rtk_mavic2pro.srt", 904.904, -34.650200, -59.409424, 17.39, 17.39, "GPS"},
      // family 3: Matrice 300, GPS(lat,lon,altM), CRLF
      {"juanirache/matrice_300.srt", 0.0, 36.6146, -6.1120, 0.3, 0.3, "GPS"},
      // family 4: [latitude : ..] [longtitude : ..] [altitude: ..]
      {"juanirache/m2zoom.first200.SRT", 0.0, 31.452012, 74.398751, 213.983002, none, "latitude"},
      {"juanirache/mavic_2pro_new.first200.SRT", 0.0, -35.080155, -60.286702, 0.0, none, "latitude"},
      {"juanirache/air2s.srt", 0.0, 41.424724, 2.234156, 117.0, none, "latitude"},
      {"juanirache/mavic_air2.srt", 0.0, 41.420684, 2.162162, 27.3, none, "latitude"},
      {"juanirache/broken_incomplete2.SRT", 0.0, -34.869950, -57.823395, 74.725998, none, "latitude"},
      {"juanirache/mavic_2_style.SRT", 0.0, -20.2533, 149.0251, 0.0, none, "latitude"},
      // family 5: [rel_alt: .. abs_alt: ..]
      {"juanirache/MAVIC3.srt", 0.0, 3.41531, -3.37440, 0.401, -2.400, "latitude"},
      {"callmarcus/Air3S_clip.SRT", 0.0, 34.270373, -84.176160, 302.208, 0.0, "latitude"},
      {"callmarcus/Mini5Pro_clip.SRT", 0.0, 53.365108, 6.460719, -122.769, 6.0, "latitude"},
      // family 6
      {"callmarcus/Avata360_clip.SRT", 0.0, 53.365080, 6.460739, -124.744, 5.4, "latitude"},
      {"callmarcus/Neo2_clip.SRT", 0.0, 45.607181, 13.753860, 113.9, 0.0, "latitude"},
      {"callmarcus/Neo2_nogps_clip.SRT", 0.099, 32.848932, -84.861966, 269.099, 0.4, "latitude"},
  };
  for (const auto& f : files) {
    SCOPED_TRACE(f.name);
    const FlightLog log = read_dji_srt(sample(f.name));
    ASSERT_FALSE(log.positions.empty());
    const LogPosition& p = log.positions.front();
    EXPECT_NEAR(p.time_s, f.time_s, 1e-9);
    EXPECT_NEAR(p.geodetic->lat_deg, f.lat, 1e-9);
    EXPECT_NEAR(p.geodetic->lon_deg, f.lon, 1e-9);
    EXPECT_NEAR(p.geodetic->alt_m, f.alt, 1e-9);
    if (std::isnan(f.rel_alt)) {
      EXPECT_FALSE(p.relative_alt_m.has_value());
    } else {
      ASSERT_TRUE(p.relative_alt_m.has_value());
      EXPECT_NEAR(*p.relative_alt_m, f.rel_alt, 1e-9);
    }
    EXPECT_EQ(p.place.message, f.message);
  }
}

TEST(DjiSrt, NotesSayWhatTheAltitudeIs) {
  EXPECT_TRUE(has_note(read_dji_srt(sample("juanirache/mavic_pro.SRT")), "height above take-off"));
  EXPECT_TRUE(has_note(read_dji_srt(sample("juanirache/p4_rtk.SRT")), "height above take-off"));
  EXPECT_TRUE(has_note(read_dji_srt(sample("juanirache/m2zoom.first200.SRT")), "does not document"));
  EXPECT_TRUE(has_note(read_dji_srt(sample("juanirache/mavic_2pro_new.first200.SRT")), "alt_m 0"));
  const FlightLog mavic3 = read_dji_srt(sample("juanirache/MAVIC3.srt"));  // abs_alt: no altitude note
  EXPECT_FALSE(has_note(mavic3, "alt_m"));
  EXPECT_TRUE(has_note(mavic3, "no attitude in the file"));
  EXPECT_TRUE(has_note(read_dji_srt(sample("juanirache/mavic_air.SRT")), "no position"));
}

// ---- attitude and gimbal --------------------------------------------------------------------

TEST(DjiSrt, P4RtkAircraftAndGimbalAttitudeOfTheFirstCue) {
  const FlightLog log = read_dji_srt(sample("juanirache/p4_rtk.SRT"));
  EXPECT_FALSE(has_note(log, "attitude"));
  EXPECT_FALSE(has_note(log, "gimbal"));
  ASSERT_EQ(log.attitudes.size(), 55u);
  // F.PRY (2.7°, -7.0°, 110.1°): pitch, roll, yaw. The body's forward axis in NED is
  // (cos p cos y, cos p sin y, -sin p); its right axis points down by cos p sin r (Z-Y-X Euler).
  const double p = deg2rad(2.7), r = deg2rad(-7.0), y = deg2rad(110.1);
  const LogAttitude& a = log.attitudes.front();
  EXPECT_EQ(a.time_s, 0.0);
  EXPECT_EQ(a.place.message, "F.PRY");
  EXPECT_EQ(a.place.index, 1);
  EXPECT_TRUE(x_axis(a.q_ned_frd).isApprox(Vec3(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), -std::sin(p)), 1e-12));
  EXPECT_NEAR(y_axis(a.q_ned_frd).z(), std::cos(p) * std::sin(r), 1e-12);

  // G.PRY (-24.4°, 0.0°, 110.4°): the optical axis 24.4° below the horizon, heading 110.4°.
  ASSERT_EQ(log.gimbal.size(), 55u);
  const LogGimbal& g = log.gimbal.front();
  EXPECT_EQ(g.reference, GimbalReference::kEarth);
  EXPECT_EQ(g.place.message, "G.PRY");
  const double gp = deg2rad(-24.4), gy = deg2rad(110.4);
  EXPECT_TRUE(x_axis(g.q).isApprox(Vec3(std::cos(gp) * std::cos(gy), std::cos(gp) * std::sin(gy), -std::sin(gp)), 1e-12));
  EXPECT_NEAR(y_axis(g.q).z(), 0.0, 1e-12);  // roll 0
}

TEST(DjiSrt, P4RtkGimbalYawIsAHeadingLikeTheAircraftYaw) {
  // README: the gimbal holds pitch -24.4° (-24.3° in 10 cues), roll 0, yaw 110.4°..112.2° while the aircraft's yaw reads
  // about 110°; a yaw relative to the body would read about 0. By hand: the largest difference of
  // the two yaws over the file is 3.2°; the labelled roll sits below -20° in all but 2 cues.
  const FlightLog log = read_dji_srt(sample("juanirache/p4_rtk.SRT"));
  ASSERT_EQ(log.gimbal.size(), log.attitudes.size());
  int rolled = 0;
  for (std::size_t i = 0; i < log.gimbal.size(); ++i) {
    const Vec3 cam = x_axis(log.gimbal[i].q), body = x_axis(log.attitudes[i].q_ned_frd);
    const double cam_yaw = rad2deg(std::atan2(cam.y(), cam.x()));
    const double body_yaw = rad2deg(std::atan2(body.y(), body.x()));
    EXPECT_GE(cam_yaw, 110.4 - 1e-9);
    EXPECT_LE(cam_yaw, 112.2 + 1e-9);
    EXPECT_LE(std::abs(cam_yaw - body_yaw), 3.2 + 1e-9);
    const double below_deg = rad2deg(std::asin(cam.z()));  // -24.4 in 45 cues, -24.3 in 10
    EXPECT_TRUE(std::abs(below_deg - 24.4) < 1e-9 || std::abs(below_deg - 24.3) < 1e-9) << below_deg;
    const Mat3 R = log.attitudes[i].q_ned_frd.toRotationMatrix();
    if (rad2deg(std::atan2(R(2, 1), R(2, 2))) > -20.0 + 1e-9) ++rolled;  // Z-Y-X roll; right wing up < 0
  }
  EXPECT_EQ(rolled, 2);
}

TEST(DjiSrt, BracketGimbalAnglesWithoutAircraftAttitude) {
  // Avata 360: [gb_yaw: -162.8 gb_pitch: 0.0 gb_roll: 0.0] in all 5 cues.
  const FlightLog log = read_dji_srt(sample("callmarcus/Avata360_clip.SRT"));
  ASSERT_EQ(log.gimbal.size(), 5u);
  EXPECT_TRUE(log.attitudes.empty());
  const LogGimbal& g = log.gimbal.front();
  EXPECT_EQ(g.reference, GimbalReference::kEarth);
  EXPECT_EQ(g.place.message, "gb_yaw");
  const double yaw = deg2rad(-162.8);
  EXPECT_TRUE(x_axis(g.q).isApprox(Vec3(std::cos(yaw), std::sin(yaw), 0.0), 1e-12));
  EXPECT_TRUE(has_note(log, "no aircraft attitude"));
  EXPECT_TRUE(has_note(log, "gb_yaw is taken as a heading"));
}

TEST(DjiSrt, MixedFamiliesInOneFile) {
  // 6 P4 RTK cues (family 2, with F.PRY and G.PRY), then 6 Mavic 2 Pro cues (family 4).
  const FlightLog log = read_dji_srt(sample("juanirache/mix_p4rtk_mavic2pro.srt"));
  ASSERT_EQ(log.positions.size(), 12u);
  const LogPosition& m2 = log.positions[6];  // cue 7: 00:15:09,942, [latitude : -34.651180] [longtitude : -59.409483]
  EXPECT_NEAR(m2.time_s, 909.942, 1e-9);
  EXPECT_NEAR(m2.geodetic->lat_deg, -34.651180, 1e-9);
  EXPECT_NEAR(m2.geodetic->lon_deg, -59.409483, 1e-9);
  EXPECT_NEAR(m2.geodetic->alt_m, 120.060997, 1e-9);
  EXPECT_EQ(m2.place.index, 7);
  EXPECT_NEAR(log.attitudes.back().time_s, 909.909, 1e-9);  // cue 6
  EXPECT_TRUE(has_note(log, "aircraft attitude (F.PRY) in 6 of 12 cues"));
  EXPECT_TRUE(has_note(log, "gimbal angles in 6 of 12 cues"));
  EXPECT_TRUE(has_note(log, "height above take-off"));
  EXPECT_TRUE(has_note(log, "does not document"));
}

// ---- time -----------------------------------------------------------------------------------

TEST(DjiSrt, MavicProTimesAndBarometer) {
  const FlightLog log = read_dji_srt(sample("juanirache/mavic_pro.SRT"));
  // Cues of 1 s from 00:00:01 to 00:07:49 (CONTENTS.md): DJI_SRT_Parser's duration, 468000 ms.
  EXPECT_EQ(log.positions.front().time_s, 1.0);
  EXPECT_EQ(log.positions.back().time_s, 468.0);
  EXPECT_EQ(log.positions.back().place.index, 468);
  // The largest BAROMETER in the file is 118.7 (DJI_SRT_Parser's 118.65 is after its smoothing).
  double top = 0;
  for (const auto& p : log.positions) top = std::max(top, *p.relative_alt_m);
  EXPECT_EQ(top, 118.7);
}

TEST(DjiSrt, WithoutTimecodesTheDateLinesTimeTheCues) {
  // mavic_2_style.SRT has the data of mavic_pro.SRT without timecodes; its date lines step by 1 s
  // from 2017.08.05 14:11:51 to 14:19:39 (CONTENTS.md), 468 cues over 468 s: by hand, 5 dates
  // (14:16:31, :35, :39, :43, :47) come twice, each after a skipped second. The repeats are
  // time_back.
  const FlightLog log = read_dji_srt(sample("juanirache/mavic_2_style.SRT"));
  ASSERT_EQ(log.positions.size(), 463u);
  EXPECT_EQ(skipped(log, "time_back"), 5);
  EXPECT_NEAR(log.positions[1].time_s, 1.0, 1e-9);
  EXPECT_NEAR(log.positions.back().time_s, 8 * 60 - 12.0, 1e-9);  // 14:19:39 - 14:11:51
  EXPECT_TRUE(has_note(log, "no timecodes"));
  // mavic_pro.SRT timed by its HOME lines' dates gives the same times.
  const FlightLog pro = read_dji_srt(sample("juanirache/mavic_pro.SRT"), {.time = DjiSrtTime::kDateLine});
  ASSERT_EQ(pro.positions.size(), 463u);
  for (std::size_t i = 0; i < 463; ++i) ASSERT_NEAR(pro.positions[i].time_s, log.positions[i].time_s, 1e-9) << i;
  EXPECT_TRUE(has_note(pro, "date lines"));
}

TEST(DjiSrt, DateLinesWithMillisecondsAndMicroseconds) {
  // MAVIC3: 2021-12-25 12:27:52.373 .. 12:31:58.710 (CONTENTS.md).
  const FlightLog m3 = read_dji_srt(sample("juanirache/MAVIC3.srt"), {.time = DjiSrtTime::kDateLine});
  EXPECT_NEAR(m3.positions.back().time_s, 4 * 60 + 6.337, 1e-6);
  // m2zoom: 2020-04-02 15:19:58,720,764 then 15:19:58,737,447 (ms, then µs).
  const FlightLog m2 = read_dji_srt(sample("juanirache/m2zoom.first200.SRT"), {.time = DjiSrtTime::kDateLine});
  EXPECT_NEAR(m2.positions[1].time_s, 0.016683, 1e-9);
  EXPECT_NEAR(m2.positions.back().time_s, 3.319975, 1e-6);  // 15:20:02,040,739
  // Timecodes: the frame clock, 16/17 ms steps.
  const FlightLog m2t = read_dji_srt(sample("juanirache/m2zoom.first200.SRT"));
  EXPECT_NEAR(m2t.positions[1].time_s, 0.016, 1e-12);
}

TEST(DjiSrt, Mavic3IsReadWhole) {
  const FlightLog log = read_dji_srt(sample("juanirache/MAVIC3.srt"));  // 3.6 MB
  ASSERT_EQ(log.positions.size(), 12318u);
  const LogPosition& last = log.positions.back();  // cue 12318: 00:04:06,340
  EXPECT_NEAR(last.time_s, 246.34, 1e-9);
  EXPECT_NEAR(last.geodetic->lat_deg, 3.41368, 1e-12);
  EXPECT_NEAR(last.geodetic->lon_deg, -3.37721, 1e-12);
  EXPECT_NEAR(last.geodetic->alt_m, 6.401, 1e-12);
  EXPECT_NEAR(*last.relative_alt_m, 3.6, 1e-12);
  for (std::size_t i = 1; i < log.positions.size(); ++i) {
    ASSERT_NEAR(log.positions[i].time_s - log.positions[i - 1].time_s, 0.02, 1e-9) << i;  // 50 fps
  }
}

// ---- robustness of the samples --------------------------------------------------------------

TEST(DjiSrt, TruncatedLastCuesAreCountedNotRead) {
  // broken_incomplete.SRT ends after cue 20's HOME line (no GPS line); broken_incomplete2.SRT in
  // cue 6's "[lo", and its cue 3 already stops at "[latit".
  const FlightLog a = read_dji_srt(sample("juanirache/broken_incomplete.SRT"));
  EXPECT_EQ(a.positions.back().place.index, 19);
  EXPECT_EQ(skipped(a, "truncated"), 1);
  const FlightLog b = read_dji_srt(sample("juanirache/broken_incomplete2.SRT"));
  ASSERT_EQ(b.positions.size(), 4u);
  EXPECT_EQ(b.positions[2].place.index, 4);
  EXPECT_NEAR(b.positions.back().geodetic->lat_deg, -34.869945, 1e-12);
  EXPECT_NEAR(b.positions.back().geodetic->lon_deg, -57.823383, 1e-12);
  EXPECT_EQ(skipped(b, "truncated"), 2);
  EXPECT_EQ(skipped(b, "no_position"), 0);
  // mavic_pro_buggy.SRT: GPS(N/A,N/A,3) from cue 15 (line 88) on, before a lock.
  const FlightLog c = read_dji_srt(sample("juanirache/mavic_pro_buggy.SRT"));
  EXPECT_EQ(skipped(c, "no_fix"), 16);
  EXPECT_EQ(c.positions[13].place.index, 14);
  EXPECT_GT(c.positions[14].place.index, 15);
}

TEST(DjiSrt, ByteOrderMarkAndNoFix) {
  for (const char* name : {"juanirache/mix_p4rtk_mavic2pro.srt", "juanirache/mavic_2pro_new.first200.SRT",
                           "juanirache/broken_incomplete2.SRT"}) {
    EXPECT_EQ(read_dji_srt(sample(name)).positions.front().place.index, 1) << name;
  }
  // Neo2_nogps: cues 1-3 at 0.000000, 0.000000 (no GPS lock), then a fix.
  const FlightLog log = read_dji_srt(sample("callmarcus/Neo2_nogps_clip.SRT"));
  EXPECT_EQ(skipped(log, "no_fix"), 3);
  EXPECT_EQ(log.positions.front().place.index, 4);
}

// ---- hand-made input ------------------------------------------------------------------------

constexpr const char* kTwoCues =
    "1\n00:00:00,000 --> 00:00:01,000\nGPS(10.5,45.25,12) BAROMETER:3.5\n\n"
    "2\n00:00:01,000 --> 00:00:02,000\nGPS(10.6,45.26,12) BAROMETER:4.5\n\n";

TEST(DjiSrtText, ReadsFromMemoryWithCrlfAndABom) {
  std::string crlf = "\xEF\xBB\xBF";
  for (const char* c = kTwoCues; *c != 0; ++c) crlf += *c == '\n' ? std::string("\r\n") : std::string(1, *c);
  const FlightLog log = parse_dji_srt(crlf, "mem.srt");
  EXPECT_EQ(log.source, "mem.srt");
  ASSERT_EQ(log.positions.size(), 2u);
  EXPECT_EQ(log.positions[1].geodetic->lat_deg, 45.26);
  EXPECT_EQ(log.positions[1].geodetic->lon_deg, 10.6);
  EXPECT_EQ(*log.positions[1].relative_alt_m, 4.5);
  EXPECT_EQ(log.positions[1].time_s, 1.0);
}

void expect_error(const std::string& text, int line, const std::string& field, const DjiSrtOptions& options = {}) {
  try {
    (void)parse_dji_srt(text, "bad.srt", options);
    ADD_FAILURE() << "no error for: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.srt");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

// A bad cue followed by a good one (so it is not the last cue, which may be cut short).
std::string then_good(const std::string& cue) {
  return cue + "\n\n9\n00:00:09,000 --> 00:00:10,000\n[latitude: 1.0] [longitude: 2.0]\n\n";
}

TEST(DjiSrtText, BadInputIsAnInputErrorNamingLineAndField) {
  expect_error("", 0, "");
  expect_error("\n\n  \r\n", 0, "");
  expect_error("hello world", 1, "cue");
  expect_error("\x01\x02\x03\xff\n\n", 1, "cue");
  expect_error(then_good("1\n00:00:xx,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: 2.0]"), 2, "timecode");
  expect_error(then_good("1\n00:61:00,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: 2.0]"), 2, "timecode");
  expect_error(then_good("1\n00:00:61,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: 2.0]"), 2, "timecode");
  expect_error(then_good("1\n00:00:00,000 --> \n[latitude: 1.0] [longitude: 2.0]"), 2, "timecode");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: nan] [longitude: 2.0]"), 3, "latitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: inf]"), 3, "longitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 1e999] [longitude: 2.0]"), 3, "latitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 95.0] [longitude: 2.0]"), 3, "latitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 5.0] [longitude: 200]"), 3, "longitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 5.0] [longitude: 2x]"), 3, "longitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 5.0]"), 3, "longitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 5.0] [longitude: 2] [altitude: -1e6]"), 3,
               "altitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS(149.0,-20.0,16) BAROMETER:abc"), 3, "BAROMETER");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS(1,2,3,4)"), 3, "GPS");
  // GPS(lat,lon,altM) read as Matrice 300: 149 is no latitude
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS(149.0,-20.0,0.0M)"), 3, "latitude");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS (1, 2, 3), H 5m, F.PRY (1°, 2°, nan°)"), 3, "F.PRY");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS (1, 2, 3), H 5m, G.PRY (1°, 2°, 1e9°)"), 3, "G.PRY");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[gb_pitch: -90.0]"), 3, "gb_yaw");
  // a later cue without a timecode, and a date-timed file whose cue has no date
  expect_error(then_good("1\n[latitude: 1.0] [longitude: 2.0]").insert(0, std::string(kTwoCues)), 9, "timecode");
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: 2.0]"), 1, "date",
               {.time = DjiSrtTime::kDateLine});
  expect_error(then_good("1\n2020-13-01 10:00:00\n[latitude: 1.0] [longitude: 2.0]"), 2, "date");
}

TEST(DjiSrtText, TheLastCueMayBeCutShortButNotTheOnlyOne) {
  // Cut inside a number: the bracket stays open.
  FlightLog log = parse_dji_srt(std::string(kTwoCues) + "3\n00:00:02,000 --> 00:00:03,000\nGPS(10.7,45.2", "t.srt");
  EXPECT_EQ(log.positions.size(), 2u);
  EXPECT_EQ(skipped(log, "truncated"), 1);
  // Cut before the height: less than the cue before it gave.
  log = parse_dji_srt(std::string(kTwoCues) + "3\n00:00:02,000 --> 00:00:03,000\nGPS(10.7,45.27,12) ", "t.srt");
  EXPECT_EQ(skipped(log, "truncated"), 1);
  // Cut after the timecode, and after the number.
  EXPECT_EQ(skipped(parse_dji_srt(std::string(kTwoCues) + "3\n00:00:02,0", "t.srt"), "truncated"), 1);
  EXPECT_EQ(skipped(parse_dji_srt(std::string(kTwoCues) + "3", "t.srt"), "truncated"), 1);
  // A complete last cue without a final newline is read.
  log = parse_dji_srt(std::string(kTwoCues) + "3\n00:00:02,000 --> 00:00:03,000\nGPS(10.7,45.27,12) BAROMETER:5", "t.srt");
  EXPECT_EQ(log.positions.size(), 3u);
  EXPECT_EQ(*log.positions.back().relative_alt_m, 5.0);
  // The only cue, cut short: nothing usable.
  expect_error("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 1.0] [longitude: 2", 1, "");
  expect_error("1\n00:00:00,000 --> 00:00:01,000\n[latitude: 1.0] [lo", 1, "");
  // Not the last cue, but its line stops inside a bracket: cut short too.
  log = parse_dji_srt(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS(149.0,-20.0"), "t.srt");
  EXPECT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(skipped(log, "truncated"), 1);
  // but a complete line with a bad tuple is an error
  expect_error(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS(149.0,-20.0 x)"), 3, "GPS");
}

TEST(DjiSrtText, RepeatsAndStepsBackInTimeAreCounted) {
  const FlightLog log = parse_dji_srt(std::string(kTwoCues) +
                                          "3\n00:00:00,500 --> 00:00:01,000\nGPS(10.7,45.27,12) BAROMETER:5\n\n"
                                          "4\n00:00:03,000 --> 00:00:04,000\nGPS(0.0,0.0,0) BAROMETER:5\n\n"
                                          "5\n00:00:04,000 --> 00:00:05,000\nISO:100 Shutter:60\n\n",
                                      "t.srt");
  EXPECT_EQ(log.positions.size(), 2u);
  EXPECT_EQ(skipped(log, "time_back"), 1);
  EXPECT_EQ(skipped(log, "no_fix"), 1);
  EXPECT_EQ(skipped(log, "no_position"), 1);
}

TEST(DjiSrtText, LegacyTokensWithoutSpacesBeforeColons) {
  // family 5 with no blanks around the colons, a '+' sign and abs_alt only.
  const FlightLog log = parse_dji_srt(
      "1\n00:00:00,000 --> 00:00:00,020\n[latitude:+3.5] [longitude:-3.25] [abs_alt:12.5] [gb_yaw:10 gb_pitch:-90]\n",
      "t.srt");
  ASSERT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.positions[0].geodetic->lat_deg, 3.5);
  EXPECT_EQ(log.positions[0].geodetic->alt_m, 12.5);
  EXPECT_FALSE(log.positions[0].relative_alt_m.has_value());
  ASSERT_EQ(log.gimbal.size(), 1u);
  EXPECT_TRUE(x_axis(log.gimbal[0].q).isApprox(Vec3(0, 0, 1), 1e-12));  // straight down
}

TEST(DjiSrtText, NotAvailableInsideTuples) {
  // GPS(N/A,N/A,n) is no fix; an attitude tuple with N/A is no attitude for that cue.
  const FlightLog log = parse_dji_srt(
      "1\n00:00:00,000 --> 00:00:01,000\nGPS (N/A, N/A, 3), H 5.0m, F.PRY (1.0\xC2\xB0, 2.0\xC2\xB0, 3.0\xC2\xB0)\n\n"
      "2\n00:00:01,000 --> 00:00:02,000\nGPS (7.5, 45.5, 9), H 6.0m, F.PRY (n/a, n/a, n/a), G.PRY (-90\xC2\xB0, 0\xC2\xB0, 10\xC2\xB0)\n\n",
      "t.srt");
  EXPECT_EQ(skipped(log, "no_fix"), 1);
  ASSERT_EQ(log.positions.size(), 1u);
  EXPECT_EQ(log.positions[0].geodetic->lat_deg, 45.5);
  ASSERT_EQ(log.attitudes.size(), 1u);
  EXPECT_EQ(log.attitudes[0].time_s, 0.0);
  ASSERT_EQ(log.gimbal.size(), 1u);
  EXPECT_EQ(log.gimbal[0].time_s, 1.0);
  // a height of N/A: no position (it would sit at another altitude), counted
  const FlightLog h = parse_dji_srt(then_good("1\n00:00:00,000 --> 00:00:01,000\nGPS (7.5, 45.5, 9), H n/a, H.S n/a") +
                                        "10\n00:00:10,000 --> 00:00:11,000\n[latitude: 1.5] [longitude: 2.0] [rel_alt: N/A abs_alt: 5]"
                                        " [gb_yaw: n/a gb_pitch: 0]\n\n"
                                        "11\n00:00:11,000 --> 00:00:12,000\n[latitude: n/a] [longitude: n/a]\n\n",
                                    "t.srt");
  EXPECT_EQ(skipped(h, "no_height"), 2);
  EXPECT_EQ(skipped(h, "no_fix"), 1);
  EXPECT_EQ(h.positions.size(), 1u);  // cue 9
  EXPECT_TRUE(h.gimbal.empty());
}

}  // namespace
}  // namespace flyloc::flightlog
