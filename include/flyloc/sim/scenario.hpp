#pragma once
/// Measurement-level simulator: a quadrotor flight pattern, target motions, and the detections a
/// camera would report (pixel noise, dropouts, false detections, field of view, optional pose
/// noise).
/// Conventions: docs/notation.md; model and presets: docs/simulator.md.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "flyloc/core/records.hpp"
#include "flyloc/geometry/camera.hpp"

namespace flyloc::sim {

enum class FlightPattern {
  kAccelerate,  ///< from hover: v(t) = v_max (1 - exp(-t / tau)) (the paper's pattern)
  kConstant,    ///< constant speed v_max from the first image (depth-ambiguous on purpose)
  kSine,        ///< speed v_max/2 (1 - cos(2 pi t / period)): always accelerating (paper sec. 7.1)
  kHover,       ///< no motion
};

/// Flight direction as seen from the camera: core/records.hpp's FlightSide.
using Side = FlightSide;

/// Wind (paper sec. 7.2; docs/simulator.md sec. 2.1). The drone flies its pattern relative to the
/// air, so the wind carries it: its ground position gains the integral of the wind velocity since
/// the first image. Steady wind stretches (tail) or shrinks (head) the distances flown; gusts, a
/// seeded random velocity with an exponential autocorrelation, make every flight differ.
struct WindOptions {
  Vec3 steady_mps = Vec3::Zero();  ///< steady wind velocity, ENU m/s (z ignored)
  double gust_sigma_mps = 0.0;     ///< std dev of the gust velocity, per horizontal axis, m/s
  double gust_time_s = 2.0;        ///< correlation time of the gusts, s
  std::uint64_t seed = 1;          ///< the gust realisation

  [[nodiscard]] bool calm() const { return steady_mps.head<2>().isZero() && gust_sigma_mps == 0; }
  [[nodiscard]] std::string validate() const;  ///< like FlightOptions::validate
};

inline constexpr int kGustModes = 32;

/// A flight's wind with its gust modes drawn once, for evaluating it at many times. Gusts are a
/// sum of kGustModes random-phase cosines whose frequencies are drawn from the exponential
/// autocorrelation's (Lorentzian) spectrum; their integral is closed-form.
class WindField {
 public:
  explicit WindField(const WindOptions& wind);
  /// Horizontal drift the wind adds to the camera position at time t (>= 0) since the first
  /// image, ENU m (z = 0). Continuous in t, deterministic for the options.
  [[nodiscard]] Vec3 drift(double t_s) const;
  /// Wind velocity (steady + gust) at time t, ENU m/s.
  [[nodiscard]] Vec3 velocity(double t_s) const;

 private:
  struct Mode {
    double omega, phase;
  };
  Vec3 steady_;
  double amplitude_ = 0;
  std::array<std::array<Mode, kGustModes>, 2> modes_{};  // per horizontal axis
};

/// WindField(wind).drift(t) and .velocity(t), for a single time.
[[nodiscard]] Vec3 wind_drift(const WindOptions& wind, double t_s);
[[nodiscard]] Vec3 wind_velocity(const WindOptions& wind, double t_s);

struct FlightOptions {
  FlightPattern pattern = FlightPattern::kAccelerate;
  int num_frames = 40;
  int first_frame = 1;
  double frame_interval_s = 0.2;
  /// Paper profile: tau = 2 s and v_max scaled so that 40 frames cover 15.5 m (v_max = 2.654 m/s).
  double max_speed_mps = 2.6537;
  double time_constant_s = 2.0;   ///< tau of kAccelerate; also the linear-drag time constant
  double sine_period_s = 4.0;
  Side direction = Side::kLeft;
  Vec3 start_position = Vec3(0, 0, 1.5);  ///< camera centre at the first image, ENU m
  /// Vertical speed of the camera centre, m/s (negative: descending): z gains climb_rate_mps * t.
  double climb_rate_mps = 0.0;
  double camera_yaw_deg = 0.0;    ///< heading of the optical axis, clockwise from north
  double camera_pitch_deg = 0.0;  ///< elevation of the optical axis
  /// false: the camera rolls with the airframe (bank angle atan((a + v / tau) / g)) in a sideways
  /// flight. Forward and backward flights never roll the camera (the gimbal takes up the pitch).
  bool stabilised = false;
  WindOptions wind{};  ///< calm by default

  /// Empty when valid; else a sentence that starts with the field's scenario-JSON key, relative
  /// to this struct ("num_frames must be at least 2"). Scenario::validate adds the path.
  [[nodiscard]] std::string validate() const;
};

/// True camera poses of the flight, one per frame (frames first_frame.., times 0, dt, ...).
[[nodiscard]] std::vector<CameraSample> simulate_flight(const FlightOptions& flight);

/// True camera pose at any time t >= 0 (wind drift included); `frame` is the nearest frame
/// number (for samples between frames, e.g. telemetry streams at their own rates).
[[nodiscard]] CameraSample camera_pose_at(const FlightOptions& flight, double t_s);

// The pieces of the flight model (docs/simulator.md sec. 2), exposed for presets and tests.

inline constexpr double kGravity = 9.80665;  ///< standard gravity, m/s^2
inline constexpr int kMaxFrames = 1'000'000;  ///< FlightOptions::validate's cap on num_frames

/// Time of a frame: (frame - first_frame) * frame_interval_s.
[[nodiscard]] double frame_time(const FlightOptions& flight, int frame);
/// Distance s(t) flown along the flight line since the first image, m (>= 0).
[[nodiscard]] double flight_distance(const FlightOptions& flight, double t_s);
/// Speed ds/dt, m/s.
[[nodiscard]] double flight_speed(const FlightOptions& flight, double t_s);
/// Unit flight direction in ENU: horizontal, -r0 (kLeft), +r0 (kRight), +f0 (kForward) or -f0
/// (kBackward), where r0 = (cos yaw, -sin yaw, 0) is the camera's right vector at zero roll and
/// f0 = (sin yaw, cos yaw, 0) the horizontal heading of its optical axis (defined at any pitch).
/// The climb (climb_rate_mps) is not part of it.
[[nodiscard]] Vec3 flight_direction(const FlightOptions& flight);
/// Signed airframe tilt phi = atan((a + v / tau) / g), rad: positive leans toward the flight
/// direction (a bank for sideways flight, a nose-down pitch for forward flight). The camera roll
/// is -phi for kLeft, +phi for kRight, 0 when stabilised and 0 for kForward and kBackward.
[[nodiscard]] double bank_angle(const FlightOptions& flight, double t_s);

enum class TargetMotion {
  kStationary,
  kLinear,   ///< constant velocity
  kCurved,   ///< constant speed, constant turn rate (horizontal)
  kErratic,  ///< velocity follows a seeded random walk (Ornstein-Uhlenbeck) around `velocity`
};

/// Correlation time T_c of a kErratic target's velocity deviation, s.
inline constexpr double kErraticCorrelationTime = 2.0;

struct TargetOptions {
  int id = 1;
  TargetMotion motion = TargetMotion::kLinear;
  Vec3 position = Vec3::Zero();   ///< target centre (the point the box centre images) at reference_time_s
  Vec3 velocity = Vec3::Zero();   ///< at reference_time_s
  double reference_time_s = 0.0;
  double turn_rate_deg_s = 0.0;   ///< kCurved; positive turns counter-clockwise seen from above
  /// kCurved: the target turns only while turn_start_s <= t <= turn_end_s and moves straight
  /// (constant velocity) before and after; absent: from and to any time (a turn throughout).
  std::optional<double> turn_start_s{}, turn_end_s{};
  /// kErratic: std dev of the random (mean-reverting) acceleration; the horizontal velocity
  /// deviation then has std dev erratic_accel_mps2 * kErraticCorrelationTime per axis.
  double erratic_accel_mps2 = 0.5;
  double height_m = 1.7;          ///< physical size, for the box
  double width_m = 0.6;

  [[nodiscard]] std::string validate() const;  ///< like FlightOptions::validate
};

struct MeasurementOptions {
  double pixel_sigma = 3.0;          ///< std dev of the box-centre noise, px (each axis)
  double box_size_sigma = 0.0;       ///< relative std dev of box width/height
  double dropout_probability = 0.0;  ///< chance that a visible target is not detected
  /// Chance that a detection (after field of view and dropout) is replaced by a false box: same
  /// id and size, centre uniform over the positions where the box lies inside the image.
  double false_detection_probability = 0.0;
  bool field_of_view = true;         ///< drop detections whose box is not entirely in the image
  double position_noise_m = 0.0;     ///< std dev added to the reported camera positions
  double attitude_noise_deg = 0.0;   ///< std dev of a random rotation added to reported attitude
  /// The box's top and bottom rows get independent noise pixel_sigma each (the upright model's
  /// noise, docs/math.md sec. 11.3) instead of sharing the centre's: its row is then their mean.
  bool edge_noise = false;

  [[nodiscard]] std::string validate() const;  ///< like FlightOptions::validate
};

struct Scenario {
  std::string name = "custom";
  CameraModel camera = CameraModel::paper(1280, 720, 516.49);
  FlightOptions flight;
  std::vector<TargetOptions> targets;
  MeasurementOptions measurement;
  std::uint64_t seed = 1;
  std::optional<Geodetic> origin;  ///< ties the ENU world to WGS84 (telemetry gets lat/lon too)

  /// Empty when valid; else a sentence that starts with the field's path in the scenario JSON,
  /// then a space: "flight.num_frames must be at least 2", "targets[1].id must be unique ...",
  /// "camera.image_width must be ...". Also checks ids >= 1 and unique, and the origin's range.
  [[nodiscard]] std::string validate() const;
};

struct SimulationOutput {
  CameraModel camera;
  Telemetry telemetry;       ///< reported poses (with pose noise, if any)
  Telemetry true_telemetry;  ///< true poses
  std::vector<Detection> detections;  ///< sorted by frame then id
  std::vector<TruthRow> truth;        ///< every target at every frame (visible or not)
  /// (frame, id) of every detection whose box is a false one (false_detection_probability),
  /// sorted; each is also in `detections`.
  std::vector<std::pair<int, int>> false_detections;
};

/// Deterministic for a given scenario (seed included); the random draws and their order are in
/// docs/simulator.md sec. 5. Requires scenario.validate() to be empty (checked: aborts otherwise).
[[nodiscard]] SimulationOutput simulate(const Scenario& scenario);

/// Truth of every target at every frame (what simulate() puts in `truth`), sorted by frame then id.
[[nodiscard]] std::vector<TruthRow> simulate_truth(const Scenario& scenario);

/// The paper's geometry (docs/math.md §1): camera looks north, flies left (west);
/// the target moves at `direction_deg` from the flight line, left and away (or toward), and is
/// straight ahead of the camera at `depth_m` at frame `ahead_frame`.
struct PaperPreset {
  double direction_deg = 45.0;
  double depth_m = 10.0;
  double speed_mps = 1.4;
  bool toward = false;
  int ahead_frame = 21;
  bool brief_profile = false;  ///< true: the AR.Drone's 11.11 m/s with tau = 2 s
  double target_height_m = 1.5;  ///< height of the target centre (1.5 m = camera height: level)

  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};
[[nodiscard]] Scenario paper_scenario(const PaperPreset& preset);

/// A stationary target straight ahead at `depth_m` at the first image (Tables 7-8).
[[nodiscard]] Scenario stationary_scenario(double depth_m);

/// Named presets (docs/simulator.md sec. 7): "paper" (45 deg, 10 m, 1.4 m/s), "paper-0",
/// "paper-30", "paper-45", "paper-60", "paper-90", "stationary", "constant-speed"
/// (depth-ambiguous), "sine", "curved", "erratic", "two-targets", "forward-accelerating",
/// "descending", "false-detections". Empty if the name is unknown.
[[nodiscard]] std::optional<Scenario> preset(const std::string& name);
[[nodiscard]] std::vector<std::string> preset_names();

}  // namespace flyloc::sim
