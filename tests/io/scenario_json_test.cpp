// Scenario files, schema flyloc.scenario/1 (docs/simulator.md sec. 8).
#include "flyloc/io/scenario_json.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "flyloc/core/error.hpp"

namespace flyloc::io {
namespace {

// The InputError a parse throws; fails the test if none.
InputError error_of(const std::string& text) {
  try {
    (void)parse_scenario_json(text, "s.json");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for: " << text;
  return InputError("none");
}

void expect_field(const std::string& text, const std::string& field) {
  const InputError e = error_of(text);
  EXPECT_EQ(e.field(), field) << e.what();
  EXPECT_EQ(e.source(), "s.json");
}

TEST(scenario_json, RoundTripsEveryPresetExactly) {
  for (const auto& name : sim::preset_names()) {
    const std::string text = scenario_to_json(*sim::preset(name));
    EXPECT_EQ(scenario_to_json(parse_scenario_json(text, name)), text) << name;
  }
}

TEST(scenario_json, RoundTripsEveryField) {
  sim::Scenario sc = *sim::preset("two-targets");
  sc.name = "all fields";
  sc.seed = std::numeric_limits<std::uint64_t>::max();
  sc.camera = CameraModel(640, 480, 500.25, 501.5, 320.1, 241.3, {-0.1, 0.01, 1e-4, -2e-4, 0.001});
  sc.flight = {.pattern = sim::FlightPattern::kSine, .num_frames = 33, .first_frame = 4,
               .frame_interval_s = 0.1, .max_speed_mps = 1.0 / 3.0, .time_constant_s = 1.7,
               .sine_period_s = 2.9, .direction = sim::Side::kRight,
               .start_position = Vec3(1e-17, -2.5, 30), .camera_yaw_deg = 271.3,
               .camera_pitch_deg = -12.5, .stabilised = true,
               .wind = {.steady_mps = Vec3(0.7, -0.2, 0), .gust_sigma_mps = 0.35,
                        .gust_time_s = 1.5, .seed = 77}};
  sc.targets[1].motion = sim::TargetMotion::kErratic;
  sc.targets[1].erratic_accel_mps2 = 0.7;
  sc.targets[0].motion = sim::TargetMotion::kCurved;
  sc.targets[0].turn_rate_deg_s = -3.25;
  sc.targets[0].turn_start_s = 1.5;  // and no end: written as null
  sc.targets[0].height_m = 0.1 + 0.2;  // not exactly representable: needs full precision
  sc.measurement = {.pixel_sigma = 1.5, .box_size_sigma = 0.05, .dropout_probability = 0.125,
                    .field_of_view = false, .position_noise_m = 0.3, .attitude_noise_deg = 0.7,
                    .edge_noise = true};
  sc.origin = Geodetic{36.3721, 127.3604, 71.5};
  const std::string text = scenario_to_json(sc);
  const sim::Scenario back = parse_scenario_json(text, "x");
  EXPECT_EQ(scenario_to_json(back), text);
  EXPECT_EQ(back.seed, sc.seed);
  EXPECT_EQ(back.camera.distortion(), sc.camera.distortion());
  EXPECT_EQ(back.camera.cy(), 241.3);
  EXPECT_EQ(back.flight.max_speed_mps, 1.0 / 3.0);
  EXPECT_EQ(back.flight.start_position, sc.flight.start_position);
  EXPECT_EQ(back.flight.wind.steady_mps, sc.flight.wind.steady_mps);
  EXPECT_EQ(back.flight.wind.seed, 77u);
  EXPECT_EQ(back.targets[0].height_m, 0.1 + 0.2);
  EXPECT_EQ(back.targets[1].motion, sim::TargetMotion::kErratic);
  EXPECT_EQ(back.targets[0].turn_start_s, 1.5);
  EXPECT_FALSE(back.targets[0].turn_end_s);
  EXPECT_NE(text.find("\"turn_end_s\": null"), std::string::npos) << text;
  EXPECT_FALSE(back.measurement.field_of_view);
  EXPECT_TRUE(back.measurement.edge_noise);
  ASSERT_TRUE(back.origin);
  EXPECT_EQ(back.origin->lon_deg, 127.3604);
  // The same scenario simulates to the same output.
  EXPECT_EQ(sim::simulate(back).detections.size(), sim::simulate(sc).detections.size());
  EXPECT_EQ(sim::simulate(back).truth.back().p_world, sim::simulate(sc).truth.back().p_world);
}

TEST(scenario_json, RoundTripsDirectionClimbAndFalseDetections) {
  for (const auto side : {sim::Side::kLeft, sim::Side::kRight, sim::Side::kForward,
                          sim::Side::kBackward}) {
    sim::Scenario sc = *sim::preset("descending");
    sc.flight.direction = side;
    sc.flight.climb_rate_mps = -1.0 / 3.0;
    sc.measurement.false_detection_probability = 0.1 + 0.2;  // needs full precision
    const std::string text = scenario_to_json(sc);
    const sim::Scenario back = parse_scenario_json(text, "x");
    EXPECT_EQ(scenario_to_json(back), text);
    EXPECT_EQ(back.flight.direction, side);
    EXPECT_EQ(back.flight.climb_rate_mps, -1.0 / 3.0);
    EXPECT_EQ(back.measurement.false_detection_probability, 0.1 + 0.2);
    EXPECT_EQ(sim::simulate(back).false_detections, sim::simulate(sc).false_detections);
  }
  const auto sc = parse_scenario_json(R"({"flight": {"direction": "forward", "climb_rate_mps": 0.5},
      "measurement": {"false_detection_probability": 0.25}})", "x");
  EXPECT_EQ(sc.flight.direction, sim::Side::kForward);
  EXPECT_EQ(sc.flight.climb_rate_mps, 0.5);
  EXPECT_EQ(sc.measurement.false_detection_probability, 0.25);
  EXPECT_EQ(parse_scenario_json(R"({"flight": {"direction": "backward"}})", "x").flight.direction,
            sim::Side::kBackward);
}

TEST(scenario_json, NewKeysAreOptionalAndZeroChangesNothing) {
  // A file written before the keys existed reads as the same scenario as one that gives them as 0.
  const std::string old = R"({"preset": "paper", "seed": 5,
      "measurement": {"pixel_sigma": 2, "dropout_probability": 0.3, "box_size_sigma": 0.1}})";
  const std::string zeros = R"({"preset": "paper", "seed": 5, "flight": {"climb_rate_mps": 0},
      "measurement": {"pixel_sigma": 2, "dropout_probability": 0.3, "box_size_sigma": 0.1,
                      "false_detection_probability": 0}})";
  const auto a = parse_scenario_json(old, "old.json"), b = parse_scenario_json(zeros, "new.json");
  EXPECT_EQ(a.flight.climb_rate_mps, 0.0);
  EXPECT_EQ(a.measurement.false_detection_probability, 0.0);
  EXPECT_EQ(scenario_to_json(a), scenario_to_json(b));
  const auto oa = sim::simulate(a), ob = sim::simulate(b);
  ASSERT_EQ(oa.detections.size(), ob.detections.size());
  for (std::size_t i = 0; i < oa.detections.size(); ++i) {
    EXPECT_EQ(oa.detections[i].box.left, ob.detections[i].box.left);
    EXPECT_EQ(oa.detections[i].box.top, ob.detections[i].box.top);
  }
  EXPECT_TRUE(ob.false_detections.empty());
}

TEST(scenario_json, NewKeysAreChecked) {
  expect_field(R"({"flight": {"direction": "up"}})", "flight.direction");
  const std::string message = error_of(R"({"flight": {"direction": "up"}})").what();
  EXPECT_NE(message.find("left, right, forward, backward"), std::string::npos) << message;
  expect_field(R"({"flight": {"climb_rate_mps": "fast"}})", "flight.climb_rate_mps");
  expect_field(R"({"flight": {"climb_rate_mps": -1}})", "flight.climb_rate_mps");  // 1.5 m, 7.8 s
  expect_field(R"({"preset": "descending", "flight": {"num_frames": 400}})",
               "flight.climb_rate_mps");  // 50 m at 1 m/s lasts 50 s, not 79.8
  expect_field(R"({"measurement": {"false_detection_probability": 1.5}})",
               "measurement.false_detection_probability");
  expect_field(R"({"measurement": {"false_detection_probability": -0.01}})",
               "measurement.false_detection_probability");
  expect_field(R"({"measurement": {"false_detection_probability": true}})",
               "measurement.false_detection_probability");
  expect_field(R"({"measurement": {"false_detections": 0.1}})", "measurement.false_detections");
}

TEST(scenario_json, EmptyObjectIsTheDefaultScenario) {
  EXPECT_EQ(scenario_to_json(parse_scenario_json("{}", "x")), scenario_to_json(sim::Scenario{}));
}

TEST(scenario_json, PresetOverride) {
  const auto sc = parse_scenario_json(R"({
    "schema": "flyloc.scenario/1", "preset": "paper-30", "seed": 7,
    "flight": {"num_frames": 20, "stabilised": true},
    "targets": [{"id": 1, "motion": "curved", "turn_rate_deg_s": 10},
                {"id": 5, "position_m": [1, 20, 1.5]}],
    "measurement": {"dropout_probability": 0.2}})", "x");
  const auto base = *sim::preset("paper-30");
  EXPECT_EQ(sc.name, "paper-30");
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_EQ(sc.flight.num_frames, 20);
  EXPECT_TRUE(sc.flight.stabilised);
  EXPECT_EQ(sc.flight.max_speed_mps, base.flight.max_speed_mps);
  ASSERT_EQ(sc.targets.size(), 2u);
  // Target 1 keeps the preset's placement; target 5 is new and starts from the defaults.
  EXPECT_EQ(sc.targets[0].motion, sim::TargetMotion::kCurved);
  EXPECT_EQ(sc.targets[0].turn_rate_deg_s, 10.0);
  EXPECT_EQ(sc.targets[0].position, base.targets[0].position);
  EXPECT_EQ(sc.targets[0].velocity, base.targets[0].velocity);
  EXPECT_EQ(sc.targets[1].id, 5);
  EXPECT_EQ(sc.targets[1].motion, sim::TargetMotion::kLinear);
  EXPECT_EQ(sc.targets[1].position, Vec3(1, 20, 1.5));
  EXPECT_EQ(sc.measurement.dropout_probability, 0.2);
  EXPECT_EQ(sc.measurement.pixel_sigma, base.measurement.pixel_sigma);

  EXPECT_EQ(parse_scenario_json(R"({"preset": "paper", "name": "mine"})", "x").name, "mine");
  EXPECT_TRUE(parse_scenario_json(R"({"preset": "paper", "targets": []})", "x").targets.empty());
  EXPECT_FALSE(parse_scenario_json(R"({"origin": null})", "x").origin);
  const auto origin = parse_scenario_json(R"({"origin": {"lat_deg": 1.5}})", "x").origin;
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->lat_deg, 1.5);
  EXPECT_EQ(origin->alt_m, 0.0);
}

TEST(scenario_json, Camera) {
  auto sc = parse_scenario_json(R"({"camera": {"image_width": 640, "image_height": 480}})", "x");
  EXPECT_EQ(sc.camera.fx(), 516.49);  // the default R, re-centred on the smaller image
  EXPECT_EQ(sc.camera.cx(), 319.5);
  EXPECT_EQ(sc.camera.cy(), 239.5);
  sc = parse_scenario_json(R"({"camera": {"R_px": 400}})", "x");
  EXPECT_EQ(sc.camera.fy(), 400.0);
  EXPECT_EQ(sc.camera.cx(), 639.5);
  sc = parse_scenario_json(R"({"camera": {"camera_matrix": [500, 0, 600, 0, 510, 350, 0, 0, 1],
                                          "distortion_coefficients": [0.1, 0, 0, 0]}})", "x");
  EXPECT_EQ(sc.camera.fx(), 500.0);
  EXPECT_EQ(sc.camera.fy(), 510.0);
  EXPECT_EQ(sc.camera.cy(), 350.0);
  EXPECT_EQ(sc.camera.distortion().size(), 4u);
  expect_field(R"({"camera": {"R_px": 400, "camera_matrix": [1,0,0,0,1,0,0,0,1]}})", "camera.R_px");
  expect_field(R"({"camera": {"camera_matrix": [500, 1, 600, 0, 510, 350, 0, 0, 1]}})",
               "camera.camera_matrix");
  expect_field(R"({"camera": {"camera_matrix": [500, 0, 600]}})", "camera.camera_matrix");
  expect_field(R"({"camera": {"R_px": -5}})", "camera.R_px");
  expect_field(R"({"camera": {"camera_matrix": [-5, 0, 600, 0, 510, 350, 0, 0, 1]}})",
               "camera.camera_matrix");  // found by CameraModel::validate
  expect_field(R"({"camera": {"image_width": 0}})", "camera.image_width");
  expect_field(R"({"camera": {"distortion_coefficients": [1, 2, 3]}})",
               "camera.distortion_coefficients");
}

TEST(scenario_json, UnknownKeyNamesItsPath) {
  expect_field(R"({"colour": "red"})", "colour");
  expect_field(R"({"flight": {"num_frame": 40}})", "flight.num_frame");
  expect_field(R"({"targets": [{}, {"id": 2, "speed": 1}]})", "targets[1].speed");
  expect_field(R"({"measurement": {"sigma": 1}})", "measurement.sigma");
  expect_field(R"({"origin": {"lat": 1}})", "origin.lat");
  expect_field(R"({"flight": {"wind": {"speed": 1}}})", "flight.wind.speed");
  expect_field(R"({"flight": {"wind": {"gust_time_s": 0}}})", "flight.wind.gust_time_s");
  const std::string message = error_of(R"({"flight": {"num_frame": 40}})").what();
  EXPECT_NE(message.find("num_frames"), std::string::npos) << message;  // lists the known keys
}

TEST(scenario_json, WrongTypesAndValues) {
  expect_field(R"([1, 2])", "");
  expect_field(R"({"flight": {"num_frames": "40"}})", "flight.num_frames");
  expect_field(R"({"flight": {"num_frames": 40.5}})", "flight.num_frames");
  expect_field(R"({"flight": {"num_frames": 1e12}})", "flight.num_frames");
  expect_field(R"({"flight": {"first_frame": 4294967297}})", "flight.first_frame");
  expect_field(R"({"flight": {"max_speed_mps": true}})", "flight.max_speed_mps");
  // nlohmann rejects an overflowing number while parsing, before any key is known.
  EXPECT_NE(std::string(error_of(R"({"flight": {"max_speed_mps": 1e999}})").what()).find("1e999"),
            std::string::npos);
  expect_field(R"({"flight": {"pattern": "zigzag"}})", "flight.pattern");
  expect_field(R"({"flight": {"direction": 1}})", "flight.direction");
  expect_field(R"({"flight": {"start_position_m": [0, 1]}})", "flight.start_position_m");
  expect_field(R"({"flight": {"start_position_m": [0, "1", 2]}})", "flight.start_position_m[1]");
  expect_field(R"({"flight": 3})", "flight");
  expect_field(R"({"targets": {"id": 1}})", "targets");
  expect_field(R"({"targets": [{"motion": "teleport"}]})", "targets[0].motion");
  expect_field(R"({"measurement": {"field_of_view": 1}})", "measurement.field_of_view");
  expect_field(R"({"seed": -1})", "seed");
  expect_field(R"({"seed": 1.5})", "seed");
  expect_field(R"({"name": 5})", "name");
  expect_field(R"({"preset": "nope"})", "preset");
  expect_field(R"({"schema": "flyloc.scenario/2"})", "schema");
}

TEST(scenario_json, FailedValidationNamesTheField) {
  expect_field(R"({"flight": {"num_frames": 1}})", "flight.num_frames");
  expect_field(R"({"measurement": {"dropout_probability": 2}})", "measurement.dropout_probability");
  expect_field(R"({"targets": [{"id": 3}, {"id": 3}]})", "targets[1].id");
  expect_field(R"({"origin": {"lat_deg": 100}})", "origin.lat_deg");
  const std::string message = error_of(R"({"flight": {"num_frames": 1}})").what();
  EXPECT_EQ(message, "s.json: 'flight.num_frames': must be at least 2");
}

TEST(scenario_json, SyntaxErrorNamesLineAndByte) {
  const InputError e = error_of("{\n  \"name\": \"x\",\n  \"seed\": ,\n}\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "");
  EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos) << e.what();
  EXPECT_EQ(error_of("").line(), 1);
  EXPECT_EQ(error_of("{\"a\": NaN}").line(), 1);
}

TEST(scenario_json, ReadsFiles) {
  const auto path = std::filesystem::path(::testing::TempDir()) / "flyloc_scenario_json_test.json";
  {
    std::ofstream out(path);
    out << R"({"preset": "stationary", "flight": {"num_frames": 5}})";
  }
  const auto sc = read_scenario_file(path.string());
  EXPECT_EQ(sc.name, "stationary");
  EXPECT_EQ(sc.flight.num_frames, 5);
  std::filesystem::remove(path);
  try {
    (void)read_scenario_file(path.string());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path.string());
  }
}

}  // namespace
}  // namespace flyloc::io
