// Baseline calibration, the paper's Procedure 1 (docs/calibration.md, "Baseline calibration").
#include "flyloc/calibration/baseline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <optional>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"

namespace flyloc::calibration {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

cv::Matx33d to33(const cv::Matx23d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), 0, 0, 1};
}
cv::Matx23d to23(const cv::Matx33d& m) {
  return {m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2)};
}
cv::Point2d apply(const cv::Matx33d& m, cv::Point2d p) {
  return {m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)};
}

/// The frame number of a file: its name's last run of digits, if any.
std::optional<int> number_in_name(const std::string& path) {
  const std::string name = std::filesystem::path(path).stem().string();
  int end = static_cast<int>(name.size()) - 1;
  while (end >= 0 && !std::isdigit(static_cast<unsigned char>(name[static_cast<std::size_t>(end)]))) --end;
  if (end < 0) return std::nullopt;
  int start = end;
  while (start > 0 && std::isdigit(static_cast<unsigned char>(name[static_cast<std::size_t>(start - 1)]))) --start;
  if (end - start >= 9) return std::nullopt;  // would not fit an int
  return std::stoi(name.substr(static_cast<std::size_t>(start), static_cast<std::size_t>(end - start + 1)));
}

/// Grey images with square pixels and no distortion: the camera's pixels when it has neither,
/// else a remap to the pinhole camera [fx 0 cx; 0 fx cy].
class Rectifier {
 public:
  explicit Rectifier(const CameraModel& cam) : cam_(cam) {
    if (cam.has_distortion() || cam.fx() != cam.fy()) {
      const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
      const cv::Matx33d Knew(cam.fx(), 0, cam.cx(), 0, cam.fx(), cam.cy(), 0, 0, 1);
      cv::initUndistortRectifyMap(K, cam.distortion(), cv::noArray(), Knew, cv::Size(cam.width(), cam.height()),
                                  CV_32FC1, map_x_, map_y_);
    }
  }
  [[nodiscard]] cv::Mat grey(const ImageBGR& image) const {
    const cv::Mat bgr(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    if (map_x_.empty()) return g;
    cv::Mat r;
    cv::remap(g, r, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    return r;
  }
  /// Mask of pixels that hold image content after rectification (all when no remap).
  [[nodiscard]] cv::Mat valid_mask() const {
    cv::Mat m(cam_.height(), cam_.width(), CV_8U, cv::Scalar(255));
    if (map_x_.empty()) return m;
    cv::Mat r;
    cv::remap(m, r, map_x_, map_y_, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    cv::erode(r, r, cv::Mat(), cv::Point(-1, -1), 12);
    return r;
  }

 private:
  const CameraModel& cam_;
  cv::Mat map_x_, map_y_;
};

/// Least-squares projection of y onto non-decreasing sequences (pool adjacent violators).
std::vector<double> isotonic(const std::vector<double>& y) {
  struct Block {
    double sum;
    int n;
  };
  std::vector<Block> blocks;
  for (double v : y) {
    blocks.push_back({v, 1});
    while (blocks.size() > 1) {
      const Block& b = blocks.back();
      const Block& a = blocks[blocks.size() - 2];
      if (a.sum / a.n <= b.sum / b.n) break;
      const Block merged{a.sum + b.sum, a.n + b.n};
      blocks.pop_back();
      blocks.back() = merged;
    }
  }
  std::vector<double> out;
  for (const Block& b : blocks) out.insert(out.end(), static_cast<std::size_t>(b.n), b.sum / b.n);
  return out;
}

}  // namespace

std::string RegistrationOptions::validate() const {
  if (max_corners < 10) return "registration.max_corners must be at least 10";
  if (!(corner_quality > 0 && corner_quality < 1)) return "registration.corner_quality must be in (0, 1)";
  if (!(min_corner_distance_px >= 1)) return "registration.min_corner_distance_px must be at least 1";
  if (lk_window_px < 5 || lk_window_px % 2 == 0) return "registration.lk_window_px must be odd and at least 5";
  if (lk_levels < 0 || lk_levels > 8) return "registration.lk_levels must be in 0..8";
  if (!(forward_backward_px > 0)) return "registration.forward_backward_px must be positive";
  if (!(ransac_threshold_px > 0)) return "registration.ransac_threshold_px must be positive";
  if (min_inliers < 3) return "registration.min_inliers must be at least 3";
  return {};
}

std::string BaselineOptions::validate() const {
  auto finite_nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  if (!finite_nonneg(wall_distance_m)) return "wall_distance_m must be finite and >= 0";
  if (!finite_nonneg(tile_width_m)) return "tile_width_m must be finite and >= 0";
  if (wall_distance_m == 0 && tile_width_m == 0)
    return "wall_distance_m or tile_width_m must be given (the metric scale)";
  if (!(std::isfinite(frame_interval_s) && frame_interval_s > 0)) return "frame_interval_s must be positive";
  if (!(keyframe_shift_fraction > 0 && keyframe_shift_fraction < 1))
    return "keyframe_shift_fraction must be in (0, 1)";
  return registration.validate();
}

Registration register_images(const cv::Mat& key, const cv::Mat& image, const cv::Matx23d& predicted,
                             const RegistrationOptions& o, const cv::Mat& key_mask) {
  Registration r;
  if (key.empty() || image.empty() || key.size() != image.size() || key.type() != CV_8U || image.type() != CV_8U) {
    r.message = "images must be 8-bit grey and of one size";
    return r;
  }
  std::vector<cv::Point2f> corners;
  const bool masked = !key_mask.empty() && key_mask.size() == key.size() && key_mask.type() == CV_8U;
  cv::goodFeaturesToTrack(key, corners, o.max_corners, o.corner_quality, o.min_corner_distance_px,
                          masked ? key_mask : cv::noArray());
  // Only corners predicted to land inside the image, away from its border.
  const double margin = o.lk_window_px;
  const cv::Matx33d P = to33(predicted);
  std::vector<cv::Point2f> src, guess;
  for (const auto& c : corners) {
    const cv::Point2d q = apply(P, c);
    if (q.x < margin || q.y < margin || q.x > image.cols - 1 - margin || q.y > image.rows - 1 - margin) continue;
    if (masked && !key_mask.at<std::uint8_t>(cvRound(q.y), cvRound(q.x))) continue;
    src.push_back(c);
    guess.emplace_back(static_cast<float>(q.x), static_cast<float>(q.y));
  }
  if (static_cast<int>(src.size()) < o.min_inliers) {
    r.message = fmt::format("only {} corners of the keyframe fall inside the image (need {})", src.size(),
                            o.min_inliers);
    return r;
  }
  const cv::Size win(o.lk_window_px, o.lk_window_px);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 0.005);
  std::vector<cv::Point2f> fwd = guess, back = src;
  std::vector<std::uint8_t> st1, st2;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(key, image, src, fwd, st1, err, win, o.lk_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(image, key, fwd, back, st2, err, win, o.lk_levels, crit, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> a, b;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (!st1[i] || !st2[i]) continue;
    if (cv::norm(back[i] - src[i]) > o.forward_backward_px) continue;
    a.push_back(src[i]);
    b.push_back(fwd[i]);
  }
  r.tracked = static_cast<int>(a.size());
  if (r.tracked < o.min_inliers) {
    r.message = fmt::format("only {} corners tracked consistently forward and backward (need {})", r.tracked,
                            o.min_inliers);
    return r;
  }
  std::vector<std::uint8_t> inl;
  const cv::Mat M = cv::estimateAffinePartial2D(a, b, inl, cv::RANSAC, o.ransac_threshold_px, 4000, 0.999, 20);
  if (M.empty()) {
    r.message = "no similarity fits the tracked corners";
    return r;
  }
  cv::Matx23d W;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) W(i, j) = M.at<double>(i, j);
  double ss = 0;
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!inl[i]) continue;
    const cv::Point2d q = apply(to33(W), a[i]);
    ss += (q.x - b[i].x) * (q.x - b[i].x) + (q.y - b[i].y) * (q.y - b[i].y);
    ++n;
  }
  r.inliers = n;
  r.rms_px = n > 0 ? std::sqrt(ss / n) : 0.0;
  r.warp = W;
  if (n < o.min_inliers) {
    r.message = fmt::format("only {} of {} tracked corners agree on one motion (need {})", n, r.tracked,
                            o.min_inliers);
    return r;
  }
  r.ok = true;
  return r;
}

double tile_period_px(const cv::Mat& grey, double angle_deg, double min_period_px) {
  if (grey.empty() || grey.type() != CV_8U) return 0;
  // Central crop, square, a power of two-ish size for the DFT.
  const int side = cv::getOptimalDFTSize(std::min(grey.cols, grey.rows) * 3 / 4);
  if (side < 32) return 0;
  const cv::Rect roi((grey.cols - side) / 2, (grey.rows - side) / 2, side, side);
  // The derivative along the direction: the joints across it give sharp responses at every
  // tile boundary, while the tiles' shades (smooth over a tile) and the joints along it give
  // none, so the autocorrelation is not swamped by a slowly decaying envelope.
  const double th = angle_deg * kPi / 180.0;
  const double dx = std::cos(th), dy = std::sin(th);
  cv::Mat gx, gy;
  cv::Scharr(grey, gx, CV_64F, 1, 0);
  cv::Scharr(grey, gy, CV_64F, 0, 1);
  cv::Mat f = gx(roi) * dx + gy(roi) * dy;
  f -= cv::mean(f)[0];
  cv::Mat w;
  cv::createHanningWindow(w, f.size(), CV_64F);
  // Autocorrelation of the windowed image, divided by the window's own autocorrelation (the
  // envelope that would otherwise pull the peaks towards small lags). Zero-padded: no wrap.
  auto autocorr = [](const cv::Mat& x) {
    cv::Mat padded;
    cv::copyMakeBorder(x, padded, 0, x.rows, 0, x.cols, cv::BORDER_CONSTANT, 0);
    cv::Mat F;
    cv::dft(padded, F, cv::DFT_COMPLEX_OUTPUT);
    cv::Mat P;
    cv::mulSpectrums(F, F, P, 0, true);
    cv::Mat a;
    cv::idft(P, a, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    return a;
  };
  const cv::Mat A = autocorr(f.mul(w)), E = autocorr(w);
  const int N = A.rows;  // 2 * side
  const double c0 = A.at<double>(0, 0) / E.at<double>(0, 0);
  if (!(c0 > 0)) return 0;
  // Normalised autocorrelation at lag r along the direction (bilinear, lags wrap in the DFT).
  auto at = [&](double r) {
    const double x = r * dx, y = r * dy;
    const double fx = std::floor(x), fy = std::floor(y);
    double s = 0;
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i) {
        const double wgt = (i ? x - fx : 1 - (x - fx)) * (j ? y - fy : 1 - (y - fy));
        const int xi = ((static_cast<int>(fx) + i) % N + N) % N, yi = ((static_cast<int>(fy) + j) % N + N) % N;
        s += wgt * A.at<double>(yi, xi) / std::max(E.at<double>(yi, xi), 1e-9 * E.at<double>(0, 0));
      }
    }
    return s / c0;
  };
  const double r_max = side / 2.0;
  constexpr double kStep = 0.25;
  // Past the central lobe (the first local minimum), the local maxima of the profile; the
  // period is the first one that rises at least 70 % as far above that minimum as the highest
  // (small wiggles of the profile are not periods; multiples of the period are as high as it).
  std::vector<std::pair<double, double>> peaks;  // (lag, value)
  double first_min = std::numeric_limits<double>::quiet_NaN();
  for (double r = min_period_px; r + kStep < r_max; r += kStep) {
    const double a0 = at(r - kStep), a1 = at(r), a2 = at(r + kStep);
    if (std::isnan(first_min)) {
      if (a1 <= a0 && a1 <= a2) first_min = a1;
      continue;
    }
    if (a1 >= a0 && a1 > a2) peaks.emplace_back(r, a1);
  }
  if (peaks.empty()) return 0;
  double top_value = -1e300;
  for (const auto& p : peaks) top_value = std::max(top_value, p.second);
  // A flat or noisy profile has no period: the highest peak must stand clear of the minimum.
  if (!(top_value - first_min > 0.1)) return 0;
  double best = 0;
  for (const auto& p : peaks) {
    if (p.second - first_min >= 0.7 * (top_value - first_min)) {
      best = p.first;
      break;
    }
  }
  if (best == 0) return 0;
  // Refine: the peak near every multiple k * best that fits, sub-sample by a parabola; the
  // period is the least-squares slope through the origin.
  double skk = 0, skp = 0;
  for (int k = 1; k * best + best / 2 < r_max; ++k) {
    double rk = k * best;
    // Climb to the local maximum within a quarter period.
    double top = rk, v_top = at(rk);
    for (double r = rk - best / 4; r <= rk + best / 4; r += kStep) {
      if (const double v = at(r); v > v_top) {
        v_top = v;
        top = r;
      }
    }
    const double h = 0.5, am = at(top - h), a0 = at(top), ap = at(top + h);
    const double den = am - 2 * a0 + ap;
    rk = top + (den < 0 ? 0.5 * h * (am - ap) / den : 0.0);
    skk += static_cast<double>(k) * k;
    skp += k * rk;
  }
  return skk > 0 ? skp / skk : 0.0;
}

WallSequence read_wall_sequence(const std::vector<std::string>& paths, const std::string& source) {
  if (paths.empty()) throw InputError(source, 0, "", "no images");
  WallSequence s;
  s.source = source;
  s.paths = paths;
  std::vector<std::optional<int>> numbers;
  for (const auto& p : paths) {
    if (!std::filesystem::is_regular_file(p)) throw InputError(p, 0, "", "cannot read image: no such file");
    const cv::Mat img = cv::imread(p, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError(p, 0, "", "cannot read image: not an image OpenCV reads");
    ImageBGR out(img.cols, img.rows);
    cv::Mat dst(img.rows, img.cols, CV_8UC3, out.data.data());
    img.copyTo(dst);
    s.images.push_back(std::move(out));
    numbers.push_back(number_in_name(p));
  }
  bool use_names = true;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (!numbers[i] || (i > 0 && *numbers[i] <= *numbers[i - 1])) use_names = false;
  }
  for (std::size_t i = 0; i < numbers.size(); ++i)
    s.frames.push_back(use_names ? *numbers[i] : static_cast<int>(i) + 1);
  return s;
}

BaselineRun measure_run(const WallSequence& seq, const CameraModel& camera, const BaselineOptions& options) {
  if (const auto bad = options.validate(); !bad.empty()) throw InputError("", 0, "options", bad);
  if (const auto bad = camera.validate(); !bad.empty()) throw InputError("", 0, "camera", bad);
  const std::size_t n = seq.images.size();
  auto name = [&](std::size_t i) {
    return i < seq.paths.size() ? seq.paths[i] : fmt::format("{} image {}", seq.source, i + 1);
  };
  auto frame_of = [&](std::size_t i) { return i < seq.frames.size() ? seq.frames[i] : static_cast<int>(i) + 1; };
  if (n < 2) throw InputError(seq.source, 0, "", fmt::format("a run needs at least 2 images, got {}", n));
  for (std::size_t i = 0; i < n; ++i) {
    const ImageBGR& im = seq.images[i];
    if (im.width != camera.width() || im.height != camera.height())
      throw InputError(name(i), 0, "",
                       fmt::format("image is {}x{}, the camera file says {}x{}", im.width, im.height,
                                   camera.width(), camera.height()));
  }
  const Rectifier rect(camera);
  const cv::Mat valid = rect.valid_mask();
  const double f = camera.fx();
  const cv::Point2d pp(camera.cx(), camera.cy());
  const double key_shift_px = options.keyframe_shift_fraction * camera.width();

  BaselineRun run;
  run.source = seq.source;
  run.frames.resize(n);
  std::vector<std::optional<cv::Matx33d>> S0(n);  // image 0 -> image i (rectified pixels)
  S0[0] = cv::Matx33d::eye();
  std::size_t key = 0;
  cv::Mat key_grey = rect.grey(seq.images[0]);
  const cv::Mat first_grey = key_grey;
  std::vector<std::size_t> good = {0};
  run.keyframes = 1;
  run.frames[0] = {frame_of(0), true, 0, 0, 0, 0, 0, frame_of(0), 0, 0, {}};
  for (std::size_t i = 1; i < n; ++i) {
    // Prediction in image-0 terms: constant image velocity from the last two good images.
    cv::Matx33d pred = *S0[good.back()];
    if (good.size() >= 2) {
      const std::size_t l1 = good.back(), l2 = good[good.size() - 2];
      const cv::Matx33d step = *S0[l1] * S0[l2]->inv();  // image l2 -> image l1
      cv::Matx33d inc = step;
      const double g = static_cast<double>(i - l1) / static_cast<double>(l1 - l2);
      inc(0, 2) *= g;
      inc(1, 2) *= g;
      pred = inc * pred;
    }
    // A new keyframe (the last good image) when this image's centre leaves the keyframe's area.
    auto centre_shift = [&](const cv::Matx33d& S_key_i) {
      return cv::norm(apply(S_key_i.inv(), pp) - pp);
    };
    if (key != good.back() && centre_shift(pred * S0[key]->inv()) > key_shift_px) {
      key = good.back();
      key_grey = rect.grey(seq.images[key]);
      ++run.keyframes;
    }
    const cv::Mat grey = rect.grey(seq.images[i]);
    const Registration reg =
        register_images(key_grey, grey, to23(pred * S0[key]->inv()), options.registration, valid);
    FrameMeasurement& m = run.frames[i];
    m.frame = frame_of(i);
    m.keyframe = frame_of(key);
    m.inliers = reg.inliers;
    m.rms_px = reg.rms_px;
    if (reg.ok) {
      S0[i] = to33(reg.warp) * *S0[key];
      // Reject a warp whose scale or rotation is implausible (a wrong consensus).
      const double sc = std::sqrt(std::abs(reg.warp(0, 0) * reg.warp(1, 1) - reg.warp(0, 1) * reg.warp(1, 0)));
      if (!(sc > 0.5 && sc < 2.0)) {
        S0[i].reset();
        m.message = fmt::format("implausible scale change {:.3f} against the keyframe", sc);
      }
    } else {
      m.message = reg.message;
    }
    if (S0[i]) {
      m.ok = true;
      const cv::Point2d e = apply(S0[i]->inv(), pp) - pp;
      m.e_x_px = e.x;
      m.e_y_px = e.y;
      good.push_back(i);
    } else {
      run.failed_frames.push_back(m.frame);
      if (i == 1)
        throw InputError(name(1), 0, "",
                         fmt::format("registration against the first image failed: {} (is the wall in view, "
                                     "and the images in flight order?)",
                                     m.message));
    }
    if (options.progress) options.progress(static_cast<int>(i + 1), static_cast<int>(n));
  }

  // Flight line: principal direction of the image displacements (through the first image's).
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& m : run.frames) {
    if (!m.ok) continue;
    sxx += m.e_x_px * m.e_x_px;
    sxy += m.e_x_px * m.e_y_px;
    syy += m.e_y_px * m.e_y_px;
  }
  const double ang = 0.5 * std::atan2(2 * sxy, sxx - syy);
  cv::Point2d u(std::cos(ang), std::sin(ang));
  for (auto it = run.frames.rbegin(); it != run.frames.rend(); ++it) {
    if (it->ok && (it->e_x_px != 0 || it->e_y_px != 0)) {
      if (u.x * it->e_x_px + u.y * it->e_y_px < 0) u = -u;
      break;
    }
  }
  run.flight_angle_deg = std::atan2(u.y, u.x) * 180.0 / kPi;

  // Metric scale D / f.
  if (options.tile_width_m > 0) {
    run.tile_period_px = tile_period_px(first_grey, run.flight_angle_deg);
    if (run.tile_period_px > 0) run.tile_distance_m = f * options.tile_width_m / run.tile_period_px;
  }
  if (options.wall_distance_m > 0) {
    run.wall_distance_m = options.wall_distance_m;
  } else {
    if (run.tile_distance_m <= 0)
      throw InputError(name(0), 0, "tile_width_m",
                       "no tile period shows in the first image along the flight line; give the wall distance");
    run.wall_distance_m = run.tile_distance_m;
  }
  // Roll. The drone flies level, so the flight line is the image of the horizontal flight
  // direction: a camera rolled by phi (x axis turned down) sees it at -phi (mod 180 deg) in the
  // first image. A similarity image 0 -> image i turns directions by phi_0 - phi_i.
  const double line_deg = run.flight_angle_deg - 180.0 * std::round(run.flight_angle_deg / 180.0);
  const double roll0_deg = -line_deg;
  for (std::size_t i = 0; i < n; ++i) {
    if (!S0[i]) continue;
    const cv::Matx33d& S = *S0[i];
    run.frames[i].roll_deg = roll0_deg - std::atan2(S(1, 0), S(0, 0)) * 180.0 / kPi;
  }

  const double scale = run.wall_distance_m / f;
  double ss = 0;
  int count = 0;
  for (auto& m : run.frames) {
    if (!m.ok) {
      m.displacement_m = kNaN;
      m.cross_track_m = kNaN;
      continue;
    }
    m.displacement_m = scale * (u.x * m.e_x_px + u.y * m.e_y_px);
    m.cross_track_m = scale * (-u.y * m.e_x_px + u.x * m.e_y_px);
    ss += m.cross_track_m * m.cross_track_m;
    ++count;
  }
  run.cross_track_rms_m = count > 0 ? std::sqrt(ss / count) : 0.0;
  return run;
}

BaselineCalibration calibrate_baselines(const std::vector<WallSequence>& runs, const CameraModel& camera,
                                        const BaselineOptions& options) {
  if (const auto bad = options.validate(); !bad.empty()) throw InputError("", 0, "options", bad);
  if (runs.empty()) throw InputError("", 0, "images", "no image sequence given");
  const std::size_t n = runs.front().images.size();
  for (const auto& r : runs) {
    if (r.images.size() != n)
      throw InputError(r.source, 0, "",
                       fmt::format("{} images, the first run ({}) has {}: runs of one flight pattern must have "
                                   "the same number of images",
                                   r.images.size(), runs.front().source, n));
  }
  int total = 0;
  for (const auto& r : runs) total += static_cast<int>(r.images.size());
  BaselineCalibration cal;
  int done = 0;
  for (const auto& seq : runs) {
    BaselineOptions o = options;
    if (options.progress) {
      o.progress = [&, base = done](int k, int) { options.progress(base + k, total); };
    }
    cal.runs.push_back(measure_run(seq, camera, o));
    done += static_cast<int>(seq.images.size());
  }
  std::vector<double> mean(n);
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0, s2 = 0, roll = 0;
    int k = 0;
    for (const auto& r : cal.runs) {
      if (!r.frames[i].ok) continue;
      s += r.frames[i].displacement_m;
      s2 += r.frames[i].displacement_m * r.frames[i].displacement_m;
      roll += r.frames[i].roll_deg;
      ++k;
    }
    if (k == 0) {
      const auto& seq = runs.front();
      const std::string file = i < seq.paths.size() ? seq.paths[i] : seq.source;
      throw InputError(file, 0, "",
                       fmt::format("image {} of the sequence failed registration in every run ({})", i + 1,
                                   cal.runs.front().frames[i].message));
    }
    mean[i] = s / k;
    cal.frames.push_back(cal.runs.front().frames[i].frame);
    cal.time_s.push_back(static_cast<double>(i) * options.frame_interval_s);
    cal.mean_m.push_back(mean[i]);
    cal.spread_m.push_back(k > 1 ? std::sqrt(std::max(0.0, (s2 - s * s / k) / (k - 1))) : 0.0);
    cal.runs_used.push_back(k);
    cal.roll_deg.push_back(roll / k);
  }
  cal.baseline_m = isotonic(mean);
  cal.baseline_m.front() = std::max(cal.baseline_m.front(), 0.0);
  for (std::size_t i = 1; i < n; ++i) cal.baseline_m[i] = std::max(cal.baseline_m[i], cal.baseline_m[i - 1]);
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs(cal.baseline_m[i] - mean[i]) > 1e-12) ++cal.monotone_adjusted;
  }
  return cal;
}

Telemetry BaselineCalibration::telemetry(sim::Side direction) const {
  const double sign = direction == sim::Side::kLeft ? -1.0 : 1.0;
  Telemetry t;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const double roll = i < roll_deg.size() ? deg2rad(roll_deg[i]) : 0.0;
    t.samples.push_back(CameraSample{frames[i], time_s[i],
                                     Pose3{R_world_cam_from_ypr(0, 0, roll), Vec3(sign * baseline_m[i], 0, 0)}});
  }
  return t;
}

std::string baseline_report(const BaselineCalibration& cal) {
  std::string s;
  for (std::size_t r = 0; r < cal.runs.size(); ++r) {
    const BaselineRun& run = cal.runs[r];
    s += fmt::format("run {} ({}): D = {:.3f} m{}, flight line at {:.2f} deg in the first image, {} keyframes, "
                     "cross-track rms {:.3f} m, distance {:.3f} m",
                     r + 1, run.source, run.wall_distance_m,
                     run.tile_distance_m > 0 ? fmt::format(" (tiles: {:.3f} m, period {:.2f} px)",
                                                           run.tile_distance_m, run.tile_period_px)
                                             : std::string(),
                     run.flight_angle_deg, run.keyframes, run.cross_track_rms_m,
                     run.frames.back().ok ? run.frames.back().displacement_m : kNaN);
    if (run.failed_frames.empty()) {
      s += ", all images registered\n";
    } else {
      s += fmt::format(", {} failed:", run.failed_frames.size());
      for (const auto& m : run.frames) {
        if (!m.ok) s += fmt::format(" frame {} ({})", m.frame, m.message);
      }
      s += "\n";
    }
  }
  s += "frame   time_s  baseline_m    mean_m  spread_m  roll_deg  runs";
  for (std::size_t r = 0; r < cal.runs.size(); ++r) s += fmt::format("   run{:<3}", r + 1);
  s += "\n";
  for (std::size_t i = 0; i < cal.frames.size(); ++i) {
    s += fmt::format("{:5} {:8.3f} {:11.4f} {:9.4f} {:9.4f} {:9.3f} {:5}", cal.frames[i], cal.time_s[i],
                     cal.baseline_m[i], cal.mean_m[i], cal.spread_m[i], cal.roll_deg[i], cal.runs_used[i]);
    for (const auto& run : cal.runs) {
      s += run.frames[i].ok ? fmt::format(" {:8.4f}", run.frames[i].displacement_m) : std::string("   failed");
    }
    s += "\n";
  }
  if (cal.monotone_adjusted > 0)
    s += fmt::format("{} mean values adjusted to make the cumulative distance non-decreasing\n",
                     cal.monotone_adjusted);
  return s;
}

}  // namespace flyloc::calibration
