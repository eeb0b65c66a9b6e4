// The mission loop (docs/mission.md, "The loop"): take-off, stabilise, cycles of manoeuvre + burst,
// localize, reposition; land. Safety on every control step.
#include <algorithm>
#include <climits>
#include <cmath>
#include <fmt/format.h>

#include "flyloc/core/check.hpp"
#include "flyloc/core/hash.hpp"
#include "flyloc/core/random.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/mission/mission.hpp"
#include "flyloc/mission/worker.hpp"
#include "flyloc/pipeline/localize.hpp"
#include "flyloc/pipeline/session.hpp"
#include "flyloc/render/annotate.hpp"
#include "flyloc/render/renderer.hpp"

namespace flyloc::mission {
namespace {

constexpr double kTruthStepS = 0.05;  // the target's truth grid, interpolated linearly
constexpr int kClutterPathId = 1'000'000;  // truth rows that only keep the clutter off the path

// The target's truth at any time in [0, max_mission_time_s]: simulate_truth on a fine grid.
class TruthTable {
 public:
  TruthTable(const sim::Scenario& world, double horizon_s) {
    sim::Scenario s = world;
    s.targets = {world.targets.front()};
    s.flight.first_frame = 1;
    s.flight.frame_interval_s = kTruthStepS;
    s.flight.num_frames = static_cast<int>(std::ceil(horizon_s / kTruthStepS)) + 2;
    rows_ = sim::simulate_truth(s);
  }
  [[nodiscard]] TruthRow at(int frame, double t) const {
    const double x = std::clamp(t / kTruthStepS, 0.0, static_cast<double>(rows_.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(x), rows_.size() - 2);
    const double w = x - static_cast<double>(i);
    const TruthRow &a = rows_[i], &b = rows_[i + 1];
    return {frame, a.id, t, a.p_world + w * (b.p_world - a.p_world), a.v_world + w * (b.v_world - a.v_world)};
  }
  [[nodiscard]] const std::vector<TruthRow>& rows() const { return rows_; }

 private:
  std::vector<TruthRow> rows_;
};

double yaw_toward(const Vec3& from, const Vec3& to) { return std::atan2(to.y() - from.y(), to.x() - from.x()); }

double wrap(double a) { return std::remainder(a, 2 * kPi); }

class Mission {
 public:
  Mission(vehicle::Vehicle& v, const MissionOptions& o, const sim::Scenario& world, const MissionProgress& progress,
          const std::atomic<bool>* stop, const CycleCallback& on_cycle)
      : v_(v), o_(o), world_(render::ground_targets(world)), truth_(world_, o.max_mission_time_s),
        progress_(progress), stop_(stop), on_cycle_(on_cycle), rng_(mix64(o.seed ^ 0x6d697373696f6eULL)) {
    rec_.camera = world_.camera;
    steps_per_frame_ = static_cast<int>(std::lround(o.frame_interval_s / o.control_interval_s));
    if (!o.measurement_level) {
      render::RenderOptions ro;
      ro.seed = o.seed;
      renderer_.emplace(ro);
      detection::DetectorOptions d;
      d.kind = "hog";
      d.hog.min_height_px = 60;
      detector_ = detection::make_detector(d);
      // A burst's frames and its finish() at most: push() never waits, the loop drains it at the
      // burst's end.
      if (o.camera_worker || v.real_time()) worker_.emplace(static_cast<std::size_t>(o.burst_frames) + 1);
    }
  }

  MissionRecord fly() {
    state_ = v_.state();
    if (!check(v_.arm(), "arm")) return finish();
    event("armed", "armed");
    home_yaw_ = vehicle::heading_rad(v_.state().q_world_body);
    if (!check(v_.takeoff(o_.takeoff_altitude_m), "takeoff")) return finish();
    event("takeoff", fmt::format("climbing to {:.1f} m", o_.takeoff_altitude_m));
    const double t_limit = v_.now() + 60;
    while (true) {
      if (!advance(Phase::kTakeoff)) return finish();
      if (state_.in_air && state_.p_world.z() >= o_.takeoff_altitude_m - 0.05) break;
      if (state_.time_s > t_limit) {
        abort("take-off did not reach its altitude within 60 s");
        return finish();
      }
    }
    const Vec3 c0 = state_.p_world;
    guess_.time_s = state_.time_s;
    guess_.position = c0 + o_.first_guess_range_m * Vec3(std::cos(home_yaw_), std::sin(home_yaw_), 0);
    anchor_ = vehicle::camera_pose(state_, o_.mount);
    if (!stabilise()) return finish();

    for (int k = 1; k <= o_.cycles; ++k) {
      if (!cycle(k)) return finish();
      if (k < o_.cycles && !reposition(k)) return finish();
    }
    if (!land()) return finish();
    rec_.outcome = Outcome::kCompleted;
    rec_.message = fmt::format("{} cycles flown, landed", o_.cycles);
    return finish();
  }

 private:
  // ---- stepping, commanding, safety ----

  // Advances one control step; false when the mission ends (link lost, operator stop).
  bool advance(Phase phase, int frame = 0) {
    const double t = v_.now() + o_.control_interval_s;
    const bool alive = v_.wait_until(t);
    state_ = v_.state();
    log(phase, frame);
    if (!alive || !v_.link_ok()) return failsafe("link lost: no heartbeat");
    if (stop_ && stop_->load()) return failsafe("operator stop");
    return true;
  }

  bool command(Vec3 v, double yaw) {
    const LimitedSetpoint ls = apply_limits(state_, {v, yaw}, o_.limits);
    if (!ls.breach.empty()) return failsafe("limits." + ls.breach + " breached");
    if (!ls.limit.empty()) {
      if (!limited_) event("limit", "setpoint limited by limits." + ls.limit);
      limited_ = true;
    } else {
      limited_ = false;
    }
    const auto r = v_.set_velocity(ls.setpoint);
    if (!rec_.log.empty()) {
      rec_.log.back().v_setpoint = ls.setpoint.v_world;
      rec_.log.back().limited = !ls.limit.empty();
    }
    if (r.status == vehicle::CommandStatus::kLinkLost) return failsafe("link lost: " + r.message);
    return check(r, "set_velocity");
  }

  void log(Phase phase, int frame) {
    FlightLogRow row;
    row.time_s = state_.time_s;
    row.phase = phase;
    row.cycle = cycle_;
    row.frame = frame;
    row.p_world = state_.p_world;
    row.v_world = state_.v_world;
    row.yaw_rad = vehicle::heading_rad(state_.q_world_body);
    row.armed = state_.armed;
    row.in_air = state_.in_air;
    rec_.log.push_back(row);
  }

  bool check(const vehicle::CommandResult& r, const std::string& what) {
    if (r.ok()) return true;
    if (r.status == vehicle::CommandStatus::kLinkLost) return failsafe("link lost: " + r.message);
    return abort(fmt::format("{} refused: {}", what, r.message));
  }

  bool abort(const std::string& why) {
    event("abort", why);
    (void)v_.hold();
    if (worker_) worker_->cancel();
    rec_.outcome = Outcome::kAborted;
    rec_.message = why;
    return false;
  }

  // Stops commanding, applies the failsafe, then only watches the vehicle for a while.
  bool failsafe(const std::string& why) {
    (void)v_.stop(o_.failsafe);
    if (worker_) worker_->cancel();  // its running frame ends while the vehicle is watched
    event("failsafe", fmt::format("{}: {}", why, o_.failsafe == vehicle::Failsafe::kLand ? "land" : "hold"));
    rec_.outcome = Outcome::kFailsafe;
    rec_.message = why;
    const double until = v_.now() + o_.failsafe_observe_s;
    while (v_.now() < until) {
      v_.wait_until(v_.now() + o_.control_interval_s);
      state_ = v_.state();
      log(Phase::kFailsafe, 0);
      if (!state_.in_air) break;
    }
    return false;
  }

  void event(const std::string& kind, const std::string& message) {
    rec_.events.push_back({v_.now(), kind, message});
  }

  // Hovers (zero velocity, yawing at the target guess) until stable.
  bool stabilise() {
    double since = -1;
    const double limit = v_.now() + o_.stable_timeout_s;
    while (true) {
      if (!advance(Phase::kStabilise)) return false;
      const double yaw = yaw_toward(state_.p_world, guess_.position_at(state_.time_s));
      const double yaw_err = std::abs(wrap(yaw - vehicle::heading_rad(state_.q_world_body)));
      const bool calm = state_.v_world.norm() < o_.stable_speed_mps && yaw_err < 0.05;
      if (calm && since < 0) since = state_.time_s;
      if (!calm) since = -1;
      if (calm && state_.time_s - since >= o_.stable_time_s) {
        event("stable", fmt::format("hover stable (speed {:.2f} m/s)", state_.v_world.norm()));
        return true;
      }
      if (state_.time_s > limit) {
        event("stable", "stable_timeout_s reached; flying on");
        return true;
      }
      if (!command(Vec3::Zero(), yaw)) return false;
    }
  }

  // ---- a cycle ----

  bool cycle(int k) {
    cycle_ = k;
    CycleRecord c;
    c.index = k;
    const Vec3 start = state_.p_world;
    // The manoeuvre.
    if (o_.advisor) {
      // Candidates are scored as if the first frame were one step from now (the run-up of the
      // constant pass before it), so all are compared over bursts of the same length.
      c.candidates = score_candidates(o_, rec_.camera, advisor_candidates(), start,
                                      v_.now() + o_.control_interval_s, guess_, past_);
      auto best = std::min_element(c.candidates.begin(), c.candidates.end(), [](const auto& a, const auto& b) {
        return a.position_trace_m2 < b.position_trace_m2;
      });
      c.manoeuvre = best->manoeuvre;
    } else {
      c.manoeuvre = {o_.pattern, FlightSide::kLeft};
    }
    const Manoeuvre m = c.manoeuvre;
    const double runup_s = m.pattern == Pattern::kConstant ? o_.constant_runup_s : 0.0;
    const double t_first = v_.now() + o_.control_interval_s + runup_s;
    const Vec3 dir = across_line_of_sight(start, guess_.position_at(t_first), m.side);
    event("cycle_start", fmt::format("cycle {}: {}", k, m.name()));
    c.start_time_s = v_.now();
    c.first_frame = next_frame_;
    if (!o_.measurement_level) start_burst_session(c);
    const int runup_steps = static_cast<int>(std::lround(runup_s / o_.control_interval_s));
    const int steps = runup_steps + (o_.burst_frames - 1) * steps_per_frame_;
    Pose3 prev_pose;
    for (int i = 0; i <= steps; ++i) {
      const bool is_frame = i >= runup_steps && (i - runup_steps) % steps_per_frame_ == 0;
      const int frame = is_frame ? next_frame_++ : 0;
      if (!advance(i < runup_steps ? Phase::kRunup : Phase::kBurst, frame)) return false;
      if (is_frame) {
        capture(frame, i > runup_steps ? &prev_pose : nullptr, prev_pose);
        if (progress_) progress_(fmt::format("cycle {}: burst", k), (i - runup_steps) / steps_per_frame_ + 1,
                                 o_.burst_frames);
      }
      const double t_rel = state_.time_s - t_first;
      const Vec3 sp = pattern_setpoint(o_, m.pattern, t_rel, dir);
      if (!command(sp, yaw_toward(state_.p_world, guess_.position_at(state_.time_s)))) return false;
    }
    c.last_frame = next_frame_ - 1;
    c.end_time_s = v_.now();
    event("burst_end", fmt::format("cycle {}: frames {}-{}", k, c.first_frame, c.last_frame));
    if (!command(Vec3::Zero(), yaw_toward(state_.p_world, guess_.position_at(state_.time_s)))) return false;
    if (!o_.measurement_level) {
      on_camera([this] { burst_record_ = burst_->finish(); });
      if (!await_camera(k)) return false;
      c.sample_frames = std::move(burst_samples_);
      burst_samples_.clear();
    }

    localize(c);
    if (on_cycle_) on_cycle_(c);
    rec_.cycles.push_back(std::move(c));
    return true;
  }

  // The burst's run frame by frame (pipeline/session.hpp): each frame detected and tracked as it
  // is taken, with the pose the vehicle reported for it; its record is run()'s on the burst.
  void start_burst_session(const CycleRecord& c) {
    RunConfig rc;
    rc.camera = &rec_.camera;
    rc.camera_source = "simulated";
    rc.poses.per_frame = Telemetry{};  // each frame's pose comes with it
    rc.poses.source = "vehicle";
    PixelConfig px;
    px.detector = detector_.get();
    px.detector_name = "hog";
    px.source = "rendered";
    rc.pixels = px;
    rc.localize.pixel_sigma = o_.pixel_sigma;
    rc.longest_track_only = true;
    burst_.emplace(rc, SessionOptions{.stream = false});
    burst_first_frame_ = c.first_frame;
  }

  // Runs a piece of the camera's work: on the worker when there is one, else here and now.
  void on_camera(std::function<void()> work) {
    if (worker_) {
      worker_->push(std::move(work));
    } else {
      work();
    }
  }

  // The burst's end: waits until the worker has every frame done. A real-time vehicle hovers
  // meanwhile (zero setpoints, still yawing at the guess, every control step checked); a
  // simulated one is simply waited for (its clock stands still), so the record is the one the
  // synchronous path gives. Rethrows what the worker threw. False when the mission ends.
  bool await_camera(int k) {
    if (!worker_) return true;
    if (v_.real_time() && !worker_->idle()) {
      const double since = v_.now();
      while (!worker_->idle()) {
        if (!advance(Phase::kStabilise)) return false;
        if (!command(Vec3::Zero(), yaw_toward(state_.p_world, guess_.position_at(state_.time_s)))) return false;
      }
      event("frames_done", fmt::format("cycle {}: the burst's frames done {:.1f} s after its end (hovering)", k,
                                       v_.now() - since));
    }
    worker_->wait_idle();
    return true;
  }

  // Takes frame `frame` at the vehicle's current state: its pose, its truth, its detection or pixels.
  void capture(int frame, const Pose3* prev, Pose3& prev_out) {
    const Pose3 T_world_cam = vehicle::camera_pose(state_, o_.mount);
    const CameraSample sample{frame, state_.time_s, T_world_cam, std::nullopt};
    rec_.telemetry.samples.push_back(sample);
    const TruthRow truth = truth_.at(frame, state_.time_s);
    rec_.truth.push_back(truth);
    prev_out = T_world_cam;
    const auto& target = world_.targets.front();
    if (o_.measurement_level) {
      const Vec3 pc = T_world_cam.inverse() * truth.p_world;
      if (pc.z() <= 0.1) return;
      const auto px = rec_.camera.project(pc);
      if (!px) return;
      const double h = rec_.camera.fy() * target.height_m / pc.z(), w = rec_.camera.fx() * target.width_m / pc.z();
      const Vec2 c = *px + o_.pixel_sigma * Vec2(rng_.normal(), rng_.normal());
      const Box b{c.x() - w / 2, c.y() - h / 2, w, h};
      if (b.left < -0.5 || b.top < -0.5 || b.left + b.width > rec_.camera.width() - 0.5 ||
          b.top + b.height > rec_.camera.height() - 0.5)
        return;
      pending_.push_back({frame, 1, b, 1.0, 0});
      return;
    }
    // The renderer draws a SimulationOutput's true telemetry; give it this frame (and the one
    // before in the burst, for the motion blur), two fixed anchors so the clutter stays put,
    // and the truth so far (the walk cycle's phase) plus the whole path (clutter keeps off it).
    sim::SimulationOutput view;
    view.camera = rec_.camera;
    view.true_telemetry.samples.push_back({INT_MIN, 0, anchor_, std::nullopt});
    if (prev) view.true_telemetry.samples.push_back({frame - 1, 0, *prev, std::nullopt});
    view.true_telemetry.samples.push_back(sample);
    view.true_telemetry.samples.push_back({INT_MAX, 0, anchor_, std::nullopt});
    if (clutter_path_.empty()) {
      for (std::size_t i = 0; i < truth_.rows().size(); i += 10) {
        TruthRow r = truth_.rows()[i];
        r.id = kClutterPathId;
        r.frame = INT_MIN;
        clutter_path_.push_back(r);
      }
    }
    view.truth = clutter_path_;
    view.truth.insert(view.truth.end(), rec_.truth.begin(), rec_.truth.end());
    const int index = frame - burst_first_frame_;
    on_camera([this, view = std::move(view), sample, index] { render_into_burst(view, sample, index); });
  }

  // The camera's side of a frame (on the worker, if any): rendered at the pose the vehicle
  // reported, then into the burst's session. Touches only the renderer, the detector (through the
  // session), the session and burst_samples_, which the loop leaves alone until the burst's end.
  void render_into_burst(const sim::SimulationOutput& view, const CameraSample& sample, int index) {
    auto rf = renderer_->render(world_, view, sample.frame);
    Frame f{index, sample.frame, sample.time_s, std::move(rf.image)};
    (void)burst_->push_pose(sample);
    (void)burst_->push_frame(f);
    // The burst's first, middle and last frame for the record.
    for (const int at : {0, o_.burst_frames / 2, o_.burst_frames - 1}) {
      if (index == at) burst_samples_.push_back(f);
    }
  }

  void localize(CycleRecord& c) {
    if (!o_.measurement_level) {
      c.burst = std::move(burst_record_);
      burst_record_.reset();
      burst_.reset();
      // The longest confirmed track is the target; one detection per frame.
      if (!c.burst->result.targets.empty()) {
        const int id = c.burst->result.targets.front().id;
        for (Detection d : c.burst->tracks) {
          if (d.id != id) continue;
          d.id = 1;
          if (!rec_.detections.empty() && rec_.detections.back().frame == d.frame) {
            if (d.confidence > rec_.detections.back().confidence) rec_.detections.back() = d;
            continue;
          }
          rec_.detections.push_back(d);
        }
      }
    } else {
      rec_.detections.insert(rec_.detections.end(), pending_.begin(), pending_.end());
      pending_.clear();
    }
    if (rec_.detections.empty()) {
      event("localized", fmt::format("cycle {}: no target detected", c.index));
      return;
    }
    RunConfig rc;
    rc.camera = &rec_.camera;
    rc.camera_source = "simulated";
    rc.poses.per_frame = rec_.telemetry;
    rc.poses.source = "vehicle";
    rc.detections = rec_.detections;
    rc.detections_source = o_.measurement_level ? "simulated detections" : "tracks";
    rc.localize.pixel_sigma = o_.pixel_sigma;
    rc.localize.target = 1;
    c.record = run(rc);
    rec_.result = c.record.result;
    if (!c.record.result.targets.empty()) {
      const Estimate& e = c.record.result.targets.front().estimate;
      if (e.ok()) {
        guess_ = e.state;
        for (const auto& t : rec_.truth) {
          if (t.frame == e.state.frame) c.truth = t;
        }
      }
      event("localized", fmt::format("cycle {}: {} ({})", c.index, to_string(e.status), e.message));
    } else {
      event("localized", fmt::format("cycle {}: no target detected", c.index));
    }
    const LocalizeInput in{rec_.camera, rec_.telemetry, rec_.detections, "detections"};
    past_ = observations_for(in, 1, o_.pixel_sigma);
  }

  // Flies to reposition_range_m from where the target will be, along the current line of sight.
  bool reposition(int k) {
    event("reposition", fmt::format("after cycle {}", k));
    const double gain = 0.5, lead = 2 * o_.vehicle_tau_s + o_.stable_time_s;
    const double limit = v_.now() + o_.reposition_timeout_s;
    while (true) {
      if (!advance(Phase::kReposition)) return false;
      const Vec3 target = guess_.position_at(state_.time_s + lead);
      Vec3 los = target - state_.p_world;
      los.z() = 0;
      if (los.norm() < 1e-6) los = Vec3::UnitY();
      Vec3 want = target - o_.reposition_range_m * los.normalized();
      want.z() = o_.takeoff_altitude_m;
      Vec3 v = gain * (want - state_.p_world);
      if (v.norm() > o_.reposition_speed_mps) v *= o_.reposition_speed_mps / v.norm();
      Vec3 vt = guess_.velocity;
      vt.z() = 0;
      const double tol = std::max(o_.reposition_tolerance_m, vt.norm() / gain);  // the P loop's lag
      if ((want - state_.p_world).norm() < tol || state_.time_s > limit) break;
      if (!command(v, yaw_toward(state_.p_world, guess_.position_at(state_.time_s)))) return false;
    }
    cycle_ = 0;
    return stabilise();
  }

  bool land() {
    if (!check(v_.land(), "land")) return false;
    event("land", "landing");
    // Done when the vehicle says it is down (its land detector, or its disarming), not when it
    // looks low: a MAVLink vehicle's height above home is no proof of touch-down.
    const double limit = v_.now() + o_.land_timeout_s;
    while (state_.landed == vehicle::Landed::kNo) {
      if (!advance(Phase::kLand)) return false;
      if (v_.now() > limit) {
        // Not abort(): a hold would stop the landing. The vehicle is left landing.
        const std::string why = fmt::format(
            "landing: no touch-down reported within land_timeout_s ({:.0f} s): neither a landed state "
            "ON_GROUND nor a disarm; the vehicle was left landing",
            o_.land_timeout_s);
        event("abort", why);
        rec_.outcome = Outcome::kAborted;
        rec_.message = why;
        return false;
      }
    }
    event("landed", state_.landed == vehicle::Landed::kOnGround ? "on the ground (the vehicle reports it landed)"
                                                                : "on the ground (the vehicle disarmed)");
    return true;
  }

  MissionRecord finish() {
    worker_.reset();  // joined before the record (whose camera the burst's session points at) moves
    return std::move(rec_);
  }

  vehicle::Vehicle& v_;
  const MissionOptions& o_;
  sim::Scenario world_;
  TruthTable truth_;
  MissionProgress progress_;
  const std::atomic<bool>* stop_;
  CycleCallback on_cycle_;
  SeededRandom rng_;
  std::optional<render::Renderer> renderer_;
  std::unique_ptr<detection::Detector> detector_;
  std::optional<RunSession> burst_;  // pixels: the burst being taken
  int burst_first_frame_ = 0;
  MissionRecord rec_;
  vehicle::VehicleState state_;
  TargetState guess_;
  std::vector<Observation> past_;
  std::vector<Detection> pending_;
  std::vector<TruthRow> clutter_path_;
  Pose3 anchor_;
  double home_yaw_ = 0;
  int steps_per_frame_ = 4;
  int next_frame_ = 1;
  int cycle_ = 0;
  bool limited_ = false;
  std::optional<RunRecord> burst_record_;  // pixels: the burst's session finished
  std::vector<Frame> burst_samples_;       // pixels: the burst's sample frames
  // Last: destroyed (joined) first, before anything its tasks touch.
  std::optional<SerialWorker> worker_;
};

}  // namespace

MissionRecord run_mission(vehicle::Vehicle& vehicle, const MissionOptions& options, const sim::Scenario& world,
                          const MissionProgress& progress, const std::atomic<bool>* operator_stop,
                          const CycleCallback& on_cycle) {
  const std::string problem = options.validate();
  FLYLOC_CHECK(problem.empty(), problem.c_str());
  FLYLOC_CHECK(!world.targets.empty(), "run_mission: the world needs a target");
  Mission m(vehicle, options, world, progress, operator_stop, on_cycle);
  return m.fly();
}

sim::Scenario paper_world(std::uint64_t seed, double range_m) {
  sim::Scenario s;
  s.name = "mission";
  s.seed = seed;
  sim::TargetOptions t;
  t.id = 1;
  t.motion = sim::TargetMotion::kLinear;
  const double a = 45.0 * kPi / 180.0;
  t.position = Vec3(0, range_m, 0.85);
  t.velocity = 1.4 * Vec3(-std::cos(a), std::sin(a), 0);  // left (west) and away (north)
  t.height_m = 1.7;
  s.targets = {t};
  return s;
}

}  // namespace flyloc::mission
