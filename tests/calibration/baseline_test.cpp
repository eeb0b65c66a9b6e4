// Baseline calibration (the paper's Procedure 1; docs/calibration.md, "Baseline calibration"):
// registration on synthetic shifts, bad input, five rendered wall flights of the paper's pattern,
// and localization with the calibrated baselines against the true poses.
#include "flyloc/calibration/baseline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <unistd.h>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/render/renderer.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::calibration {
namespace {

bool verbose() { return std::getenv("FLYLOC_TEST_VERBOSE") != nullptr; }

BaselineOptions scale_from(double wall_distance_m, double tile_width_m = 0) {
  BaselineOptions o;
  o.wall_distance_m = wall_distance_m;
  o.tile_width_m = tile_width_m;
  return o;
}

// ---------------------------------------------------------------------------------------------
// Registration on synthetic images

// Smooth random texture (seeded): white noise blurred at two scales, 8-bit.
cv::Mat texture(int w, int h, unsigned seed) {
  cv::Mat n(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(n, cv::RNG::NORMAL, 0, 1);
  cv::Mat a, b;
  cv::GaussianBlur(n, a, cv::Size(), 1.5);
  cv::GaussianBlur(n, b, cv::Size(), 5.0);
  cv::Mat t = a * 3.0 + b * 8.0;
  cv::Mat out;
  t.convertTo(out, CV_8U, 40, 128);
  return out;
}

// `src` warped by x_dst = A x_src + t (bicubic), the border replicated.
cv::Mat warp(const cv::Mat& src, const cv::Matx23d& M) {
  cv::Mat dst;
  cv::warpAffine(src, dst, M, src.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return dst;
}

// A periodic, band-limited texture (Gaussian spectrum, sigma 1.2 px in the image) and the same
// texture shifted by (sx, sy) exactly (Fourier shift theorem), both 8-bit with one scaling.
std::pair<cv::Mat, cv::Mat> shifted_pair(int w, int h, unsigned seed, cv::Point2d shift) {
  cv::RNG rng(seed);
  cv::Mat spec(h, w, CV_64FC2), spec2(h, w, CV_64FC2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double fx = (x < w / 2 ? x : x - w) / static_cast<double>(w);
      const double fy = (y < h / 2 ? y : y - h) / static_cast<double>(h);
      const double amp = std::exp(-2 * kPi * kPi * 1.2 * 1.2 * (fx * fx + fy * fy)) +
                         4 * std::exp(-2 * kPi * kPi * 5.0 * 5.0 * (fx * fx + fy * fy));
      const double re = rng.gaussian(amp), im = rng.gaussian(amp);
      spec.at<cv::Vec2d>(y, x) = {re, im};
      const double ph = -2 * kPi * (fx * shift.x + fy * shift.y);
      spec2.at<cv::Vec2d>(y, x) = {re * std::cos(ph) - im * std::sin(ph), re * std::sin(ph) + im * std::cos(ph)};
    }
  }
  auto real = [](const cv::Mat& sp) {
    cv::Mat c;
    cv::idft(sp, c, cv::DFT_COMPLEX_OUTPUT);
    std::vector<cv::Mat> parts;
    cv::split(c, parts);
    return parts[0];
  };
  const cv::Mat a = real(spec), b = real(spec2);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  cv::Mat a8, b8;
  a.convertTo(a8, CV_8U, 35 / sd[0], 128 - 35 * mean[0] / sd[0]);
  b.convertTo(b8, CV_8U, 35 / sd[0], 128 - 35 * mean[0] / sd[0]);
  return {a8, b8};
}

TEST(RegisterImages, RecoversExactSubPixelShiftsToThreeHundredthsOfAPixel) {
  // Exactly shifted band-limited images (a resampled shift, e.g. bicubic warpAffine, is itself
  // off by up to 0.05 px depending on the fraction), so all error is the registration's.
  // Lucas-Kanade interpolates bilinearly, which biases a corner's sub-pixel position by a
  // fraction-dependent ~0.01 px that does not average out over corners with the same shift;
  // 8-bit rounding noise does average out over ~500 corners. The bound, 0.03 px, is that bias
  // with room; it is 1/30 of the 1 px per link the calibration's bound allows.
  for (const cv::Point2d shift : {cv::Point2d(0.25, 0), cv::Point2d(-3.7, 1.3), cv::Point2d(12.5, -0.4),
                                  cv::Point2d(27.3, 0.1), cv::Point2d(-0.05, -0.05)}) {
    const auto [key, img] = shifted_pair(640, 360, 7, shift);
    // A prediction 2 px off, as the flight's constant-velocity prediction can be.
    const cv::Matx23d guess(1, 0, shift.x + 2, 0, 1, shift.y - 1);
    const Registration r = register_images(key, img, guess);
    ASSERT_TRUE(r.ok) << r.message;
    EXPECT_NEAR(r.warp(0, 2), shift.x, 0.03) << shift;
    EXPECT_NEAR(r.warp(1, 2), shift.y, 0.03) << shift;
    if (verbose()) std::printf("shift (%.2f, %.2f): error (%.4f, %.4f) px, %d inliers\n", shift.x, shift.y,
                               r.warp(0, 2) - shift.x, r.warp(1, 2) - shift.y, r.inliers);
    EXPECT_NEAR(r.warp(0, 0), 1.0, 1e-4);
    EXPECT_NEAR(r.warp(1, 0), 0.0, 1e-4);
    EXPECT_GT(r.inliers, 200);
  }
}

TEST(RegisterImages, RecoversRotationAndScaleAboutTheCentre) {
  // The camera's roll and a drift towards the wall: 1.5 deg and 2 % about the image centre.
  const cv::Mat key = texture(640, 360, 11);
  const double th = 1.5 * kPi / 180, s = 1.02;
  const cv::Point2d c(319.5, 179.5), t(8.25, -2.5);
  cv::Matx23d M(s * std::cos(th), -s * std::sin(th), 0, s * std::sin(th), s * std::cos(th), 0);
  M(0, 2) = c.x + t.x - (M(0, 0) * c.x + M(0, 1) * c.y);
  M(1, 2) = c.y + t.y - (M(1, 0) * c.x + M(1, 1) * c.y);
  const Registration r = register_images(key, warp(key, M), cv::Matx23d(1, 0, t.x, 0, 1, t.y));
  ASSERT_TRUE(r.ok) << r.message;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(r.warp(i, j), M(i, j), 2e-4);
  }
  // Where the centre goes: the quantity the calibration uses.
  const double ux = r.warp(0, 0) * c.x + r.warp(0, 1) * c.y + r.warp(0, 2);
  const double uy = r.warp(1, 0) * c.x + r.warp(1, 1) * c.y + r.warp(1, 2);
  EXPECT_NEAR(ux, c.x + t.x, 0.02);
  EXPECT_NEAR(uy, c.y + t.y, 0.02);
}

TEST(RegisterImages, FailsAsDataOnAFeaturelessOrUnrelatedImage) {
  const cv::Mat key = texture(320, 240, 3);
  const cv::Mat flat(240, 320, CV_8U, cv::Scalar(128));
  Registration r = register_images(key, flat, cv::Matx23d(1, 0, 0, 0, 1, 0));
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  r = register_images(flat, key, cv::Matx23d(1, 0, 0, 0, 1, 0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("corners"), std::string::npos) << r.message;
  r = register_images(key, cv::Mat(10, 10, CV_8U, cv::Scalar(0)), cv::Matx23d(1, 0, 0, 0, 1, 0));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("one size"), std::string::npos) << r.message;
  // Shifted by the whole image: nothing overlaps.
  r = register_images(key, key, cv::Matx23d(1, 0, 400, 0, 1, 0));
  EXPECT_FALSE(r.ok);
}

TEST(TilePeriod, MeasuresASyntheticBrickPeriodAlongARotatedDirection) {
  // Bricks of 23.4 x 11.7 px (running bond) with per-brick shades, rotated by 7 deg.
  cv::Mat img(400, 560, CV_8U);
  cv::RNG rng(5);
  const double P = 23.4, H = 11.7, th = 7 * kPi / 180;
  std::vector<double> shade(4096);
  for (auto& x : shade) x = rng.uniform(90.0, 170.0);
  for (int v = 0; v < img.rows; ++v) {
    for (int u = 0; u < img.cols; ++u) {
      const double x = (u - 280) * std::cos(th) + (v - 200) * std::sin(th) + 1000;
      const double y = -(u - 280) * std::sin(th) + (v - 200) * std::cos(th) + 1000;
      const int row = static_cast<int>(std::floor(y / H));
      const double xs = x - (row % 2 ? P / 2 : 0);
      const int col = static_cast<int>(std::floor(xs / P));
      const double fx = xs - col * P, fy = y - row * H;
      const bool joint = fx < 1.2 || fy < 1.2;
      img.at<std::uint8_t>(v, u) =
          joint ? 220 : static_cast<std::uint8_t>(shade[static_cast<std::size_t>((row * 131 + col * 7) & 4095)]);
    }
  }
  cv::GaussianBlur(img, img, cv::Size(), 0.7);
  // 0.5 %: the period is refined over ~10 periods with a parabola each (~0.05 px error).
  EXPECT_NEAR(tile_period_px(img, 7.0), P, 0.005 * P);
  EXPECT_NEAR(tile_period_px(img, 187.0), P, 0.005 * P);  // the opposite direction
  EXPECT_EQ(tile_period_px(cv::Mat(300, 300, CV_8U, cv::Scalar(9)), 0.0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// Bad input

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() / ("flyloc-baseline-" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

WallSequence synthetic_sequence(int w, int h, int n) {
  WallSequence s;
  s.source = "synthetic";
  const cv::Mat key = texture(w, h, 21);
  for (int i = 0; i < n; ++i) {
    const cv::Mat g = warp(key, cv::Matx23d(1, 0, -1.5 * i * i, 0, 1, 0));
    ImageBGR im(w, h);
    cv::Mat dst(h, w, CV_8UC3, im.data.data());
    cv::cvtColor(g, dst, cv::COLOR_GRAY2BGR);
    s.images.push_back(std::move(im));
    s.frames.push_back(i + 1);
  }
  return s;
}

TEST(BaselineInput, RejectsMissingImagesWrongSizesAndBadOptions) {
  const CameraModel cam = CameraModel::paper(320, 240, 300);
  BaselineOptions o = scale_from(5);
  // No images, one image.
  EXPECT_THROW((void)read_wall_sequence({}, "'none/*.png'"), InputError);
  try {
    (void)read_wall_sequence({}, "'none/*.png'");
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "'none/*.png'");
  }
  EXPECT_THROW((void)measure_run(synthetic_sequence(320, 240, 1), cam, o), InputError);
  EXPECT_THROW((void)calibrate_baselines({}, cam, o), InputError);
  // Size mismatch with the camera: names the file.
  TempDir dir;
  const std::string small = (dir.path / "frame_000001.png").string();
  cv::imwrite(small, cv::Mat(100, 100, CV_8UC3, cv::Scalar(1, 2, 3)));
  const std::string big = (dir.path / "frame_000002.png").string();
  cv::imwrite(big, cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)));
  const WallSequence seq = read_wall_sequence({big, small}, "run");
  EXPECT_EQ(seq.frames, (std::vector<int>{1, 2}));  // numbers in the names do not increase: 1, 2
  try {
    (void)measure_run(seq, cam, o);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), small);
    EXPECT_NE(std::string(e.what()).find("100x100"), std::string::npos) << e.what();
  }
  // Unreadable and missing files.
  const std::string junk = (dir.path / "junk.png").string();
  std::FILE* f = std::fopen(junk.c_str(), "w");
  std::fputs("not an image", f);
  std::fclose(f);
  EXPECT_THROW((void)read_wall_sequence({junk}, "run"), InputError);
  EXPECT_THROW((void)read_wall_sequence({(dir.path / "missing.png").string()}, "run"), InputError);
  // Options: no scale at all, a negative distance.
  try {
    (void)measure_run(synthetic_sequence(320, 240, 3), cam, BaselineOptions{});
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "options");
    EXPECT_NE(std::string(e.what()).find("wall_distance_m"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(scale_from(-1).validate().empty());
  // Runs of different lengths.
  try {
    (void)calibrate_baselines({synthetic_sequence(320, 240, 3), synthetic_sequence(320, 240, 4)}, cam, o);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("same number of images"), std::string::npos) << e.what();
  }
}

TEST(BaselineInput, ARegistrationFailureIsReportedByFrame) {
  const CameraModel cam = CameraModel::paper(320, 240, 300);
  const BaselineOptions o = scale_from(5);
  // The second image featureless: the run cannot start; the message names its file.
  WallSequence s = synthetic_sequence(320, 240, 4);
  s.paths = {"a1.png", "a2.png", "a3.png", "a4.png"};
  std::fill(s.images[1].data.begin(), s.images[1].data.end(), std::uint8_t{128});
  try {
    (void)measure_run(s, cam, o);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "a2.png");
    EXPECT_NE(std::string(e.what()).find("registration"), std::string::npos) << e.what();
  }
  // A later image featureless: that frame is marked failed, the others measured.
  s = synthetic_sequence(320, 240, 5);
  std::fill(s.images[3].data.begin(), s.images[3].data.end(), std::uint8_t{128});
  const BaselineRun run = measure_run(s, cam, o);
  EXPECT_EQ(run.failed_frames, std::vector<int>{4});
  EXPECT_FALSE(run.frames[3].ok);
  EXPECT_TRUE(std::isnan(run.frames[3].displacement_m));
  EXPECT_TRUE(run.frames[4].ok) << run.frames[4].message;
  // The image shifts by 1.5 i^2 px: the camera moved 1.5 i^2 * D / f along the flight line.
  EXPECT_NEAR(run.frames[4].displacement_m, 1.5 * 16 * 5.0 / 300, 0.02 * 5.0 / 300);
  // Failing in every run: InputError naming the image.
  try {
    (void)calibrate_baselines({s, s}, cam, o);
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("every run"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Rendered wall flights

constexpr double kWallDistanceM = 5.0;
constexpr int kWidth = 640, kHeight = 360;
// The paper's 1280x720 camera (R = 516.49 px) at half the resolution: the same field of view.
constexpr double kFocalPx = 516.49 / 2;

std::string cache_dir() { return (std::filesystem::temp_directory_path() / "flyloc-render-test-cache").string(); }

// The paper's flight (accelerate from hover, tau 2 s, 40 images at 200 ms, 15.5 m) facing a wall,
// no targets; gusts make every run different.
sim::Scenario wall_flight(std::uint64_t wind_seed, double gust_sigma_mps, bool stabilised) {
  sim::Scenario s = sim::paper_scenario({});
  s.camera = CameraModel::paper(kWidth, kHeight, kFocalPx);
  s.targets.clear();
  s.flight.stabilised = stabilised;
  s.flight.wind.gust_sigma_mps = gust_sigma_mps;
  s.flight.wind.seed = wind_seed;
  return s;
}

render::RenderOptions wall_render(std::uint64_t seed) {
  render::RenderOptions o;
  o.seed = seed;  // sensor noise (and the clutter draws: none in front of the wall)
  o.sprite_cache_dir = cache_dir();
  o.wall.enabled = true;
  o.wall.distance_m = kWallDistanceM;
  return o;
}

struct RenderedRun {
  WallSequence sequence;
  std::vector<double> true_m;  // along-track displacement since the first image
  std::vector<double> true_roll_deg;
};

RenderedRun render_run(const sim::Scenario& s, const render::Renderer& renderer) {
  const sim::SimulationOutput out = sim::simulate(s);
  RenderedRun r;
  r.sequence.source = "rendered";
  const Vec3 dir = sim::flight_direction(s.flight);
  const Vec3 c0 = out.true_telemetry.samples.front().T_world_cam.t;
  for (const CameraSample& c : out.true_telemetry.samples) {
    r.sequence.images.push_back(renderer.render(s, out, c.frame).image);
    r.sequence.frames.push_back(c.frame);
    r.true_m.push_back((c.T_world_cam.t - c0).dot(dir));
    r.true_roll_deg.push_back(rad2deg(ypr_from_R_world_cam(c.T_world_cam.R).roll_rad));
  }
  return r;
}

TEST(BaselineCalibration, FiveRenderedRunsOfThePapersFlightWithinTwoPercent) {
  // The criterion: each image's position within 2 % of the distance flown, averaged over
  // 5 runs like the paper. Runs: the paper's flight, the camera banked with the airframe
  // (7.7 deg), 3 grey levels of sensor noise and motion blur, each with its own seed, and gusts
  // of 0.15 m/s (0.5 m of random drift over the flight, along and towards the wall) that make
  // the runs differ like real flights.
  //
  // Why 2 % holds with a wide margin, and the tighter bound checked below: the scale D / f is
  // exact here (the wall distance and the focal length are given), and the similarity model is
  // exact for a camera facing the wall whatever its roll and distance (baseline.hpp). What is
  // left is registration: every link of the keyframe chain is a RANSAC consensus of >= 40
  // corners that all agree with the fitted warp within the 1 px inlier threshold, so the warp at
  // the image centre (inside the corners' hull) is off by less than 1 px per link, and the links
  // add up. Bound per image: (keyframes used so far) x 1 px x D / f = 1.9 cm per link here,
  // against 2 % of 15.5 m = 31 cm.
  const render::Renderer renderer(wall_render(1));
  std::vector<WallSequence> runs;
  std::vector<std::vector<double>> truth, true_roll;
  for (std::uint64_t r = 1; r <= 5; ++r) {
    const render::Renderer run_renderer(wall_render(r));
    RenderedRun rr = render_run(wall_flight(100 + r, 0.15, false), run_renderer);
    runs.push_back(std::move(rr.sequence));
    truth.push_back(std::move(rr.true_m));
    true_roll.push_back(std::move(rr.true_roll_deg));
  }
  const CameraModel cam = CameraModel::paper(kWidth, kHeight, kFocalPx);
  const BaselineCalibration cal = calibrate_baselines(runs, cam, scale_from(kWallDistanceM));
  ASSERT_EQ(cal.runs.size(), 5u);
  const std::size_t n = truth.front().size();
  ASSERT_EQ(cal.baseline_m.size(), n);

  const double px_m = kWallDistanceM / kFocalPx;
  std::vector<double> mean_truth(n, 0.0);
  double worst_avg = 0;
  for (std::size_t r = 0; r < 5; ++r) {
    const BaselineRun& run = cal.runs[r];
    EXPECT_TRUE(run.failed_frames.empty()) << "run " << r + 1;
    const double flown = truth[r].back();
    double worst = 0;
    std::vector<int> key_links(n, 0);
    int links = 0, last_key = run.frames.front().frame;
    for (std::size_t i = 0; i < n; ++i) {
      mean_truth[i] += truth[r][i] / 5;
      if (run.frames[i].keyframe != last_key) {
        ++links;
        last_key = run.frames[i].keyframe;
      }
      key_links[i] = links + 1;
      ASSERT_TRUE(run.frames[i].ok) << "run " << r + 1 << " frame " << i + 1 << ": " << run.frames[i].message;
      const double err = std::abs(run.frames[i].displacement_m - truth[r][i]);
      worst = std::max(worst, err);
      EXPECT_LE(err, key_links[i] * 1.0 * px_m) << "run " << r + 1 << " frame " << run.frames[i].frame;
    }
    // Roll (7.7 deg: the airframe's bank). The first image's comes from the flight line's tilt:
    // with each link's centre within 1 px, the line's end is off by at most (links) px over the
    // flight's length in pixels; each link's rotation is off by at most 1 px over the half
    // width (the corners lie within it). Ignoring the roll would be 7.7 deg off.
    const double flown_px = flown / px_m;
    for (std::size_t i = 0; i < n; ++i) {
      const double bound_deg = rad2deg(key_links.back() / flown_px + key_links[i] / (kWidth / 2.0));
      EXPECT_NEAR(run.frames[i].roll_deg, true_roll[r][i], bound_deg) << "run " << r + 1 << " frame " << i + 1;
    }
    EXPECT_LE(worst, 0.02 * flown) << "run " << r + 1;
    if (verbose()) {
      std::printf("run %zu: flown %.3f m, worst error %.4f m (%.3f %%), %d keyframes, angle %.2f deg, "
                  "cross-track rms %.3f m\n",
                  r + 1, flown, worst, 100 * worst / flown, run.keyframes, run.flight_angle_deg,
                  run.cross_track_rms_m);
    }
  }
  for (std::size_t i = 0; i < n; ++i) worst_avg = std::max(worst_avg, std::abs(cal.mean_m[i] - mean_truth[i]));
  EXPECT_LE(worst_avg, 0.02 * mean_truth.back());
  // The written baselines: non-decreasing, and read back by io::read_baselines unchanged.
  for (std::size_t i = 1; i < n; ++i) EXPECT_GE(cal.baseline_m[i], cal.baseline_m[i - 1]);
  const Telemetry t = cal.telemetry(sim::Side::kLeft);
  ASSERT_EQ(t.samples.size(), n);
  EXPECT_NEAR(t.samples.back().T_world_cam.t.x(), -cal.baseline_m.back(), 1e-12);
  EXPECT_NEAR(rad2deg(ypr_from_R_world_cam(t.samples.back().T_world_cam.R).roll_rad), cal.roll_deg.back(), 1e-9);
  if (verbose()) {
    std::printf("averaged: distance %.3f m (truth %.3f m), worst error %.4f m (%.3f %%), spread at the end %.3f m\n",
                cal.mean_m.back(), mean_truth.back(), worst_avg, 100 * worst_avg / mean_truth.back(),
                cal.spread_m.back());
    std::printf("%s", baseline_report(cal).c_str());
  }
}

TEST(BaselineCalibration, TileSizeGivesTheScaleWithoutTheWallDistance) {
  // Scale from the tile period instead of D: D = f * tile_width / period. The period is
  // measured to ~0.05 px over ~10 periods of 20.7 px, i.e. 0.25 %; 1 % of the distance flown is
  // the bound (plus the 1 px-per-link registration bound of the test above, 0.3 % here).
  const render::Renderer renderer(wall_render(9));
  RenderedRun rr = render_run(wall_flight(1, 0.0, true), renderer);
  const CameraModel cam = CameraModel::paper(kWidth, kHeight, kFocalPx);
  const BaselineRun run = measure_run(rr.sequence, cam, scale_from(0, 0.40));
  if (verbose())
    std::printf("tiles: period %.3f px (true %.3f), D %.4f m\n", run.tile_period_px,
                kFocalPx * 0.40 / kWallDistanceM, run.wall_distance_m);
  EXPECT_NEAR(run.wall_distance_m, kWallDistanceM, 0.01 * kWallDistanceM);
  EXPECT_NEAR(run.tile_period_px, kFocalPx * 0.40 / kWallDistanceM, 0.01 * kFocalPx * 0.40 / kWallDistanceM);
  const double flown = rr.true_m.back();
  for (std::size_t i = 0; i < rr.true_m.size(); ++i)
    EXPECT_NEAR(run.frames[i].displacement_m, rr.true_m[i], 0.013 * flown) << "frame " << i + 1;
  // Level camera flying left: the wall's image moves right, the later centres lie to the left
  // of the first image's: the flight line points along -u.
  EXPECT_NEAR(std::abs(run.flight_angle_deg), 180.0, 0.5);
  // With both given, D is used and the tiles are the check.
  const BaselineRun both = measure_run(rr.sequence, cam, scale_from(5.0, 0.40));
  EXPECT_EQ(both.wall_distance_m, 5.0);
  EXPECT_NEAR(both.tile_distance_m, 5.0, 0.05);
}

TEST(BaselineCalibration, LocalizeWithCalibratedBaselinesMatchesTruePoses) {
  // The paper's use: calibrate once (5 runs), then fly the same pattern at a target and use the
  // calibrated baselines instead of telemetry. Here: 5 calm wall runs of the paper's flight, the
  // camera banked with the airframe (baselines.csv carries the measured roll), then the paper's
  // 45 deg target at measurement level (3 px) on the same flight, localized by mle with (a) the
  // true poses and (b) io::read_baselines of the written file.
  //
  // Bound, first order: the target's depth comes from the non-affine part of the camera's path
  // (a constant offset moves the whole solution rigidly, and a drift linear in time is absorbed
  // by the target's velocity: the paper's depth ambiguity). An error delta_n in the baselines
  // is at most max|delta| / A of that part, with A the largest deviation of the true path from
  // its best straight-line-in-time fit, and the position moves by at most that fraction of the
  // range: |dp| <= range * max|delta| / A. The test measures max|delta| and A from the truth and
  // checks |dp| against it (factor 2 for the linearisation), and against the estimate's own 1
  // sigma (sqrt of the trace of its horizontal covariance, which the statistical tests hold to
  // the CRLB): "as well as with true poses" means the difference is a fraction of that noise.
  std::vector<WallSequence> runs;
  std::vector<double> truth, true_roll;
  for (std::uint64_t r = 1; r <= 5; ++r) {
    const render::Renderer renderer(wall_render(20 + r));
    RenderedRun rr = render_run(wall_flight(1, 0.0, false), renderer);
    runs.push_back(std::move(rr.sequence));
    truth = rr.true_m;
    true_roll = rr.true_roll_deg;
  }
  const CameraModel wall_cam = CameraModel::paper(kWidth, kHeight, kFocalPx);
  const BaselineCalibration cal = calibrate_baselines(runs, wall_cam, scale_from(kWallDistanceM));
  const std::string path =
      (std::filesystem::temp_directory_path() / ("flyloc-baselines-" + std::to_string(::getpid()) + ".csv")).string();
  io::write_baselines(path, cal.telemetry(sim::Side::kLeft));
  const Telemetry from_file = io::read_baselines(path, sim::Side::kLeft);
  std::filesystem::remove(path);

  // Calibration error and the path's acceleration content A.
  const std::size_t n = truth.size();
  double max_delta = 0, max_roll_err = 0;
  for (std::size_t i = 0; i < n; ++i) {
    max_delta = std::max(max_delta, std::abs(cal.baseline_m[i] - truth[i]));
    max_roll_err = std::max(max_roll_err, deg2rad(std::abs(cal.roll_deg[i] - true_roll[i])));
  }
  double st = 0, stt = 0, sb = 0, stb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i);
    st += t;
    stt += t * t;
    sb += truth[i];
    stb += t * truth[i];
  }
  const auto nd = static_cast<double>(n);
  const double slope = (nd * stb - st * sb) / (nd * stt - st * st), icpt = (sb - slope * st) / nd;
  double A = 0;
  for (std::size_t i = 0; i < n; ++i)
    A = std::max(A, std::abs(truth[i] - (icpt + slope * static_cast<double>(i))));

  sim::Scenario target = sim::paper_scenario({.direction_deg = 45});
  const sim::SimulationOutput out = sim::simulate(target);
  LocalizeOptions lo;
  lo.method = Method::kMle;
  lo.pixel_sigma = target.measurement.pixel_sigma;
  const LocalizeResult with_truth = localize({target.camera, out.true_telemetry, out.detections}, lo);
  const LocalizeResult with_baselines = localize({target.camera, from_file, out.detections}, lo);
  ASSERT_EQ(with_truth.targets.size(), 1u);
  ASSERT_EQ(with_baselines.targets.size(), 1u);
  const Estimate& a = with_truth.targets[0].estimate;
  const Estimate& b = with_baselines.targets[0].estimate;
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  // Same reference frame? Both report the state at the last frame used.
  ASSERT_EQ(a.state.time_s, b.state.time_s);
  // The baselines' world is the true one shifted down by the start height (camera at z = 0).
  const Vec3 start = out.true_telemetry.samples.front().T_world_cam.t;
  const Vec2 pa = a.state.position.head<2>() - start.head<2>(), pb = b.state.position.head<2>();
  const double dp = (pa - pb).norm();
  const double sigma = std::sqrt(a.state.covariance.topLeftCorner<2, 2>().trace());
  // A roll error turns each bearing about its optical axis, by at most the roll error: at the
  // range that moves the solution by at most range * max|roll error| (first order).
  const double bound = 2 * a.range_m * (max_delta / A + max_roll_err);
  if (verbose()) {
    std::printf("calibration: max |delta| %.4f m, A %.3f m, max roll error %.4f deg; range %.2f m; |dp| %.4f m; "
                "bound %.4f m; 1 sigma %.3f m\n",
                max_delta, A, rad2deg(max_roll_err), a.range_m, dp, bound, sigma);
  }
  EXPECT_LE(dp, bound);
  EXPECT_LE(dp, 0.25 * sigma);
  // And both close to the truth, by the estimate's own uncertainty.
  const TruthRow* tr = nullptr;
  for (const TruthRow& row : out.truth) {
    if (row.frame == a.state.frame) tr = &row;
  }
  ASSERT_NE(tr, nullptr);
  EXPECT_LE((a.state.position.head<2>() - tr->p_world.head<2>()).norm(), 3 * sigma);
  EXPECT_LE((pb + start.head<2>() - tr->p_world.head<2>()).norm(), 3 * sigma);
}

}  // namespace
}  // namespace flyloc::calibration
