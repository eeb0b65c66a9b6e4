// flyloc calibrate: camera intrinsics from chessboard images, the paper's
// constant R from one measurement, or the paper's baselines from flights along a
// tiled wall (docs/calibration.md). Thin: parse, call flyloc::calibration,
// write, print.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <opencv2/core/utility.hpp>
#include <regex>

#include "common.hpp"
#include "flyloc/calibration/baseline.hpp"
#include "flyloc/calibration/calibration.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/io/frames.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/telemetry.hpp"

namespace flyloc::cli {
namespace {

struct CameraArgs {
  std::vector<std::string> images;
  std::string board, out;
  double square_m = 0.0;
  bool fix_aspect = false, zero_tangent = false;
};

struct BaselineArgs {
  std::vector<std::string> images;  // one glob per run
  std::string camera, out;
  double wall_distance_m = 0.0, tile_m = 0.0;
  std::optional<double> fps, frame_interval_s;
  bool quiet = false;
};

struct RatioArgs {
  double depth_m = 0.0, offset_m = 0.0, offset_px = 0.0;
  int width = 0, height = 0;
  std::string out;
};

/// "9x6" -> (9, 6) inner corners.
cv::Size parse_board(const std::string& text) {
  static const std::regex re(R"(\s*(\d+)\s*[xX]\s*(\d+)\s*)");
  std::smatch m;
  if (!std::regex_match(text, m, re))
    throw InputError("--board", 0, "",
                     fmt::format("expected COLSxROWS inner corners, e.g. 9x6, got '{}'", text));
  const int cols = std::stoi(m[1].str()), rows = std::stoi(m[2].str());
  if (cols < 2 || rows < 2 || cols > 1000 || rows > 1000)
    throw InputError("--board", 0, "",
                     fmt::format("inner corners must be 2..1000 each, got '{}'", text));
  return {cols, rows};
}

/// Each --images value is a POSIX glob or a file (io::glob_files); the names of each are sorted.
std::vector<std::string> expand_images(const std::vector<std::string>& patterns) {
  std::vector<std::string> paths;
  for (const auto& pattern : patterns) {
    const auto found = io::glob_files(pattern, "--images");
    paths.insert(paths.end(), found.begin(), found.end());
  }
  return paths;
}

void run_camera(const CameraArgs& a) {
  check_output_files({{"--out", a.out}});
  const cv::Size board = parse_board(a.board);
  if (!(a.square_m > 0.0) || !std::isfinite(a.square_m)) {
    throw InputError("--square-m", 0, "", "must be a positive number");
  }
  const auto paths = expand_images(a.images);
  const calibration::CalibrationResult r = calibration::calibrate_camera(
      paths, board, a.square_m,
      {.fix_aspect_ratio = a.fix_aspect, .zero_tangent_dist = a.zero_tangent});
  io::OutputTransaction files;
  files.add(a.out, calibration::calibration_to_yaml(r));
  files.commit();
  const auto& c = r.camera;
  std::printf("RMS reprojection error: %.4f px (%zu views used, %zu rejected)\n", r.rms_px,
              r.used_views.size(), r.rejected_views.size());
  std::printf("fx %.3f  fy %.3f  cx %.3f  cy %.3f  (%dx%d)\n", c.fx(), c.fy(), c.cx(), c.cy(),
              c.width(), c.height());
  const auto& d = c.distortion();
  std::printf("k1 %.6f  k2 %.6f  p1 %.6f  p2 %.6f  k3 %.6f\n", d[0], d[1], d[2], d[3], d[4]);
  for (std::size_t i = 0; i < r.used_views.size(); ++i)
    std::printf("  used      %s  %.4f px\n", r.used_views[i].c_str(), r.per_view_rms_px[i]);
  for (const auto& v : r.rejected_views)
    std::printf("  rejected  %s  (%s)\n", v.path.c_str(), v.reason.c_str());
  std::printf("wrote %s\n", a.out.c_str());
}

/// One --images value: a POSIX glob of one run's images, in frame order (io::image_sequence).
std::vector<std::string> expand_run(const std::string& pattern) {
  std::vector<std::string> found;
  for (const auto& f : io::image_sequence(pattern, "--images")) found.push_back(f.path);
  if (found.size() == 1)
    throw InputError("--images", 0, "",
                     fmt::format("'{}' matches one image; a run needs its whole sequence: quote the glob so "
                                 "that each --images is one run, e.g. --images 'run1/frames/*.png'",
                                 pattern));
  return found;
}

void run_baseline(const BaselineArgs& a) {
  check_output_files({{"--out", a.out}});
  if (a.fps && a.frame_interval_s) throw InputError("--fps", 0, "", "give --fps or --frame-interval-s, not both");
  calibration::BaselineOptions o;
  o.wall_distance_m = a.wall_distance_m;
  o.tile_width_m = a.tile_m;
  if (a.fps) {
    if (!(*a.fps > 0) || !std::isfinite(*a.fps)) throw InputError("--fps", 0, "", "must be a positive number");
    o.frame_interval_s = 1.0 / *a.fps;
  }
  if (a.frame_interval_s) o.frame_interval_s = *a.frame_interval_s;
  if (a.wall_distance_m == 0 && a.tile_m == 0)
    throw InputError("--wall-distance-m", 0, "", "the metric scale needs --wall-distance-m or --tile-m");
  check_valid(o.validate(), {{"wall_distance_m", "--wall-distance-m"}, {"tile_width_m", "--tile-m"},
                             {"frame_interval_s", a.fps ? "--fps" : "--frame-interval-s"}},
              "calibrate baseline");
  const CameraModel camera = io::read_camera_file(a.camera);
  std::vector<calibration::WallSequence> runs;
  for (const auto& pattern : a.images) runs.push_back(calibration::read_wall_sequence(expand_run(pattern), pattern));
  Progress progress("calibrate baseline");
  o.progress = [&progress](int done, int total) { progress.update(done, total); };
  const calibration::BaselineCalibration cal = calibration::calibrate_baselines(runs, camera, o);
  io::OutputTransaction files;
  files.add(a.out, io::baselines_to_csv(cal.telemetry()));
  files.commit();
  if (a.quiet) return;
  std::printf("%s", calibration::baseline_report(cal).c_str());
  std::printf("wrote %s (%zu images, %zu runs averaged, %.3f m flown)\n", a.out.c_str(), cal.frames.size(),
              cal.runs.size(), cal.baseline_m.empty() ? 0.0 : cal.baseline_m.back());
}

void run_ratio(const RatioArgs& a, const CLI::App& c) {
  if (a.out.empty()) {
    for (const char* flag : {"--image-width", "--image-height"}) {
      reject_if_given(c, flag, "is the image size of the camera file --out writes");
    }
  }
  check_output_files({{"--out", a.out}});
  double R = 0.0;
  try {
    R = calibration::ratio_from_measurement(a.depth_m, a.offset_m, a.offset_px);
  } catch (const InputError& e) {
    std::string flag = "--" + e.field();
    std::replace(flag.begin(), flag.end(), '_', '-');
    throw InputError(flag, 0, "", "must be a positive number");
  }
  if (!a.out.empty() && a.width <= 0)
    throw InputError("--image-width", 0, "", "a positive width is needed with --out");
  if (!a.out.empty() && a.height <= 0)
    throw InputError("--image-height", 0, "", "a positive height is needed with --out");
  std::printf("R = p * Z / P = %.8g * %.8g / %.8g = %.4f px\n", a.offset_px, a.depth_m, a.offset_m,
              R);
  if (a.out.empty()) return;
  io::OutputTransaction files;
  files.add(a.out, calibration::paper_camera_to_yaml(a.width, a.height, R));
  files.commit();
  std::printf("wrote %s (image %dx%d, R_px %.4f)\n", a.out.c_str(), a.width, a.height, R);
}

}  // namespace

void add_calibrate(CLI::App& app) {
  auto* cal = app.add_subcommand("calibrate", "Camera intrinsics and baselines (docs/calibration.md)");
  cal->require_subcommand(1);

  auto ca = std::make_shared<CameraArgs>();
  auto* cam = cal->add_subcommand("camera", "OpenCV chessboard calibration of a set of images");
  cam->add_option("--images", ca->images, "image glob(s) or files, e.g. 'calib/*.jpg'")->required();
  cam->add_option("--board", ca->board, "inner corners COLSxROWS, e.g. 9x6")->required();
  cam->add_option("--square-m", ca->square_m, "chessboard square side, m")->required();
  cam->add_option("--out", ca->out, "camera file to write (OpenCV YAML)")->required();
  cam->add_flag("--fix-aspect-ratio", ca->fix_aspect, "estimate one focal length (fx = fy)");
  cam->add_flag("--zero-tangent-dist", ca->zero_tangent, "fix p1 = p2 = 0");
  cam->callback([ca] { run_camera(*ca); });

  auto ra = std::make_shared<RatioArgs>();
  auto* ratio =
      cal->add_subcommand("ratio", "The paper's R = p Z / P from one measurement (§3.2.1)");
  ratio->add_option("--depth-m", ra->depth_m, "depth Z of the measured point, m")->required();
  ratio->add_option("--offset-m", ra->offset_m, "lateral offset P of the point from the axis, m")
      ->required();
  ratio->add_option("--offset-px", ra->offset_px, "its offset p from the image centre, px")
      ->required();
  ratio->add_option("--image-width", ra->width, "image width, px (with --out)");
  ratio->add_option("--image-height", ra->height, "image height, px (with --out)");
  ratio->add_option("--out", ra->out, "paper-model camera file to write (image size, R_px)");
  ratio->callback([ra, ratio] { run_ratio(*ra, *ratio); });

  auto ba = std::make_shared<BaselineArgs>();
  auto* base = cal->add_subcommand(
      "baseline", "The paper's baselines (Procedure 1) from flights along a tiled wall -> baselines.csv");
  base->add_option("--images", ba->images,
                   "one run's images as a quoted glob, e.g. 'run1/frames/*.png'; repeat for each run")
      ->required();
  base->add_option("--camera", ba->camera, "camera file (docs/formats.md)")->required();
  base->add_option("--wall-distance-m", ba->wall_distance_m,
                   "camera (first image) to the wall plane, m: the metric scale");
  base->add_option("--tile-m", ba->tile_m,
                   "tile period along the wall (tile + joint), m: the scale without --wall-distance-m, "
                   "else a check");
  base->add_option("--fps", ba->fps, "images per second (default 5: the paper's 200 ms)");
  base->add_option("--frame-interval-s", ba->frame_interval_s, "time between images, s (instead of --fps)");
  base->add_option("--out", ba->out, "baselines.csv to write")->required();
  base->add_flag("--quiet", ba->quiet, "print nothing");
  base->callback([ba] { run_baseline(*ba); });
}

}  // namespace flyloc::cli
