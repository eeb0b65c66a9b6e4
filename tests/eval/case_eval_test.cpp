// `flyloc eval cases` on synthetic case folders written here: a camera flying a curved path
// (lateral acceleration, so bearings alone fix the range), a static and a constant-velocity
// target projected exactly plus tiny seeded noise, and broken cases.
#include "flyloc/eval/case_eval.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <random>

#include "flyloc/core/error.hpp"
#include "flyloc/geometry/camera.hpp"
#include "io/io_test_util.hpp"

namespace flyloc::eval {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

constexpr double kDt = 0.1;
constexpr double kNoisePx = 0.05;

// R_world_cam of a camera looking north, level: cam x = east, cam y = down, cam z = north.
Pose3 pose_at(double t) {
  Pose3 T;
  T.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  T.t = Vec3(1.5 * t * t, 5.0 * t, 1.6);  // 3 m/s^2 sideways while driving north at 5 m/s
  return T;
}

struct SyntheticCase {
  std::string name;
  int first_frame = 1, frames = 20;
  Vec3 p0{2.0, 25.0, 0.8}, v{0, 0, 0};  // target centre at the first frame, velocity
  std::string truth_extra;               // more top-level keys, e.g. "\"pool\": \"x\","
  std::uint64_t seed = 1;
  int truth_frames_dropped_at_end = 0;
};

double normal(std::mt19937_64& rng) {  // Box-Muller, independent of the standard library
  const auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double u1 = 1.0 - uniform(), u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
}

// Writes <root>/<name>/{camera.yaml, telemetry.csv, detections.csv, truth.json}.
void write_case(const fs::path& root, const SyntheticCase& c) {
  const fs::path dir = root / c.name;
  fs::create_directories(dir);
  const CameraModel cam(1280, 720, 800, 800, 639.5, 359.5);
  std::ofstream(dir / "camera.yaml") << "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n"
                                        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                        "   data: [ 800., 0., 639.5, 0., 800., 359.5, 0., 0., 1. ]\n";
  std::string telemetry = "frame,time_s,x_m,y_m,z_m,qw,qx,qy,qz\n", detections;
  nlohmann::json frames = nlohmann::json::array();
  std::mt19937_64 rng(c.seed);
  for (int k = 0; k < c.frames; ++k) {
    const int frame = c.first_frame + k;
    const double t = k * kDt;
    const Pose3 T = pose_at(t);
    const Vec3 p = c.p0 + c.v * t;
    telemetry += fmt::format("{},{},{},{},{},0.7071067811865476,-0.7071067811865476,0,0\n", frame, t, T.t.x(),
                             T.t.y(), T.t.z());
    const auto px = cam.project(T.inverse() * p);
    ASSERT_TRUE(px);
    const Vec2 m = *px + kNoisePx * Vec2(normal(rng), normal(rng));
    detections += fmt::format("{},1,{},{},40,60,1,-1,-1,-1\n", frame, m.x() - 20, m.y() - 30);
    if (k < c.frames - c.truth_frames_dropped_at_end) {
      frames.push_back({{"frame", frame}, {"position_m", {p.x(), p.y(), p.z()}}, {"velocity_mps", {c.v.x(), c.v.y(), c.v.z()}}});
    }
  }
  std::ofstream(dir / "telemetry.csv") << telemetry;
  std::ofstream(dir / "detections.csv") << detections;
  std::ofstream(dir / "truth.json") << "{\"schema\": \"flyloc.case-truth/1\", " << c.truth_extra
                                    << " \"frames\": " << frames.dump() << "}\n";
}

// Camera path length over the window: 20 frames at 0.1 s, sqrt((3t)^2 + 25) m/s.
constexpr const char* kStaticLabels =
    R"("pool": "parked", "static": true, "window_frames": 20, "ego": {"manoeuvre": true, "path_length_m": 10.6},)";
constexpr const char* kMovingLabels =
    R"("pool": "walking", "static": false, "window_frames": 10, "ego": {"manoeuvre": false, "path_length_m": 4.6},)";

class CaseEval : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(dir_.path("cases"));
    write_case(root_, {.name = "b_static", .truth_extra = kStaticLabels});
    write_case(root_, {.name = "a_moving", .first_frame = 101, .frames = 10, .p0 = {-3, 20, 0.8}, .v = {1.0, 0.5, 0},
                       .truth_extra = kMovingLabels, .seed = 2});
    fs::create_directories(root_ / "notes");  // no case files: not a case
    std::ofstream(root_ / "README.md") << "not a case\n";
  }
  [[nodiscard]] std::string root() const { return root_.string(); }
  static CaseEvalOptions options(Method m) {
    CaseEvalOptions o;
    o.localize.method = m;
    o.localize.pixel_sigma = 0.1;
    return o;
  }

  TempDir dir_;
  fs::path root_;
};

const GroupStats* group(const CaseEvalResult& r, const std::string& name) {
  for (const auto& g : r.groups) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

TEST_F(CaseEval, MleAndLinearAnswerWithSmallErrorsAndTheExpectedGroups) {
  for (const Method m : {Method::kMle, Method::kLinear}) {
    SCOPED_TRACE(std::string(to_string(m)));
    const CaseEvalResult r = run_case_eval(root(), options(m));
    EXPECT_EQ(r.case_names, (std::vector<std::string>{"a_moving", "b_static"}));  // sorted, "notes" left out
    EXPECT_TRUE(r.input_errors.empty());
    ASSERT_EQ(r.rows.size(), 2u);
    for (const auto& row : r.rows) {
      SCOPED_TRACE(row.case_name + ": " + row.message);
      EXPECT_EQ(row.status, Status::kOk);
      EXPECT_EQ(row.target_id, 1);
      EXPECT_LT(row.range_error_rel, 0.01);
      EXPECT_LT(row.position_error_m, 0.3);
      EXPECT_LE(row.horizontal_error_m, row.position_error_m);
      EXPECT_GE(row.nees_3d, 0);
      EXPECT_GE(row.nees_h, 0);
      EXPECT_EQ(row.covered95_3d, row.nees_3d <= kChi2Dof3P95);
      // At the last frame: moving (-2.1, 20.45, 0.8) from the camera at t = 0.9 s, static (2, 25, 0.8) at 1.9 s.
      const Vec3 p = row.case_name == "a_moving" ? Vec3(-2.1, 20.45, 0.8) : Vec3(2, 25, 0.8);
      EXPECT_NEAR(row.true_range_m, (p - pose_at(row.case_name == "a_moving" ? 0.9 : 1.9).t).norm(), 1e-9);
    }
    EXPECT_EQ(r.rows[0].frame, 110);  // the last frame: the default reference
    EXPECT_EQ(r.rows[0].labels.pool, "walking");

    std::vector<std::string> names;
    for (const auto& g : r.groups) names.push_back(g.name);
    EXPECT_EQ(names, (std::vector<std::string>{"all", "static", "moving", "static, camera moved >= 5 m",
                                               "pool: parked", "pool: walking", "window: 10 frames",
                                               "window: 20 frames", "manoeuvre: yes", "manoeuvre: no",
                                               "static, answered with a moving model"}));
    for (const auto& g : r.groups) {
      EXPECT_EQ(g.cases, g.name == "all" ? 2 : 1) << g.name;
      EXPECT_EQ(g.ok, g.cases) << g.name;
      EXPECT_EQ(g.failed + g.unobservable + g.insufficient, 0) << g.name;
      EXPECT_DOUBLE_EQ(g.answered, 1.0) << g.name;
    }
    const GroupStats* all = group(r, "all");
    ASSERT_NE(all, nullptr);
    EXPECT_LT(all->range_error_rel_p90, 0.01);
    EXPECT_NEAR(all->nees_3d_mean, 0.5 * (r.rows[0].nees_3d + r.rows[1].nees_3d), 1e-12);
    EXPECT_NEAR(all->nees_3d_low, chi_square_quantile(6, 0.025) / 2, 1e-12);
  }
}

TEST_F(CaseEval, GlobAndLimitSelectCasesInNameOrder) {
  CaseEvalOptions o = options(Method::kMle);
  o.cases_glob = "b_*";
  EXPECT_EQ(case_folders(root(), o), std::vector<std::string>{"b_static"});
  o.cases_glob = "";
  o.limit = 1;
  EXPECT_EQ(case_folders(root(), o), std::vector<std::string>{"a_moving"});
  o.cases_glob = "zzz*";
  o.limit.reset();
  try {
    (void)run_case_eval(root(), o);
    ADD_FAILURE() << "no InputError for a glob that matches nothing";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), root());
    EXPECT_NE(std::string(e.what()).find("zzz*"), std::string::npos) << e.what();
  }
}

TEST_F(CaseEval, AMissingFolderIsAnInputErrorNamingIt) {
  const std::string missing = dir_.path("no-such-folder");
  try {
    (void)run_case_eval(missing, options(Method::kMle));
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), missing);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST_F(CaseEval, InvalidOptionsNameTheField) {
  CaseEvalOptions o = options(Method::kMle);
  o.limit = 0;
  EXPECT_EQ(o.validate(), "limit must be at least 1");
  o.limit.reset();
  o.localize.pixel_sigma = -1;
  EXPECT_EQ(o.validate().rfind("pixel_sigma", 0), 0u) << o.validate();
  EXPECT_THROW((void)run_case_eval(root(), o), InputError);
}

TEST_F(CaseEval, BrokenCasesAreListedNotFatal) {
  write_case(root_, {.name = "c_broken", .truth_extra = kStaticLabels});
  {
    std::string text = dir_.read("cases/c_broken/truth.json");
    const auto at = text.find("\"position_m\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 12, "\"position\"");
    std::ofstream(root_ / "c_broken" / "truth.json") << text;
  }
  // The truth ends before the estimate's reference frame (the last detection).
  write_case(root_, {.name = "d_short_truth", .truth_extra = kStaticLabels, .truth_frames_dropped_at_end = 1});
  fs::create_directories(root_ / "e_no_camera");
  std::ofstream(root_ / "e_no_camera" / "truth.json") << "{}";

  const CaseEvalResult r = run_case_eval(root(), options(Method::kMle));
  EXPECT_EQ(r.case_names.size(), 5u);
  EXPECT_EQ(r.rows.size(), 2u);
  ASSERT_EQ(r.input_errors.size(), 3u);
  EXPECT_EQ(r.input_errors[0].case_name, "c_broken");
  EXPECT_EQ(fs::path(r.input_errors[0].source).filename(), "truth.json");
  EXPECT_EQ(r.input_errors[0].field, "frames[0].position_m");
  EXPECT_EQ(r.input_errors[1].case_name, "d_short_truth");
  EXPECT_EQ(r.input_errors[1].field, "frames");
  EXPECT_NE(r.input_errors[1].message.find("frame 20"), std::string::npos) << r.input_errors[1].message;
  EXPECT_EQ(r.input_errors[2].case_name, "e_no_camera");
  EXPECT_EQ(fs::path(r.input_errors[2].source).filename(), "camera.yaml");
  ASSERT_FALSE(r.groups.empty());
  EXPECT_EQ(r.groups[0].cases, 2);  // input errors are not cases of a group

  const std::string md = to_markdown(r);
  EXPECT_NE(md.find("3 input errors"), std::string::npos) << md;
  EXPECT_NE(md.find("- c_broken: "), std::string::npos) << md;
  EXPECT_NE(md.find("'frames[0].position_m'"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(to_json(r));
  EXPECT_EQ(j.at("schema"), "flyloc.eval.cases/1");
  EXPECT_EQ(j.at("options").at("method"), "mle");
  EXPECT_EQ(j.at("options").at("speed_sigma_mps"), 2.5);  // the defaults, for the record
  EXPECT_EQ(j.at("options").at("velocity_change_sigma_mps"), 0.5);
  EXPECT_EQ(j.at("cases").size(), 2u);
  ASSERT_EQ(j.at("input_errors").size(), 3u);
  EXPECT_EQ(j.at("input_errors")[0].at("key"), "frames[0].position_m");
  EXPECT_EQ(j.at("groups")[0].at("name"), "all");
}

// Hand-computed: 4 rows, 3 answers with known errors and NEES.
TEST(case_eval_groups, StatisticsOfHandMadeRows) {
  std::vector<CaseRow> rows(4);
  const double err[] = {0.1, 0.2, 0.4}, nees3[] = {1.0, 2.0, 9.0}, neesh[] = {0.5, 7.0, 1.5};
  for (int i = 0; i < 3; ++i) {
    rows[i].status = Status::kOk;
    rows[i].range_error_rel = err[i];
    rows[i].position_error_m = 10 * err[i];
    rows[i].nees_3d = nees3[i];
    rows[i].nees_h = neesh[i];
    rows[i].covered95_3d = nees3[i] <= kChi2Dof3P95;
    rows[i].covered95_h = neesh[i] <= kChi2Dof2P95;
    rows[i].labels.is_static = true;
    rows[i].labels.ego_path_length_m = 2.0 * i;  // 0, 2, 4 m: none moved 5 m
  }
  rows[3].status = Status::kUnobservable;
  rows[3].labels.is_static = false;
  const auto g = group_stats(rows);
  ASSERT_EQ(g.size(), 3u);  // all, static, moving; no labels for the others
  EXPECT_EQ(g[0].name, "all");
  EXPECT_EQ(g[0].cases, 4);
  EXPECT_EQ(g[0].ok, 3);
  EXPECT_EQ(g[0].unobservable, 1);
  EXPECT_DOUBLE_EQ(g[0].answered, 0.75);
  EXPECT_DOUBLE_EQ(g[0].range_error_rel_median, 0.2);
  EXPECT_NEAR(g[0].range_error_rel_p90, 0.36, 1e-12);  // 0.2 + 0.8 * (0.4 - 0.2)
  EXPECT_DOUBLE_EQ(g[0].position_error_median_m, 2.0);
  EXPECT_DOUBLE_EQ(g[0].coverage_3d, 2.0 / 3);
  EXPECT_DOUBLE_EQ(g[0].coverage_h, 2.0 / 3);
  EXPECT_DOUBLE_EQ(g[0].nees_3d_mean, 4.0);
  EXPECT_DOUBLE_EQ(g[0].nees_h_mean, 3.0);
  // chi2_9 quantiles: 2.7004 and 19.0228; chi2_6: 1.2373 and 14.4494.
  EXPECT_NEAR(g[0].nees_3d_low, 2.700389 / 3, 1e-5);
  EXPECT_NEAR(g[0].nees_3d_high, 19.022768 / 3, 1e-5);
  EXPECT_NEAR(g[0].nees_h_low, 1.237344 / 3, 1e-5);
  EXPECT_NEAR(g[0].nees_h_high, 14.449375 / 3, 1e-5);
  EXPECT_EQ(g[1].name, "static");
  EXPECT_EQ(g[1].cases, 3);
  EXPECT_EQ(g[2].name, "moving");
  EXPECT_EQ(g[2].ok, 0);
  EXPECT_TRUE(std::isnan(g[2].range_error_rel_median));
  EXPECT_TRUE(std::isnan(g[2].nees_3d_mean));
}

// The model choice's misses: answers (ok) whose model is not the truth's motion; unanswered rows
// and rows without a model stay out.
TEST(case_eval_groups, AnswersWithTheWrongMotionModel) {
  std::vector<CaseRow> rows(6);
  const struct {
    bool is_static;
    Status status;
    const char* model;
  } spec[] = {{true, Status::kOk, "static"},
              {true, Status::kOk, "ground_constant_velocity"},
              {true, Status::kUnobservable, "constant_velocity"},
              {false, Status::kOk, "static"},
              {false, Status::kOk, "static"},
              {false, Status::kOk, ""}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].labels.is_static = spec[i].is_static;
    rows[i].status = spec[i].status;
    rows[i].model = spec[i].model;
    rows[i].range_error_rel = 0.1 * static_cast<double>(i + 1);
  }
  const auto g = group_stats(rows);
  ASSERT_EQ(g.size(), 5u);  // all, static, moving and the two
  EXPECT_EQ(g[3].name, "static, answered with a moving model");
  EXPECT_EQ(g[3].cases, 1);
  EXPECT_DOUBLE_EQ(g[3].range_error_rel_median, 0.2);
  EXPECT_EQ(g[4].name, "moving, answered with the static model");
  EXPECT_EQ(g[4].cases, 2);
  EXPECT_EQ(g[4].ok, 2);
  EXPECT_DOUBLE_EQ(g[4].range_error_rel_median, 0.45);
}

TEST(case_eval_groups, ChiSquareQuantilesMatchTables) {
  EXPECT_NEAR(chi_square_quantile(3, 0.95), kChi2Dof3P95, 1e-9);
  EXPECT_NEAR(chi_square_quantile(2, 0.95), kChi2Dof2P95, 1e-9);
  EXPECT_NEAR(chi_square_quantile(30, 0.975), 46.979242, 1e-5);
  EXPECT_NEAR(chi_square_quantile(3, 0.025), 0.2157953, 1e-6);
}

}  // namespace
}  // namespace flyloc::eval
