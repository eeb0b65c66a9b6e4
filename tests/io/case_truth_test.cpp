// truth.json of a labelled case (docs/formats.md, "Labelled cases (eval cases)").
#include "flyloc/io/case_truth.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io/io_test_util.hpp"

namespace flyloc::io {
namespace {

using testing::expect_input_error;
using testing::TempDir;

// The dev set's layout: many keys flyloc does not read, which it must ignore.
const std::string kGood = R"({
 "schema": "flyloc.kitti-truth/1",
 "case": "0011_Car000_f0001_n10",
 "source": {"dataset": "KITTI tracking training", "kitti_frames": [0, 9]},
 "class": "Car",
 "pool": "moving_vehicle",
 "static": false,
 "window_frames": 2,
 "dimensions_hwl_m": [1.5, 1.6, 3.7],
 "ego": {"heading_change_deg": -0.3, "path_length_m": 4.963, "manoeuvre": true},
 "observability": {"static": {"pos_std_m": null}},
 "frames": [
  {"frame": 7, "time_s": 0.6, "position_m": [-0.05, 15.25, -0.8], "velocity_mps": [0, 3.7, 0.1],
   "camera_m": [-0.06, 0.0, 0.0], "range_m": 15.2},
  {"frame": 8, "position_m": [-0.05, 15.6, -0.8]}
 ]
})";

TEST(case_truth, ReadsTheFieldsFlylocUses) {
  const CaseTruth t = parse_case_truth(kGood, "truth.json");
  EXPECT_EQ(t.schema, kKittiTruthSchema);
  EXPECT_EQ(t.object_class, "Car");
  EXPECT_EQ(t.pool, "moving_vehicle");
  EXPECT_EQ(t.is_static, false);
  EXPECT_EQ(t.window_frames, 2);
  EXPECT_EQ(t.manoeuvre, true);
  ASSERT_TRUE(t.ego_path_length_m);
  EXPECT_DOUBLE_EQ(*t.ego_path_length_m, 4.963);
  EXPECT_EQ(t.dimensions_hwl_m, Vec3(1.5, 1.6, 3.7));
  EXPECT_FALSE(t.target_id);
  ASSERT_EQ(t.frames.size(), 2u);
  EXPECT_EQ(t.frames[0].frame, 7);
  EXPECT_EQ(t.frames[0].position, Vec3(-0.05, 15.25, -0.8));
  ASSERT_TRUE(t.frames[0].velocity);
  EXPECT_EQ(*t.frames[0].velocity, Vec3(0, 3.7, 0.1));
  ASSERT_TRUE(t.frames[0].camera_position);
  EXPECT_EQ(*t.frames[0].camera_position, Vec3(-0.06, 0, 0));
  EXPECT_FALSE(t.frames[1].velocity);
  EXPECT_FALSE(t.frames[1].camera_position);
  ASSERT_NE(t.find(8), nullptr);
  EXPECT_EQ(t.find(8)->position.y(), 15.6);
  EXPECT_EQ(t.find(9), nullptr);
}

TEST(case_truth, GenericSchemaWithOnlyTheRequiredFields) {
  const CaseTruth t = parse_case_truth(
      R"({"schema": "flyloc.case-truth/1", "target_id": 3, "pool": null,
          "frames": [{"frame": 1, "position_m": [1, 2, 3]}]})",
      "t.json");
  EXPECT_EQ(t.schema, kCaseTruthSchema);
  EXPECT_EQ(t.target_id, 3);
  EXPECT_FALSE(t.pool);  // null is absent
  EXPECT_FALSE(t.is_static);
  EXPECT_FALSE(t.window_frames);
  EXPECT_FALSE(t.manoeuvre);
  EXPECT_FALSE(t.ego_path_length_m);
  EXPECT_FALSE(t.dimensions_hwl_m);
  ASSERT_EQ(t.frames.size(), 1u);
  EXPECT_EQ(t.frames[0].position, Vec3(1, 2, 3));
}

TEST(case_truth, ReadsAFileAndNamesAMissingOne) {
  TempDir dir;
  const std::string path = dir.write("truth.json", kGood);
  EXPECT_EQ(read_case_truth(path).frames.size(), 2u);
  const std::string what = expect_input_error([&] { (void)read_case_truth(dir.path("nope.json")); },
                                              dir.path("nope.json"), 0, "");
  EXPECT_NE(what.find("cannot read"), std::string::npos) << what;
}

// Replaces the first occurrence of `from` in the good document.
std::string with(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

struct Broken {
  std::string from, to;  // the edit of the good file
  std::string key;       // the key the error must name
  std::string says;      // part of the message
};

TEST(case_truth, EveryBrokenFieldIsAnInputErrorNamingItsKey) {
  const std::vector<Broken> cases{
      {R"("schema": "flyloc.kitti-truth/1",)", "", "schema", "is missing"},
      {R"("flyloc.kitti-truth/1")", R"("flyloc.kitti-truth/2")", "schema", "unsupported schema"},
      {R"("flyloc.kitti-truth/1")", "1", "schema", "must be a string"},
      {R"("class": "Car")", R"("class": 3)", "class", "must be a string"},
      {R"("pool": "moving_vehicle")", R"("pool": [])", "pool", "must be a string"},
      {R"("static": false)", R"("static": "no")", "static", "must be true or false"},
      {R"("window_frames": 2)", R"("window_frames": 2.5)", "window_frames", "must be an integer"},
      {R"("window_frames": 2)", R"("window_frames": 0)", "window_frames", "at least 1"},
      {R"("manoeuvre": true)", R"("manoeuvre": 1)", "ego.manoeuvre", "must be true or false"},
      {R"("path_length_m": 4.963)", R"("path_length_m": "far")", "ego.path_length_m", "must be a number"},
      {R"("path_length_m": 4.963)", R"("path_length_m": -1)", "ego.path_length_m", ">= 0"},
      {R"("ego": {)", R"("ego": 5, "x": {)", "ego", "must be an object"},
      {"[1.5, 1.6, 3.7]", "[1.5, 1.6]", "dimensions_hwl_m", "[x, y, z]"},
      {"[1.5, 1.6, 3.7]", "[1.5, 0, 3.7]", "dimensions_hwl_m", "sizes > 0"},
      {R"("frames": [)", R"("framez": [)", "frames", "is missing"},
      {R"("frames": [)", R"("frames": 5, "x": [)", "frames", "must be an array"},
      {R"({"frame": 7,)", R"({)", "frames[0].frame", "is missing"},
      {R"("frame": 7)", R"("frame": "7")", "frames[0].frame", "must be an integer"},
      {R"("frame": 8)", R"("frame": 7)", "frames[1].frame", "given twice"},
      {R"(, "position_m": [-0.05, 15.6, -0.8])", "", "frames[1].position_m", "is missing"},
      {R"([-0.05, 15.6, -0.8])", "null", "frames[1].position_m", "must not be null"},
      {R"([-0.05, 15.6, -0.8])", "[1, 2]", "frames[1].position_m", "[x, y, z]"},
      {R"([-0.05, 15.6, -0.8])", R"([1, "2", 3])", "frames[1].position_m[1]", "must be a number"},
      {R"([-0.05, 15.6, -0.8])", R"({"x": 1})", "frames[1].position_m", "[x, y, z]"},
      {R"([0, 3.7, 0.1])", "[0, 3.7]", "frames[0].velocity_mps", "[x, y, z]"},
      {R"([-0.06, 0.0, 0.0])", R"("here")", "frames[0].camera_m", "[x, y, z]"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key + ": " + c.to);
    const std::string what =
        expect_input_error([&] { (void)parse_case_truth(with(c.from, c.to), "case/truth.json"); },
                           "case/truth.json", 0, c.key);
    EXPECT_NE(what.find(c.says), std::string::npos) << what;
  }
}

TEST(case_truth, EmptyFramesAndNonObjectDocumentsAreErrors) {
  expect_input_error([] { (void)parse_case_truth(R"({"schema": "flyloc.case-truth/1", "frames": []})", "t"); }, "t",
                     0, "frames");
  expect_input_error([] { (void)parse_case_truth(R"({"schema": "flyloc.case-truth/1", "frames": [5]})", "t"); },
                     "t", 0, "frames[0]");
  expect_input_error([] { (void)parse_case_truth("[1, 2]", "t"); }, "t", 0, "");
  expect_input_error(
      [] {
        (void)parse_case_truth(R"({"schema": "flyloc.case-truth/1", "target_id": 0,
                                  "frames": [{"frame": 1, "position_m": [1, 2, 3]}]})",
                               "t");
      },
      "t", 0, "target_id");
}

TEST(case_truth, SyntaxErrorsNameTheLine) {
  const std::string what = expect_input_error([] { (void)parse_case_truth("{\n \"schema\": ,\n}", "t.json"); },
                                              "t.json", 2, "");
  EXPECT_NE(what.find("invalid JSON"), std::string::npos) << what;
  expect_input_error([] { (void)parse_case_truth(R"({"schema": "flyloc.case-truth/1", "frames": [{"frame": 1,
                          "position_m": [1e999, 0, 0]}]})", "t.json"); },
                     "t.json", 0, "");
}

}  // namespace
}  // namespace flyloc::io
