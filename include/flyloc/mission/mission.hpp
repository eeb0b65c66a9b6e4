#pragma once
/// The paper's mission loop (issue #11; docs/mission.md): take-off, hover until stable, then per
/// cycle a manoeuvre flown while the burst is taken (accelerating sideways across the line of
/// sight, paper sec. 3.2.2; the sine pattern of sec. 7.1; or a constant-speed pass, the
/// depth-ambiguous case of sec. 3.4), localize, reposition; after the last cycle, land. An
/// observability advisor picks each manoeuvre by the Cramér-Rao bound its burst would give
/// (estimation/crlb.hpp). Safety: altitude, distance-from-home and geofence limits on every
/// setpoint; a lost link or an operator stop ends commanding within one control step.
///
/// The camera is simulated: each frame is rendered (render/renderer.hpp) at the camera pose the
/// vehicle reports, or at measurement level the true target is projected into a noisy box. No
/// printing and no file I/O here; the CLI (flyloc mission --sim) writes the record.
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/frame.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/core/result.hpp"
#include "flyloc/estimation/observation.hpp"
#include "flyloc/pipeline/run.hpp"
#include "flyloc/sim/scenario.hpp"
#include "flyloc/vehicle/mount.hpp"
#include "flyloc/vehicle/vehicle.hpp"

namespace flyloc::mission {

/// How the vehicle flies during a burst (docs/mission.md, "Manoeuvres"). All start from hover.
enum class Pattern {
  kAccelerate,  ///< step setpoint v_max sideways: v(t) = v_max (1 - exp(-t / tau)) (paper sec. 3.2.2)
  kSine,        ///< speed v_max / 2 (1 - cos(2 pi t / T)), always accelerating (paper sec. 7.1)
  kConstant,    ///< run-up of constant_runup_s, then the burst at (nearly) constant speed v_max
};
[[nodiscard]] std::string to_string(Pattern p);

/// A manoeuvre: a pattern flown left or right across the line of sight to the target (FlightSide
/// kLeft / kRight as seen from the camera).
struct Manoeuvre {
  Pattern pattern = Pattern::kAccelerate;
  FlightSide side = FlightSide::kLeft;
  [[nodiscard]] std::string name() const;  ///< "accelerate-left", "sine-right", ...
};

/// One polygon of a geofence, ENU m (x east, y north): its outer ring and its holes, each a ring of
/// vertices in order without repeating the first. Allowed: inside the outer ring and outside
/// every hole.
struct FencePolygon {
  std::vector<Vec2> outer;
  std::vector<std::vector<Vec2>> holes;
};

/// Limits checked before every setpoint (docs/mission.md, "Safety"). The geofence is a circle,
/// and also polygons when they are given.
struct SafetyLimits {
  double max_altitude_m = 30;        ///< above the take-off point
  double max_distance_m = 250;       ///< horizontal distance from home (the take-off point)
  Vec2 geofence_center = Vec2::Zero();  ///< ENU m
  double geofence_radius_m = 300;
  /// A polygon geofence; empty: none. The allowed region is the union of the polygons (each minus
  /// its holes), and holds the take-off point (fence_problem).
  std::vector<FencePolygon> geofence_polygons;
  /// The setpoint is limited where the position the vehicle would reach by stopping from its
  /// current velocity (p + v tau) crosses a limit: its outward part is removed.
  double lookahead_s = 2.0;
  /// Farther than this past a limit (wind, overshoot) the mission stops: failsafe.
  double breach_margin_m = 5.0;
};

struct MissionOptions {
  int cycles = 3;
  double takeoff_altitude_m = 1.5;   ///< the paper's camera height (level with a pedestrian)
  int burst_frames = 40;             ///< the paper's 40 images ...
  double frame_interval_s = 0.2;     ///< ... at 200 ms
  double control_interval_s = 0.05;  ///< setpoints, safety checks and the flight log at this step
  Pattern pattern = Pattern::kAccelerate;  ///< without the advisor: every cycle flies this, to the left
  double pattern_speed_mps = 2.6537;       ///< v_max (the paper's profile: 15.5 m in 40 frames)
  double sine_period_s = 4.0;
  double constant_runup_s = 8.0;           ///< kConstant: 4 tau of run-up before the first frame
  double vehicle_tau_s = 2.0;              ///< the planner's model of the velocity response
  vehicle::CameraMount mount{};
  /// Hover is stable once the speed stayed below stable_speed_mps for stable_time_s.
  double stable_speed_mps = 0.1;
  double stable_time_s = 1.0;
  double stable_timeout_s = 30;
  /// Reposition: to reposition_range_m from the target's predicted position, along the current
  /// line of sight, at up to reposition_speed_mps; done within reposition_tolerance_m.
  double reposition_range_m = 10;  ///< the paper's 10 m
  double reposition_speed_mps = 4;
  double reposition_tolerance_m = 1.0;
  double reposition_timeout_s = 40;
  /// The advisor's first guess before any estimate: the target straight ahead of the take-off
  /// heading at this range, at the camera's height, standing still.
  double first_guess_range_m = 12;
  SafetyLimits limits{};
  vehicle::Failsafe failsafe = vehicle::Failsafe::kHold;
  double failsafe_observe_s = 10;  ///< after a failsafe the vehicle is only logged, this long
  /// After the land command, the vehicle must say it is on the ground (VehicleState::landed)
  /// within this long, or the mission ends aborted (the vehicle left landing).
  double land_timeout_s = 60;
  bool advisor = true;
  /// true: no pixels; detections simulated from the vehicle's poses with pixel_sigma noise.
  bool measurement_level = false;
  /// Rendered frames: render, detect and track each frame on a worker thread (mission/worker.hpp)
  /// while the loop keeps commanding; at a burst's end the loop waits for it (hovering where the
  /// vehicle runs in real time) before it localizes. A real-time vehicle (Vehicle::real_time())
  /// always gets the worker; this turns it on for a simulated one too. Same record either way.
  bool camera_worker = false;
  double pixel_sigma = 3.0;  ///< measurement level: the box-centre noise; both: what localize assumes
  std::uint64_t seed = 1;
  double max_mission_time_s = 600;  ///< the target's truth is simulated over this horizon

  /// Empty when valid; else a sentence that starts with the field's name ("cycles must be ...",
  /// "limits.max_altitude_m ...").
  [[nodiscard]] std::string validate() const;
};

/// One candidate the advisor weighed: the predicted position bound's trace, m^2 (infinite where
/// the information is singular: the constant-speed pass).
struct CandidateScore {
  Manoeuvre manoeuvre;
  double position_trace_m2 = std::numeric_limits<double>::infinity();
};

struct CycleRecord {
  int index = 0;  ///< 1-based
  Manoeuvre manoeuvre;
  std::vector<CandidateScore> candidates;  ///< empty without the advisor
  int first_frame = 0, last_frame = 0;
  double start_time_s = 0, end_time_s = 0;
  /// Pixels: the burst's own run (HOG, tracker, the longest track); absent at measurement level.
  std::optional<RunRecord> burst;
  /// The localization of every burst so far (constant-velocity target; ids renumbered to 1).
  RunRecord record;
  std::optional<TruthRow> truth;  ///< the target's truth at the estimate's reference frame
  std::vector<Frame> sample_frames;  ///< pixels: the burst's first, middle and last frame
};

enum class Phase { kGround, kTakeoff, kStabilise, kRunup, kBurst, kReposition, kLand, kFailsafe };
[[nodiscard]] std::string to_string(Phase p);

/// The vehicle at one control step (flight_log.csv; docs/formats.md).
struct FlightLogRow {
  double time_s = 0;
  Phase phase = Phase::kGround;
  int cycle = 0;   ///< 0 outside cycles
  int frame = 0;   ///< the frame taken at this step, 0 for none
  Vec3 p_world = Vec3::Zero(), v_world = Vec3::Zero();
  double yaw_rad = 0;
  Vec3 v_setpoint = Vec3::Zero();  ///< after the limits; zero when none was sent
  bool armed = false, in_air = false;
  bool limited = false;  ///< a limit changed the setpoint
};

struct MissionEvent {
  double time_s = 0;
  std::string kind;     ///< "armed", "takeoff", "stable", "cycle_start", "burst_end", "localized", "land", ...
  std::string message;  ///< safe to show a user
};

enum class Outcome {
  kCompleted,  ///< every cycle flown, landed
  kFailsafe,   ///< link lost, operator stop or a limit breached: commanding stopped, failsafe applied
  kAborted,    ///< a command was refused or timed out (message says which); the vehicle was told to hold,
               ///< except when no touch-down was reported after landing (land_timeout_s): left landing
};
[[nodiscard]] std::string to_string(Outcome o);

struct MissionRecord {
  Outcome outcome = Outcome::kAborted;
  std::string message;
  CameraModel camera;
  std::vector<CycleRecord> cycles;
  Telemetry telemetry;              ///< every frame's camera pose as the vehicle reported it
  std::vector<Detection> detections;  ///< every burst's target detections, id 1
  std::vector<TruthRow> truth;      ///< the target's truth at every frame (truth.csv)
  std::vector<FlightLogRow> log;
  std::vector<MissionEvent> events;
  LocalizeResult result;            ///< the last cycle's (empty targets when none ran)
};

/// The camera centres (and level poses yawed at the target guess) of a manoeuvre flown from
/// hover at `start` (the planner's first-order model, calm air), one per frame of the burst.
/// `guess` is where the target is believed to be (its position_at(t) is tracked by the yaw).
[[nodiscard]] std::vector<CameraSample> predict_burst(const MissionOptions& options, const Manoeuvre& m,
                                                      const Vec3& start, double t_start_s, const TargetState& guess,
                                                      int first_frame);

/// The advisor (docs/mission.md, "The observability advisor"): each candidate's burst predicted
/// from hover at `start`, its observations (frames where the guess projects into the image) added
/// to `past`, scored by the trace of the position block of crlb() at the guess at the burst's
/// last frame. Sorted as given; the chosen one is the smallest (ties: the first).
[[nodiscard]] std::vector<CandidateScore> score_candidates(const MissionOptions& options, const CameraModel& camera,
                                                           const std::vector<Manoeuvre>& candidates,
                                                           const Vec3& start, double t_start_s,
                                                           const TargetState& guess,
                                                           const std::vector<Observation>& past);
/// Unit horizontal direction of `side` across the line of sight from `camera` to `target` (left:
/// counter-clockwise of the line of sight seen from above).
[[nodiscard]] Vec3 across_line_of_sight(const Vec3& camera, const Vec3& target, FlightSide side);

/// The candidates the advisor weighs: accelerate, sine and constant, each left and right.
[[nodiscard]] std::vector<Manoeuvre> advisor_candidates();

/// The sideways velocity setpoint of a manoeuvre at time t since its first frame (t < 0: the
/// run-up of kConstant), ENU m/s, for the horizontal unit flight direction `dir`.
[[nodiscard]] Vec3 pattern_setpoint(const MissionOptions& options, Pattern p, double t_s, const Vec3& dir);

struct LimitedSetpoint {
  vehicle::VelocitySetpoint setpoint;
  std::string limit;    ///< the field of the limit that changed it ("max_altitude_m"), empty: none
  std::string breach;   ///< the limit the vehicle is past by more than breach_margin_m, empty: none
};
/// Whether q lies inside the polygon (even-odd rule; a point on an edge may count either way).
[[nodiscard]] bool inside_polygon(const std::vector<Vec2>& polygon, const Vec2& q);
/// Empty when the ring can bound a geofence, else a sentence (at least 3 finite vertices, a
/// non-zero area, no edge meeting another but its neighbours).
[[nodiscard]] std::string ring_problem(const std::vector<Vec2>& ring);
/// ring_problem, and `home` inside the polygon.
[[nodiscard]] std::string polygon_problem(const std::vector<Vec2>& polygon, const Vec2& home = Vec2::Zero());
/// Empty when `p` can be one polygon of a geofence, else a sentence: each ring's ring_problem,
/// every hole inside the outer ring (no edges meeting), no two holes meeting or nested. `ring`, if
/// given, receives the ring the sentence is about (0: the outer, k: hole k), -1 when empty.
[[nodiscard]] std::string fence_polygon_problem(const FencePolygon& p, int* ring = nullptr);
/// Whether q lies in the allowed region: inside some polygon's outer ring and outside its holes.
[[nodiscard]] bool inside_fence(const std::vector<FencePolygon>& fence, const Vec2& q);
/// Empty when the fence is valid around `home`: every polygon's fence_polygon_problem ("polygon 1
/// ring 2: ..."), and home inside the allowed region.
[[nodiscard]] std::string fence_problem(const std::vector<FencePolygon>& fence, const Vec2& home = Vec2::Zero());

/// The setpoint with its outward part removed at each limit the stopping point p + v lookahead
/// crosses, and an inward push (1 m/s) where the vehicle is already past one. For the polygons the
/// outward direction is from the boundary point nearest the stopping point (the vehicle when it
/// is outside) toward it; a hole's ring is boundary like an outer one.
[[nodiscard]] LimitedSetpoint apply_limits(const vehicle::VehicleState& state,
                                           const vehicle::VelocitySetpoint& setpoint, const SafetyLimits& limits);

/// progress(stage, done, total): stage "cycle k: burst" (frames) or "cycle k: localize" (pixels).
using MissionProgress = std::function<void(const std::string&, int, int)>;
/// Called once per cycle, after its localization (before the reposition): where a caller sends
/// the estimate on (flyloc mission --mavlink: CAMERA_TRACKING_GEO_STATUS). It runs on the
/// mission's thread, so it must be quick: the vehicle is between control steps.
using CycleCallback = std::function<void(const CycleRecord&)>;

/// Flies the mission (docs/mission.md, "The loop") on `vehicle` in the simulated `world` (its
/// first target, put on the ground, is the target; its camera is the drone's; the target's time
/// 0 is the vehicle clock's 0). Requires options.validate() empty and world.targets non-empty
/// (aborts otherwise). `operator_stop`, if set and true, is an operator's stop signal: commanding
/// stops and options.failsafe applies. `on_cycle`, if set, gets each cycle's record once it is
/// localized. Throws what the renderer throws (sprites missing).
[[nodiscard]] MissionRecord run_mission(vehicle::Vehicle& vehicle, const MissionOptions& options,
                                        const sim::Scenario& world, const MissionProgress& progress = {},
                                        const std::atomic<bool>* operator_stop = nullptr,
                                        const CycleCallback& on_cycle = {});

/// The flight log as CSV text (flight_log.csv, docs/formats.md "Flight log"): a header, then one
/// row per control step. Formatting only; the CLI writes the file.
[[nodiscard]] std::string flight_log_csv(const std::vector<FlightLogRow>& log);

/// The world the CLI flies in: the paper's pedestrian (1.4 m/s at 45 deg, left and away) starting
/// `range_m` ahead (north) of the take-off point, the paper's 1280x720 camera; seeded.
[[nodiscard]] sim::Scenario paper_world(std::uint64_t seed, double range_m = 12);

}  // namespace flyloc::mission
