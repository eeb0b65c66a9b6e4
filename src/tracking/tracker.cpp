#include "flyloc/tracking/tracker.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "flyloc/core/check.hpp"
#include "flyloc/tracking/assignment.hpp"
#include "flyloc/tracking/association.hpp"

namespace flyloc::tracking {

// State x = (cx, cy, s = log h, d cx/dt, d cy/dt, d s/dt), covariance P, both at time_s
// (docs/tracking.md, "Motion model").
namespace detail {
struct TrackState {
  Vec6 x = Vec6::Zero();
  Mat6 P = Mat6::Identity();
  double time_s = 0;
  double aspect = 0.4;  ///< width / height, smoothed
  std::vector<float> appearance;
  int appearance_count = 0;
  int id = 0;  ///< 0 while tentative
  int first_frame = 0, last_hit_frame = 0, hits = 0;
  std::vector<Detection> history;  ///< the associated detections (id filled on output)
};
}  // namespace detail

namespace {

using detail::TrackState;
using Track = TrackState;
using Mat3x6 = Eigen::Matrix<double, 3, 6>;

constexpr double kInf = std::numeric_limits<double>::infinity();

bool valid_box(const Box& b) {
  return std::isfinite(b.left) && std::isfinite(b.top) && std::isfinite(b.width) &&
         std::isfinite(b.height) && b.width > 0 && b.height > 0;
}

Vec3 measurement(const Box& b) {
  const Vec2 c = b.center();
  return {c.x(), c.y(), std::log(b.height)};
}

// Measurement noise of a detection of height h: centre sigma hypot(c0, c1 h), log-height sigma.
Mat3 measurement_noise(const TrackerOptions& o, double h) {
  const double sc = o.center_sigma_px * o.center_sigma_px +
                    (o.center_sigma_per_height * h) * (o.center_sigma_per_height * h);
  return Vec3(sc, sc, o.log_height_sigma * o.log_height_sigma).asDiagonal();
}

// Constant velocity with piecewise-constant white acceleration over dt:
//   F = [I dt I; 0 I],  Q = G A G^T,  G = [dt^2/2 I; dt I],  A = diag(sa^2, sa^2, ss^2).
void propagate(const TrackerOptions& o, double dt, Vec6& x, Mat6& P) {
  if (dt <= 0) return;
  Mat6 F = Mat6::Identity();
  F.topRightCorner<3, 3>() = dt * Mat3::Identity();
  Eigen::Matrix<double, 6, 3> G;
  G.topRows<3>() = 0.5 * dt * dt * Mat3::Identity();
  G.bottomRows<3>() = dt * Mat3::Identity();
  const Vec3 a(o.accel_sigma_px_s2, o.accel_sigma_px_s2, o.log_height_accel_sigma_s2);
  x = F * x;
  P = F * P * F.transpose() + G * a.cwiseAbs2().asDiagonal() * G.transpose();
  P = 0.5 * (P + P.transpose());
}

Box box_of(const Vec6& x, double aspect) {
  const double h = std::exp(x(2)), w = aspect * h;
  return {x(0) - w / 2, x(1) - h / 2, w, h};
}

// Innovation covariance S = H P H^T + R with H = [I 0]; R at the predicted height.
Mat3 innovation_covariance(const TrackerOptions& o, const Vec6& x, const Mat6& P) {
  return P.topLeftCorner<3, 3>() + measurement_noise(o, std::exp(x(2)));
}

Track start_track(const TrackerOptions& o, int frame, double time_s, const Candidate& c) {
  Track t;
  t.x.head<3>() = measurement(c.box);
  t.P.setZero();
  t.P.topLeftCorner<3, 3>() = measurement_noise(o, c.box.height);
  const double sv = o.initial_velocity_sigma_px_s, ss = o.initial_log_height_rate_sigma_s;
  t.P.bottomRightCorner<3, 3>() = Vec3(sv * sv, sv * sv, ss * ss).asDiagonal();
  t.time_s = time_s;
  t.aspect = c.box.width / c.box.height;
  t.first_frame = frame;
  return t;
}

// Kalman update in Joseph form (skipped for a new track's first detection), then aspect, appearance and history.
void associate(const TrackerOptions& o, Track& t, int frame, const Candidate& c,
               bool first) {
  if (!first) {
    const Mat3 R = measurement_noise(o, std::exp(t.x(2)));
    const Mat3 S = t.P.topLeftCorner<3, 3>() + R;
    const Eigen::Matrix<double, 6, 3> K = t.P.leftCols<3>() * S.inverse();
    const Vec3 nu = measurement(c.box) - t.x.head<3>();
    t.x += K * nu;
    Mat3x6 H = Mat3x6::Zero();
    H.leftCols<3>() = Mat3::Identity();
    const Mat6 IKH = Mat6::Identity() - K * H;
    t.P = IKH * t.P * IKH.transpose() + K * R * K.transpose();
    t.P = 0.5 * (t.P + t.P.transpose());
    t.aspect += o.aspect_smoothing * (c.box.width / c.box.height - t.aspect);
  }
  if (!c.appearance.empty()) {
    double sum = 0;
    for (float v : c.appearance) sum += std::max(0.0f, v);
    if (sum > 0) {
      if (t.appearance.empty()) t.appearance.assign(c.appearance.size(), 0.0f);
      FLYLOC_CHECK(t.appearance.size() == c.appearance.size(), "histograms of different sizes");
      ++t.appearance_count;
      const double w = std::max(1.0 / t.appearance_count, o.appearance_rate);
      for (std::size_t i = 0; i < c.appearance.size(); ++i) {
        const double v = std::max(0.0f, c.appearance[i]) / sum;
        t.appearance[i] = static_cast<float>((1 - w) * t.appearance[i] + w * v);
      }
    }
  }
  ++t.hits;
  t.last_hit_frame = frame;
  t.history.push_back({.frame = frame, .id = 0, .box = c.box, .confidence = c.score});
}

// Last frame of a track's confirmation window.
int window_end(const TrackerOptions& o, const Track& t) {
  return t.first_frame + o.confirm_window - 1;
}

// Whether the track may still be associated at frame (it is not past its life).
bool alive_at(const TrackerOptions& o, const Track& t, int frame) {
  if (frame - t.last_hit_frame - 1 > o.max_misses) return false;
  if (t.id != 0) return true;
  const int possible = frame <= window_end(o, t) ? 1 + window_end(o, t) - frame : 0;
  return t.hits + possible >= o.min_hits;
}

}  // namespace

std::string TrackerOptions::validate() const {
  const auto nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  const auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!nonneg(accel_sigma_px_s2)) return "accel_sigma_px_s2 must be finite and >= 0";
  if (!nonneg(log_height_accel_sigma_s2)) return "log_height_accel_sigma_s2 must be finite and >= 0";
  if (!pos(center_sigma_px)) return "center_sigma_px must be positive";
  if (!nonneg(center_sigma_per_height)) return "center_sigma_per_height must be finite and >= 0";
  if (!pos(log_height_sigma)) return "log_height_sigma must be positive";
  if (!pos(initial_velocity_sigma_px_s)) return "initial_velocity_sigma_px_s must be positive";
  if (!pos(initial_log_height_rate_sigma_s)) return "initial_log_height_rate_sigma_s must be positive";
  if (!(aspect_smoothing > 0 && aspect_smoothing <= 1)) return "aspect_smoothing must be in (0, 1]";
  if (!(appearance_rate > 0 && appearance_rate <= 1)) return "appearance_rate must be in (0, 1]";
  if (!(gate_probability > 0 && gate_probability < 1)) return "gate_probability must be in (0, 1)";
  if (!(min_iou >= 0 && min_iou < 1)) return "min_iou must be in [0, 1)";
  if (!(max_appearance_distance > 0 && max_appearance_distance <= 1)) {
    return "max_appearance_distance must be in (0, 1]";
  }
  if (!nonneg(weight_mahalanobis) || !nonneg(weight_iou) || !nonneg(weight_appearance)) {
    return "weight_mahalanobis, weight_iou and weight_appearance must be finite and >= 0";
  }
  if (!(weight_mahalanobis + weight_iou > 0)) {
    return "weight_mahalanobis + weight_iou must be positive";
  }
  if (min_hits < 1) return "min_hits must be at least 1";
  if (confirm_window < min_hits) {
    return fmt::format("confirm_window ({}) must be at least min_hits ({})", confirm_window, min_hits);
  }
  if (max_misses < 0) return "max_misses must be >= 0";
  if (std::isnan(min_start_score)) return "min_start_score must not be NaN";
  return {};
}

Tracker::Tracker(const TrackerOptions& options) : options_(options) {
  const std::string bad = options_.validate();
  FLYLOC_CHECK(bad.empty(), bad.c_str());
  gate_chi2_ = chi2_3dof_quantile(options_.gate_probability);
}

Tracker::~Tracker() = default;
Tracker::Tracker(const Tracker&) = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(const Tracker&) = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

std::vector<int> Tracker::update(int frame, double time_s, std::span<const Candidate> candidates) {
  FLYLOC_CHECK(std::isfinite(time_s), "time_s must be finite");
  FLYLOC_CHECK(!started_ || (frame > last_frame_ && time_s > last_time_s_),
               "frames and times must strictly increase");
  started_ = true;
  last_frame_ = frame;
  last_time_s_ = time_s;
  const TrackerOptions& o = options_;

  // Tracks past their life by now (frames not fed count as missed) go before association.
  std::vector<Track> live;
  live.reserve(live_.size());
  for (Track& t : live_) {
    if (alive_at(o, t, frame)) {
      propagate(o, time_s - t.time_s, t.x, t.P);
      t.time_s = time_s;
      live.push_back(std::move(t));
    } else if (t.id != 0) {
      finished_.push_back(std::move(t));
    }
  }
  live_ = std::move(live);

  const std::size_t n = candidates.size();
  std::vector<int> ids(n, 0);
  std::vector<char> taken(n, 0);
  for (std::size_t j = 0; j < n; ++j) taken[j] = !valid_box(candidates[j].box);
  std::vector<char> hit(live_.size(), 0);

  // Cost of associating track t with candidate j, or +inf outside the gate.
  const auto cost = [&](const Track& t, const Candidate& c) {
    const Mat3 S = innovation_covariance(o, t.x, t.P);
    const Vec3 nu = measurement(c.box) - t.x.head<3>();
    const double d2 = nu.dot(S.ldlt().solve(nu));
    if (!(d2 <= gate_chi2_)) return kInf;
    const double overlap = iou(box_of(t.x, t.aspect), c.box);
    if (o.min_iou > 0 && overlap < o.min_iou) return kInf;
    double sum = o.weight_mahalanobis * d2 / gate_chi2_ + o.weight_iou * (1 - overlap);
    double weights = o.weight_mahalanobis + o.weight_iou;
    if (!t.appearance.empty() && !c.appearance.empty()) {
      const double b = bhattacharyya_distance(t.appearance, c.appearance);
      if (b > o.max_appearance_distance) return kInf;
      sum += o.weight_appearance * b;
      weights += o.weight_appearance;
    }
    return sum / weights;
  };

  // Two stages: confirmed tracks choose first, tentative tracks take what is left, so a new
  // track never takes a detection from an established one (docs/tracking.md, "Association").
  for (const bool confirmed_stage : {true, false}) {
    std::vector<std::size_t> rows, cols;
    for (std::size_t i = 0; i < live_.size(); ++i) {
      if ((live_[i].id != 0) == confirmed_stage) rows.push_back(i);
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (!taken[j]) cols.push_back(j);
    }
    if (rows.empty() || cols.empty()) continue;
    Eigen::MatrixXd c(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t k = 0; k < cols.size(); ++k) {
        c(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
            cost(live_[rows[r]], candidates[cols[k]]);
      }
    }
    const std::vector<int> match = solve_assignment(c);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (match[r] < 0) continue;
      const std::size_t i = rows[r], j = cols[static_cast<std::size_t>(match[r])];
      associate(o, live_[i], frame, candidates[j], false);
      taken[j] = 1;
      hit[i] = 1;
      if (live_[i].id == 0 && live_[i].hits >= o.min_hits) live_[i].id = next_id_++;
      ids[j] = live_[i].id;
    }
  }

  // Missed tracks that can no longer be associated are deleted now.
  std::vector<Track> kept;
  kept.reserve(live_.size() + n);
  for (std::size_t i = 0; i < live_.size(); ++i) {
    Track& t = live_[i];
    if (hit[i] || alive_at(o, t, frame + 1)) {
      kept.push_back(std::move(t));
    } else if (t.id != 0) {
      finished_.push_back(std::move(t));
    }
  }
  live_ = std::move(kept);

  // Unassociated candidates start tentative tracks.
  for (std::size_t j = 0; j < n; ++j) {
    if (taken[j] || !(candidates[j].score >= o.min_start_score)) continue;
    Track t = start_track(o, frame, time_s, candidates[j]);
    associate(o, t, frame, candidates[j], true);
    if (t.hits >= o.min_hits) t.id = next_id_++;
    ids[j] = t.id;
    live_.push_back(std::move(t));
  }
  return ids;
}

std::vector<Prediction> Tracker::predict(int frame, double time_s) const {
  FLYLOC_CHECK(!started_ || (frame >= last_frame_ && time_s >= last_time_s_),
               "predict() for a frame before the last update");
  std::vector<Prediction> out;
  for (const Track& t : live_) {
    if (frame > last_frame_ && !alive_at(options_, t, frame)) continue;
    Vec6 x = t.x;
    Mat6 P = t.P;
    propagate(options_, time_s - t.time_s, x, P);
    const Mat3 S = innovation_covariance(options_, x, P);
    const double half = std::sqrt(gate_chi2_ * S(2, 2));
    out.push_back({.id = t.id,
                   .confirmed = t.id != 0,
                   .box = box_of(x, t.aspect),
                   .center_covariance_px2 = S.topLeftCorner<2, 2>(),
                   .min_height = std::exp(x(2) - half),
                   .max_height = std::exp(x(2) + half)});
  }
  std::stable_sort(out.begin(), out.end(), [](const Prediction& a, const Prediction& b) {
    if (a.confirmed != b.confirmed) return a.confirmed;
    return a.id < b.id;
  });
  return out;
}

std::vector<Detection> Tracker::confirmed_detections() const {
  std::vector<Detection> out;
  for (const auto* tracks : {&finished_, &live_}) {
    for (const Track& t : *tracks) {
      if (t.id == 0) continue;
      for (Detection d : t.history) {
        d.id = t.id;
        out.push_back(d);
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    return a.frame != b.frame ? a.frame < b.frame : a.id < b.id;
  });
  return out;
}

std::vector<TrackSummary> Tracker::summaries() const {
  std::vector<TrackSummary> out;
  for (const auto* tracks : {&finished_, &live_}) {
    for (const Track& t : *tracks) {
      if (t.id == 0) continue;
      out.push_back({.id = t.id,
                     .first_frame = t.first_frame,
                     .last_frame = t.last_hit_frame,
                     .hits = t.hits,
                     .misses = t.last_hit_frame - t.first_frame + 1 - t.hits,
                     .alive = tracks == &live_});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const TrackSummary& a, const TrackSummary& b) { return a.id < b.id; });
  return out;
}

}  // namespace flyloc::tracking
