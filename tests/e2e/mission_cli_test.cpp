// flyloc mission --sim end to end (docs/mission.md): the real binary flies the loop on rendered
// frames and writes its files.
#include <Eigen/Dense>

#include "e2e_util.hpp"

namespace flyloc::e2e {
namespace {

TEST(MissionCli, SimFliesThreeCyclesOnRenderedFramesLandsAndWritesItsFiles) {
  Sandbox sb;
  const std::string out = sb.path("mission");
  const Outcome r = sb.run({"mission", "--sim", "--seed", "1", "--out", out});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: completed")) << r;
  for (const char* name : {"result.json", "truth.csv", "flight_log.csv", "report.html", "telemetry.csv",
                           "detections.txt", "camera.yaml"}) {
    EXPECT_TRUE(fs::exists(out + "/" + name)) << name;
  }
  // The result: the last cycle's estimate, at a frame of the third burst.
  const Json result = Json::parse(read_text(out + "/result.json"));
  EXPECT_EQ(result.at("schema"), "flyloc.localization/1");
  const Json& t = result.at("targets").at(0);
  ASSERT_EQ(t.at("status"), "ok") << t.dump();
  const int frame = t.at("frame").get<int>();
  EXPECT_GT(frame, 80);
  EXPECT_LE(frame, 120);
  // Against the truth the mission wrote (simulate's format): within the estimate's own 99.9 %
  // ellipsoid (chi-square(3) 16.27).
  const Vec p = vec(t.at("position_m")), q = truth_position(out + "/truth.csv", 1, frame);
  Eigen::Matrix3d P;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) P(i, j) = t.at("position_cov_m2").at(i).at(j).get<double>();
  }
  const Eigen::Vector3d e(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
  EXPECT_LE(e.dot(P.ldlt().solve(e)), 16.27) << "error " << e.transpose();
  // The flight log: its header, the phases flown, on the ground at the end.
  const auto log = read_lines(out + "/flight_log.csv");
  ASSERT_GT(log.size(), 100U);
  EXPECT_EQ(log.front(), "time_s,phase,cycle,frame,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_deg,sp_vx_mps,sp_vy_mps,"
                         "sp_vz_mps,armed,in_air,limited");
  int frames = 0;
  bool burst = false, land = false;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const auto f = split(log[i]);
    burst = burst || f[1] == "burst";
    land = land || f[1] == "land";
    frames += f[3] != "0";
  }
  EXPECT_TRUE(burst && land);
  EXPECT_EQ(frames, 120);
  EXPECT_EQ(split(log.back())[15], "0");  // not in the air
  const std::string html = read_text(out + "/report.html");
  EXPECT_TRUE(contains(html, "class='topdown'"));
  EXPECT_TRUE(contains(html, "cycle 3"));
  EXPECT_TRUE(contains(html, "data:image/jpeg;base64,"));
}

TEST(MissionCli, FlagsAreCheckedBeforeFlying) {
  Sandbox sb;
  const Outcome help = sb.run({"mission", "--help"});
  ASSERT_EQ(help.code, 0) << help;
  for (const char* flag : {"--sim", "--mavlink", "--autopilot", "--seed", "--out", "--measurement-level", "--cycles", "--burst-frames", "--no-advisor", "--pattern",
                           "--failsafe"}) {
    EXPECT_TRUE(contains(help.out, flag)) << flag;
  }
  EXPECT_EQ(sb.run({"mission", "--out", sb.path("a")}).code, 2);  // one of --sim, --mavlink
  EXPECT_EQ(sb.run({"mission", "--sim", "--mavlink", "udp://:14540", "--out", sb.path("a")}).code, 2);
  const Outcome bad_url = sb.run({"mission", "--mavlink", "tcp://x:1", "--out", sb.path("a")});
  EXPECT_EQ(bad_url.code, 2) << bad_url;
  EXPECT_TRUE(contains(bad_url.err, "--mavlink")) << bad_url;
  EXPECT_EQ(sb.run({"mission", "--sim", "--autopilot", "px4", "--out", sb.path("a")}).code, 2);
  EXPECT_EQ(sb.run({"mission", "--sim", "--pattern", "sine", "--out", sb.path("b")}).code, 2);  // needs --no-advisor
  EXPECT_EQ(sb.run({"mission", "--sim", "--no-advisor", "--pattern", "zigzag", "--out", sb.path("c")}).code, 2);
  EXPECT_EQ(sb.run({"mission", "--sim", "--cycles", "0", "--out", sb.path("d")}).code, 2);
  EXPECT_FALSE(fs::exists(sb.path("d")));
  // At measurement level, the sine pattern without the advisor.
  const Outcome m = sb.run({"mission", "--sim", "--measurement-level", "--no-advisor", "--pattern", "sine", "--cycles",
                            "2", "--out", sb.path("e")});
  ASSERT_EQ(m.code, 0) << m;
  EXPECT_TRUE(contains(m.out, "sine-left")) << m;
  EXPECT_EQ(Json::parse(read_text(sb.path("e") + "/result.json")).at("targets").at(0).at("status"), "ok");
}

// --wind: the simulated autopilot flies its setpoints over the ground and leans into the wind, so
// the take-off in a 6 m/s wind climbs straight up over home (the flight model's drone would drift
// 6 m/s with it), and the mission localizes as in calm air.
TEST(MissionCli, WindIsFlownAsAnAutopilotFliesIt) {
  Sandbox sb;
  const Outcome r = sb.run({"mission", "--sim", "--measurement-level", "--cycles", "1", "--wind", "6,0", "--out",
                            sb.path("w")});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "outcome: completed")) << r;
  const Table log = Table::read(sb.path("w") + "/flight_log.csv");
  int takeoff = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    if (log.rows[i].at(log.column("phase")) != "takeoff") continue;
    ++takeoff;
    EXPECT_LT(std::hypot(log.number(i, "x_m"), log.number(i, "y_m")), 1e-3) << i;
  }
  EXPECT_GT(takeoff, 5);
  EXPECT_EQ(Json::parse(read_text(sb.path("w") + "/result.json")).at("targets").at(0).at("status"), "ok");
  for (const auto& [args, flag] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--wind", "6"}, "--wind"},
           {{"--wind", "6,nan"}, "--wind"},
           {{"--gust-sigma-mps", "-1"}, "--gust-sigma-mps"}}) {
    std::vector<std::string> cmd{"mission", "--sim", "--measurement-level", "--out", sb.path("x")};
    cmd.insert(cmd.end(), args.begin(), args.end());
    const Outcome bad = sb.run(cmd);
    EXPECT_EQ(bad.code, 2) << bad;
    EXPECT_TRUE(contains(bad.err, flag)) << bad;
  }
  const Outcome mav = sb.run({"mission", "--mavlink", "udp://:14599", "--wind", "3,0", "--out", sb.path("y")});
  EXPECT_EQ(mav.code, 2) << mav;
  EXPECT_TRUE(contains(mav.err, "--wind")) << mav;
  EXPECT_FALSE(fs::exists(sb.path("x")) || fs::exists(sb.path("y")));
}

// --geofence: a GeoJSON square 12 m on a side about --home that the burst would cross. The
// mission flies inside it (the steps it limited marked), and a bad file is exit 2 naming the file
// and the field.
TEST(MissionCli, PolygonGeofenceFromGeoJson) {
  Sandbox sb;
  const double lat = 47.3977419, lon = 8.5455938;
  const double dlat = 6 / 111132.0, dlon = 6 / (111132.0 * std::cos(lat * M_PI / 180));  // 6 m, to 0.5 %
  const auto corner = [&](double sy, double sx) {
    std::string p = "[";
    p += std::to_string(lon + sx * dlon);
    p += ',';
    p += std::to_string(lat + sy * dlat);
    return p + "]";
  };
  std::string ring = "[";
  for (const auto& [sy, sx] : {std::pair{-1, -1}, {-1, 1}, {1, 1}, {1, -1}, {-1, -1}}) {
    if (ring.size() > 1) ring += ',';
    ring += corner(sy, sx);
  }
  ring += "]";
  write_text(sb.path("fence.geojson"),
             R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": )"
             R"({"type": "Point", "coordinates": [8.5, 47.3]}}, {"type": "Feature", "properties": {}, "geometry": )"
             R"({"type": "Polygon", "coordinates": [)" + ring + "]}}]}");
  const std::string home = "47.3977419,8.5455938,488";
  const Outcome r = sb.run({"mission", "--sim", "--measurement-level", "--cycles", "1", "--geofence",
                            sb.path("fence.geojson"), "--home", home, "--out", sb.path("m")});
  ASSERT_EQ(r.code, 0) << r;
  const Table log = Table::read(sb.path("m") + "/flight_log.csv");
  int limited = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    limited += static_cast<int>(log.number(i, "limited"));
    EXPECT_LT(std::max(std::abs(log.number(i, "x_m")), std::abs(log.number(i, "y_m"))), 6 * 1.005 + 5) << i;
  }
  EXPECT_GT(limited, 0);

  write_text(sb.path("open.geojson"), R"({"type": "Polygon", "coordinates": [[[8.5, 47.3], [8.6, 47.3], [8.6, 47.4]]]})");
  const Outcome open = sb.run({"mission", "--sim", "--measurement-level", "--geofence", sb.path("open.geojson"), "--home",
                               home, "--out", sb.path("n")});
  EXPECT_EQ(open.code, 2) << open;
  EXPECT_TRUE(contains(open.err, sb.path("open.geojson")) && contains(open.err, "'coordinates[0]'")) << open;
  write_text(sb.path("far.geojson"), R"({"type": "Polygon", "coordinates": [[[9.5, 47.3], [9.6, 47.3], [9.6, 47.4], [9.5, 47.3]]]})");
  const Outcome far = sb.run({"mission", "--sim", "--measurement-level", "--geofence", sb.path("far.geojson"), "--home",
                              home, "--out", sb.path("n")});
  EXPECT_EQ(far.code, 2) << far;
  EXPECT_TRUE(contains(far.err, "take-off point inside")) << far;
  const Outcome nohome = sb.run({"mission", "--sim", "--measurement-level", "--geofence", sb.path("fence.geojson"),
                                 "--out", sb.path("n")});
  EXPECT_EQ(nohome.code, 2) << nohome;
  EXPECT_TRUE(contains(nohome.err, "--home")) << nohome;
  // A hole: across the outer ring (exit 2 naming the hole's ring), and around take-off.
  std::string hole_ring = "[";  // a square 4 m on a side about home
  for (const auto& [sy, sx] : {std::pair{-1, -1}, {-1, 1}, {1, 1}, {1, -1}, {-1, -1}}) {
    if (hole_ring.size() > 1) hole_ring += ',';
    hole_ring += corner(sy / 3.0, sx / 3.0);
  }
  hole_ring += "]";
  std::string crossing = "[";  // from 4 m east of home to 8 m east: across the east edge at 6 m
  for (const auto& [sy, sx] : {std::pair{-0.5, 0.7}, {-0.5, 1.3}, {0.5, 1.3}, {0.5, 0.7}, {-0.5, 0.7}}) {
    if (crossing.size() > 1) crossing += ',';
    crossing += corner(sy, sx);
  }
  crossing += "]";
  write_text(sb.path("crossing.geojson"), R"({"type": "Polygon", "coordinates": [)" + ring + "," + crossing + "]}");
  const Outcome cross = sb.run({"mission", "--sim", "--measurement-level", "--geofence", sb.path("crossing.geojson"),
                                "--home", home, "--out", sb.path("n")});
  EXPECT_EQ(cross.code, 2) << cross;
  EXPECT_TRUE(contains(cross.err, "'coordinates[1]'") && contains(cross.err, "meets the outer ring")) << cross;
  write_text(sb.path("holed.geojson"), R"({"type": "Polygon", "coordinates": [)" + ring + "," + hole_ring + "]}");
  const Outcome in_hole = sb.run({"mission", "--sim", "--measurement-level", "--geofence", sb.path("holed.geojson"),
                                  "--home", home, "--out", sb.path("n")});
  EXPECT_EQ(in_hole.code, 2) << in_hole;
  EXPECT_TRUE(contains(in_hole.err, "outside every hole")) << in_hole;
  EXPECT_FALSE(fs::exists(sb.path("n")));
}

}  // namespace
}  // namespace flyloc::e2e
