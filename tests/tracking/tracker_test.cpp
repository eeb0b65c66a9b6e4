#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "flyloc/tracking/association.hpp"
#include "flyloc/tracking/tracker.hpp"

namespace flyloc::tracking {
namespace {

// --- A small synthetic generator: pedestrians seen from a sideways-flying, accelerating drone.
// The drone's acceleration makes image motion smooth but accelerating:
//   cx(t) = cx0 + vx t + ax t^2,  cy(t) = cy0 + vy t,  h(t) = h0 exp(rate t),  w = aspect h.
// Detections: centre noise 3 px, height noise 3 %, a per-pedestrian colour histogram with
// multiplicative noise; misses and false positives (random boxes, random colours) at given rates.

constexpr double kFps = 30;
constexpr int kBins = 16;

using Histogram = std::vector<float>;

Histogram random_histogram(std::mt19937& rng) {
  std::gamma_distribution<double> g(0.5, 1.0);  // Dirichlet(0.5): a few dominant colours
  Histogram h(kBins);
  double sum = 0;
  for (float& v : h) sum += (v = static_cast<float>(g(rng)));
  for (float& v : h) v = static_cast<float>(v / sum);
  return h;
}

Histogram noisy(const Histogram& mean, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 0.2);
  Histogram h(mean.size());
  double sum = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    sum += (h[i] = static_cast<float>(mean[i] * std::exp(n(rng)) + 0.002));
  }
  for (float& v : h) v = static_cast<float>(v / sum);
  return h;
}

struct Pedestrian {
  double cx0 = 640, cy0 = 360, vx = 0, vy = 0, ax = 0, h0 = 150, rate = 0, aspect = 0.4;
  Histogram colour;

  [[nodiscard]] Box box(double t) const {
    const double cx = cx0 + vx * t + ax * t * t, cy = cy0 + vy * t;
    const double h = h0 * std::exp(rate * t), w = aspect * h;
    return {cx - w / 2, cy - h / 2, w, h};
  }
};

Pedestrian random_pedestrian(std::mt19937& rng) {
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Pedestrian p;
  p.cx0 = u(440, 840);
  p.cy0 = u(250, 470);
  p.vx = u(-200, 200);
  p.vy = u(-30, 30);
  p.ax = u(-100, 100);  // image acceleration 2 ax: up to 200 px/s^2
  p.h0 = u(80, 230);    // with |rate| <= 0.2/s over 40 frames: heights stay in 60..300 px
  p.rate = u(-0.2, 0.2);
  p.aspect = u(0.3, 0.5);
  p.colour = random_histogram(rng);
  return p;
}

Candidate detect(const Pedestrian& p, double t, std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  const Box b = p.box(t);
  const Vec2 c = b.center();
  const double h = b.height * (1 + 0.03 * n(rng)), w = h * b.width / b.height;
  const double cx = c.x() + 3 * n(rng), cy = c.y() + 3 * n(rng);
  return {.box = {cx - w / 2, cy - h / 2, w, h}, .score = 0.9, .appearance = noisy(p.colour, rng)};
}

Candidate false_positive(std::mt19937& rng) {
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double h = u(40, 300), w = h * u(0.3, 0.6);
  return {.box = {u(0, 1280 - w), u(0, 720 - h), w, h}, .score = 0.5,
          .appearance = random_histogram(rng)};
}

bool same_box(const Box& a, const Box& b) {
  return a.left == b.left && a.top == b.top && a.width == b.width && a.height == b.height;
}

// Runs the tracker over a scenario and records which candidate of each frame was whose.
struct Outcome {
  std::vector<std::map<int, Box>> truth;  ///< per pedestrian: frame -> the detection's box
  std::vector<Detection> confirmed;
  std::size_t false_positives = 0;
};

Outcome run(Tracker& tracker, const std::vector<Pedestrian>& peds, int frames, double miss_rate,
            double fp_rate, std::mt19937& rng) {
  Outcome out;
  out.truth.resize(peds.size());
  std::bernoulli_distribution miss(miss_rate), fp(fp_rate);
  for (int f = 0; f < frames; ++f) {
    const double t = f / kFps;
    std::vector<Candidate> cands;
    for (std::size_t k = 0; k < peds.size(); ++k) {
      if (miss(rng)) continue;
      cands.push_back(detect(peds[k], t, rng));
      out.truth[k][f] = cands.back().box;
    }
    if (fp(rng)) {
      cands.push_back(false_positive(rng));
      ++out.false_positives;
    }
    std::shuffle(cands.begin(), cands.end(), rng);
    const std::vector<int> ids = tracker.update(f, t, cands);
    EXPECT_EQ(ids.size(), cands.size());
  }
  out.confirmed = tracker.confirmed_detections();
  return out;
}

// Per confirmed id: how many detections of pedestrian k it carries (k = peds.size(): none).
std::map<int, std::vector<int>> attribution(const Outcome& o) {
  std::map<int, std::vector<int>> by_id;
  for (const Detection& d : o.confirmed) {
    auto& counts = by_id[d.id];
    counts.resize(o.truth.size() + 1, 0);
    std::size_t who = o.truth.size();
    for (std::size_t k = 0; k < o.truth.size(); ++k) {
      const auto it = o.truth[k].find(d.frame);
      if (it != o.truth[k].end() && same_box(it->second, d.box)) who = k;
    }
    ++counts[who];
  }
  return by_id;
}

// --- One pedestrian, 40 frames, 10 % misses and 10 % false positives, 50 seeded runs.
// Bounds (docs/tracking.md, "Expected behaviour"): a detection is lost when it falls outside the
// 99.9 % gate, or with the whole tentative phase when that fails (fewer than 3 hits in its first
// 5 frames: 0.4 % of starts; or a gate miss between its 2nd and 3rd hit, where the prediction
// rests on two points). 95 % of ~36 detections allows one loss; measured over 2000 runs, 0.2 %
// of runs lose two (P(more than 1 of 50 runs) < 0.5 %), none loses more than 10 %, no identity
// switch. A false positive is confirmed only if two more detections fall in its gate within its
// 5-frame window (< 1e-4 per run; 0 in 2000 runs): at most 1 over the 50 runs.
TEST(Tracker, OnePedestrianWithMissesAndFalsePositives) {
  int fp_tracks = 0, absorbed_fp = 0, total_fp = 0, below_95 = 0;
  for (int seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    Tracker tracker;
    const Outcome o = run(tracker, {random_pedestrian(rng)}, 40, 0.1, 0.1, rng);
    total_fp += static_cast<int>(o.false_positives);
    int main_hits = 0, tracks_with_truth = 0;
    for (const auto& [id, counts] : attribution(o)) {
      main_hits = std::max(main_hits, counts[0]);
      if (counts[0] > 0) {
        ++tracks_with_truth;
        absorbed_fp += counts[1];
      } else {
        ++fp_tracks;
      }
    }
    const auto detected = static_cast<double>(o.truth[0].size());
    EXPECT_EQ(tracks_with_truth, 1) << "seed " << seed << ": identity switch or no track";
    EXPECT_GE(main_hits, 0.90 * detected) << "seed " << seed;
    if (main_hits < 0.95 * detected) ++below_95;
  }
  EXPECT_LE(below_95, 1) << "runs whose track carries < 95 % of the detections";
  EXPECT_LE(fp_tracks, 1) << "false positives confirmed as tracks over 50 runs";
  // A false positive inside the gate during a miss may be absorbed; the colour gate makes it rare.
  EXPECT_LE(absorbed_fp, 2) << "of " << total_fp << " false positives";
}

// --- Two pedestrians crossing in opposite directions (boxes overlapping for ~6 frames), different
// colours, the same drone-induced acceleration, 5 % misses; 50 seeded runs, no swap allowed.
std::vector<Pedestrian> crossing_pair(std::mt19937& rng) {
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Pedestrian a = random_pedestrian(rng), b = a;
  const double ax = u(-100, 100);
  a.ax = b.ax = ax;
  a.vx = u(200, 300);
  b.vx = -u(200, 300);
  a.cx0 = 640 - 0.67 * a.vx;  // cross near t = 0.67 s (frame 20)
  b.cx0 = 640 - 0.67 * b.vx;
  a.vy = b.vy = 0;
  b.cy0 = a.cy0 + u(-15, 15);
  b.h0 = a.h0 * u(0.9, 1.1);
  a.rate = b.rate = u(-0.1, 0.1);
  do {
    b.colour = random_histogram(rng);
  } while (bhattacharyya_distance(a.colour, b.colour) < 0.5);
  return {a, b};
}

void expect_no_swap(const Outcome& o, int seed) {
  std::set<int> ids_of[2];
  for (const auto& [id, counts] : attribution(o)) {
    for (int k = 0; k < 2; ++k) {
      if (counts[static_cast<std::size_t>(k)] > 0) ids_of[k].insert(id);
    }
  }
  ASSERT_EQ(ids_of[0].size(), 1u) << "seed " << seed;
  ASSERT_EQ(ids_of[1].size(), 1u) << "seed " << seed;
  EXPECT_NE(*ids_of[0].begin(), *ids_of[1].begin()) << "seed " << seed << ": identities merged";
}

TEST(Tracker, CrossingPedestriansKeepTheirIdentities) {
  for (int seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(1000 + seed));
    Tracker tracker;
    const Outcome o = run(tracker, crossing_pair(rng), 40, 0.05, 0.0, rng);
    expect_no_swap(o, seed);
  }
}

// Without colour the velocities alone keep them apart when nothing is missed: where the two
// detections are within a few noise sigmas of each other (centres < 25 px apart; the difference of
// two 3 px noises has sigma 4.2 px per axis) the assignment is a coin toss, but no swap may outlast
// the crossing: every detection elsewhere carries its pedestrian's id.
TEST(Tracker, CrossingPedestriansWithoutColourNoMisses) {
  for (int seed = 1; seed <= 50; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(2000 + seed));
    std::vector<Pedestrian> peds = crossing_pair(rng);
    Tracker tracker;
    Outcome o;
    o.truth.resize(2);
    for (int f = 0; f < 40; ++f) {
      std::vector<Candidate> cands;
      for (std::size_t k = 0; k < 2; ++k) {
        cands.push_back(detect(peds[k], f / kFps, rng));
        cands.back().appearance.clear();
        o.truth[k][f] = cands.back().box;
      }
      std::shuffle(cands.begin(), cands.end(), rng);
      (void)tracker.update(f, f / kFps, cands);
    }
    o.confirmed = tracker.confirmed_detections();
    std::map<int, int> id_of;  // pedestrian -> id (first seen)
    int ambiguous = 0;
    for (const Detection& d : o.confirmed) {
      const Vec2 c0 = o.truth[0][d.frame].center(), c1 = o.truth[1][d.frame].center();
      if ((c0 - c1).norm() < 25) {
        ++ambiguous;
        continue;
      }
      const int who = same_box(o.truth[0][d.frame], d.box) ? 0 : 1;
      id_of.try_emplace(who, d.id);
      EXPECT_EQ(id_of[who], d.id) << "seed " << seed << " frame " << d.frame << ": swap";
    }
    ASSERT_EQ(id_of.size(), 2u) << "seed " << seed;
    EXPECT_NE(id_of[0], id_of[1]) << "seed " << seed;
    EXPECT_LE(ambiguous, 8) << "seed " << seed;
  }
}

// --- Gaps: a deterministic, noise-free pedestrian.
Candidate exact(const Pedestrian& p, int f) { return {.box = p.box(f / kFps), .score = 1, .appearance = {}}; }

Pedestrian steady() {
  Pedestrian p;
  p.vx = 150;
  p.ax = 60;
  p.rate = 0.1;
  return p;
}

std::vector<Candidate> one(const Candidate& c) { return {c}; }

TEST(Tracker, SurvivesMissesUpToMaxMissesAndIsDeletedAfter) {
  const Pedestrian p = steady();
  for (const bool feed_empty : {true, false}) {
    Tracker tracker({.max_misses = 5});
    int f = 0;
    for (; f < 10; ++f) (void)tracker.update(f, f / kFps, one(exact(p, f)));
    // 3 missed frames, then 5 (= max_misses): the same track picks the target up again.
    for (const int gap : {3, 5}) {
      for (int k = 0; k < gap; ++k, ++f) {
        if (feed_empty) (void)tracker.update(f, f / kFps, {});
      }
      EXPECT_EQ(tracker.update(f, f / kFps, one(exact(p, f))), std::vector<int>{1})
          << "gap " << gap << (feed_empty ? " (empty frames)" : " (frames not fed)");
      ++f;
      for (int k = 0; k < 3; ++k, ++f) (void)tracker.update(f, f / kFps, one(exact(p, f)));
    }
    // 6 missed frames: track 1 is gone; the target starts a new, tentative track.
    for (int k = 0; k < 6; ++k, ++f) {
      if (feed_empty) (void)tracker.update(f, f / kFps, {});
    }
    EXPECT_EQ(tracker.update(f, f / kFps, one(exact(p, f))), std::vector<int>{0});
    const std::vector<TrackSummary> s = tracker.summaries();
    ASSERT_EQ(s.size(), 1u);
    EXPECT_FALSE(s[0].alive);
    EXPECT_EQ(s[0].first_frame, 0);
    EXPECT_EQ(s[0].hits, 10 + 4 + 4);
    EXPECT_EQ(s[0].misses, 3 + 5);
    ++f;
    for (int k = 0; k < 2; ++k, ++f) (void)tracker.update(f, f / kFps, one(exact(p, f)));
    EXPECT_EQ(tracker.summaries().size(), 2u);
    EXPECT_EQ(tracker.summaries()[1].id, 2);
  }
}

TEST(Tracker, TentativeTrackThatCannotConfirmIsDropped) {
  const Pedestrian p = steady();
  // min_hits 3 in a window of 3: one miss ends it.
  Tracker tracker({.min_hits = 3, .confirm_window = 3});
  (void)tracker.update(0, 0.0, one(exact(p, 0)));
  (void)tracker.update(1, 1 / kFps, one(exact(p, 1)));
  (void)tracker.update(2, 2 / kFps, {});
  EXPECT_TRUE(tracker.predict(3, 3 / kFps).empty());
  EXPECT_EQ(tracker.update(3, 3 / kFps, one(exact(p, 3))), std::vector<int>{0});
  EXPECT_TRUE(tracker.confirmed_detections().empty());
}

// --- predict(): statistical check against the next detection. If the filter is consistent, the
// centre's squared Mahalanobis distance is chi-square with 2 dof: P(> 9.21) = 1 %; its noise model
// is slightly pessimistic (sigma 3.x px for 3 px; measured mean d^2 1.6 and 0.2 % beyond 9.21 over
// 2000 runs), so in 200 runs at most 10 may exceed (binomial, p = 0.01: P(X > 10) < 1e-4). The next true height must lie in [min_height, max_height], whose
// range covers the gate (3.4 sigma).
TEST(Tracker, PredictionContainsTheNextDetection) {
  int outside = 0, height_outside = 0;
  double worst_px = 0;
  for (int seed = 1; seed <= 200; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(3000 + seed));
    const Pedestrian p = random_pedestrian(rng);
    Tracker tracker;
    for (int f = 0; f < 20; ++f) {
      const std::vector<Candidate> c = one(detect(p, f / kFps, rng));
      (void)tracker.update(f, f / kFps, c);
    }
    const std::vector<Prediction> pred = tracker.predict(20, 20 / kFps);
    ASSERT_EQ(pred.size(), 1u) << "seed " << seed;
    EXPECT_EQ(pred[0].id, 1);
    EXPECT_TRUE(pred[0].confirmed);
    const Candidate next = detect(p, 20 / kFps, rng);
    const Vec2 e = next.box.center() - pred[0].box.center();
    if (e.dot(pred[0].center_covariance_px2.ldlt().solve(e)) > 9.21) ++outside;
    const double h = p.box(20 / kFps).height;
    if (h < pred[0].min_height || h > pred[0].max_height) ++height_outside;
    worst_px = std::max(worst_px, (p.box(20 / kFps).center() - pred[0].box.center()).norm());
  }
  EXPECT_LE(outside, 10);
  EXPECT_LE(height_outside, 2);
  // Sanity bound on the noise-free error (measured: < 10 px in 2000 runs; S's 1-sigma axis is
  // 5-7 px): catches a gross regression such as a lost velocity.
  EXPECT_LT(worst_px, 15.0) << "predicted centre vs the true next centre";
}

// --- confirmed_detections(): ids from 1 in order of confirmation, frames sorted, tentative phase
// included, unconfirmed tracks left out.
TEST(Tracker, ConfirmedDetectionsFormat) {
  Pedestrian a = steady(), b = steady();
  b.cy0 = 150;
  b.vx = -100;
  Tracker tracker;
  for (int f = 0; f < 12; ++f) {
    std::vector<Candidate> c;
    if (f >= 4) c.push_back(exact(b, f));  // b starts later but is listed first
    if (f >= 2) c.push_back(exact(a, f));
    if (f == 7) c.push_back({.box = {1000, 600, 30, 60}, .score = 1, .appearance = {}});  // a lone false positive
    const std::vector<int> ids = tracker.update(f, f / kFps, c);
    if (f == 4) {
      EXPECT_EQ(ids, (std::vector<int>{0, 1}));  // a is confirmed at its 3rd hit
    } else if (f == 6) {
      EXPECT_EQ(ids, (std::vector<int>{2, 1}));
    } else if (f == 7) {
      EXPECT_EQ(ids, (std::vector<int>{2, 1, 0}));
    }
  }
  const std::vector<Detection> d = tracker.confirmed_detections();
  ASSERT_EQ(d.size(), 10u + 8u);
  EXPECT_TRUE(std::is_sorted(d.begin(), d.end(), [](const Detection& x, const Detection& y) {
    return x.frame != y.frame ? x.frame < y.frame : x.id < y.id;
  }));
  EXPECT_EQ(d.front().frame, 2);
  EXPECT_EQ(d.front().id, 1);
  std::map<int, int> count;
  for (const Detection& x : d) ++count[x.id];
  EXPECT_EQ(count, (std::map<int, int>{{1, 10}, {2, 8}}));
  EXPECT_TRUE(same_box(d.front().box, exact(a, 2).box));
}

TEST(Tracker, ReturnsIdsInInputOrderAndSkipsInvalidBoxes) {
  const Pedestrian p = steady();
  Tracker tracker({.min_hits = 1, .confirm_window = 1});
  const Candidate bad{.box = {10, 10, 0, 50}, .score = 1, .appearance = {}};
  EXPECT_EQ(tracker.update(0, 0.0, std::vector<Candidate>{bad, exact(p, 0)}),
            (std::vector<int>{0, 1}));
  EXPECT_EQ(tracker.update(1, 1 / kFps, std::vector<Candidate>{exact(p, 1), bad}),
            (std::vector<int>{1, 0}));
}

TEST(TrackerOptions, ValidateNamesTheField) {
  EXPECT_EQ(TrackerOptions{}.validate(), "");
  const auto says = [](const TrackerOptions& o, const std::string& field) {
    EXPECT_NE(o.validate().find(field), std::string::npos) << o.validate();
  };
  says({.accel_sigma_px_s2 = -1}, "accel_sigma_px_s2");
  says({.center_sigma_px = 0}, "center_sigma_px");
  says({.log_height_sigma = NAN}, "log_height_sigma");
  says({.gate_probability = 1}, "gate_probability");
  says({.max_appearance_distance = 0}, "max_appearance_distance");
  says({.weight_mahalanobis = 0, .weight_iou = 0}, "weight_mahalanobis");
  says({.min_hits = 0}, "min_hits");
  says({.min_hits = 4, .confirm_window = 3}, "confirm_window");
  says({.max_misses = -1}, "max_misses");
}

}  // namespace
}  // namespace flyloc::tracking
