#pragma once
/// Baseline calibration, the paper's Procedure 1 (Yow & Kim 2020, §3.2.2): the drone flies its
/// pattern parallel to a tiled wall at a known distance; registering the images against the wall
/// gives where the camera was at each image; averaging several runs gives the calibrated
/// baselines (cumulative distance flown since the first image) of baselines.csv.
/// Method, scale, accuracy and limits: docs/calibration.md, "Baseline calibration".
///
/// Model: the optical axis is perpendicular to the wall (camera facing it; roll about the axis
/// is allowed and need not be known). Then the wall's image moves by a similarity (rotation =
/// roll change, scale = change of distance, translation), and the point of the wall on camera
/// n's principal ray, seen in the first image at e_n pixels from the principal point, lies
/// D / f * |e_n| metres from where the first camera looked: the camera moved by D / f * e_n,
/// whatever its roll or its drift towards the wall at image n. The along-track distance is the
/// component along the flight line, the principal direction of all e_n.
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "flyloc/core/image.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/geometry/camera.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::calibration {

struct RegistrationOptions {
  int max_corners = 600;          ///< Shi-Tomasi corners tracked from a keyframe
  double corner_quality = 0.005;  ///< cv::goodFeaturesToTrack qualityLevel
  double min_corner_distance_px = 8;
  int lk_window_px = 21;          ///< pyramidal Lucas-Kanade window side
  int lk_levels = 3;              ///< pyramid levels above the full image
  double forward_backward_px = 0.5;  ///< tracks that do not come back within this are dropped
  double ransac_threshold_px = 1.0;  ///< similarity RANSAC inlier threshold
  int min_inliers = 40;           ///< fewer: the registration fails
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// A 2-D similarity (or affine) warp, image a -> image b: x_b = A x_a + t, pixels.
struct Registration {
  bool ok = false;
  cv::Matx23d warp = cv::Matx23d(1, 0, 0, 0, 1, 0);
  int tracked = 0;  ///< corners that survived Lucas-Kanade and the forward-backward check
  int inliers = 0;  ///< RANSAC inliers of the similarity
  double rms_px = 0;  ///< RMS residual of the inliers
  std::string message;  ///< why it failed; empty when ok
};

/// Registers `image` (8-bit grey) against `key` (8-bit grey, same size): corners of `key`
/// tracked into `image` by pyramidal Lucas-Kanade from the initial guess `predicted` (key ->
/// image), checked forward-backward, then a similarity (rotation, uniform scale, translation;
/// cv::estimateAffinePartial2D) fitted by RANSAC and refined on its inliers, which rejects
/// points off the wall (ground, sky edge). `key_mask` (8-bit, optional, same size) marks the
/// pixels that hold image content in both images: corners, and where they land, must be in it.
/// The initial guess must be within a fraction of a tile of the truth: a repeating pattern
/// registers ambiguously from far away. Failure is data (ok = false, message).
[[nodiscard]] Registration register_images(const cv::Mat& key, const cv::Mat& image,
                                           const cv::Matx23d& predicted,
                                           const RegistrationOptions& options = {},
                                           const cv::Mat& key_mask = cv::Mat());

struct BaselineOptions {
  /// Distance from the camera centre at the first image to the wall plane, m (D). 0: derive it
  /// from tile_width_m and the tile period measured in the first image of each run.
  double wall_distance_m = 0;
  /// Tile period along the wall (tile + one joint), m; 0: unknown. With wall_distance_m it is
  /// only a check (BaselineRun::tile_distance_m).
  double tile_width_m = 0;
  double frame_interval_s = 0.2;  ///< time between images, s (baselines.csv time_s)
  /// A keyframe is replaced by the previous image when the current image's principal point
  /// moves farther than this fraction of the image width from the keyframe's.
  double keyframe_shift_fraction = 0.35;
  RegistrationOptions registration;
  /// Called after each image registered: (images done, images in all runs).
  std::function<void(int, int)> progress;
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else names the field
};

/// One image sequence of the wall, in flight order.
struct WallSequence {
  std::string source;               ///< for messages (the glob or folder)
  std::vector<std::string> paths;   ///< one per image (may be empty for in-memory images)
  std::vector<int> frames;          ///< frame number of each image
  std::vector<ImageBGR> images;     ///< the pixels; read_wall_sequence fills them
};

/// Reads the images (any format OpenCV reads), sorted as given. The frame number is the last run
/// of digits in the file name (frame_000012.png -> 12) when every name has one and they
/// increase; else 1, 2, ... Throws InputError naming `source` when there is no image, and the
/// file when one cannot be read.
[[nodiscard]] WallSequence read_wall_sequence(const std::vector<std::string>& paths,
                                              const std::string& source);

struct FrameMeasurement {
  int frame = 0;
  bool ok = false;
  double e_x_px = 0, e_y_px = 0;  ///< this image's principal point in the first image, minus it
  double displacement_m = 0;      ///< along the flight line since the first image (NaN if !ok)
  double cross_track_m = 0;       ///< across it (in the wall plane), m
  /// Camera roll (core/rotation.hpp convention), deg: the first image's from the tilt of the
  /// flight line in it (the drone flies level), the others' from the registration's rotation.
  double roll_deg = 0;
  int keyframe = 0;               ///< frame number of the keyframe it was registered against
  int inliers = 0;
  double rms_px = 0;
  std::string message;            ///< why registration failed; empty when ok
};

struct BaselineRun {
  std::string source;
  std::vector<FrameMeasurement> frames;  ///< one per image, first = the reference (0 m)
  std::vector<int> failed_frames;
  double wall_distance_m = 0;    ///< D used for the scale
  double tile_period_px = 0;     ///< measured tile period in the first image (0: not measured)
  double tile_distance_m = 0;    ///< D implied by tile_width_m and tile_period_px (0: none)
  double flight_angle_deg = 0;   ///< flight line's direction in the first image, from +u, deg
  double cross_track_rms_m = 0;  ///< RMS distance of the camera from the fitted flight line
  int keyframes = 0;
};

struct BaselineCalibration {
  std::vector<BaselineRun> runs;
  std::vector<int> frames;          ///< frame numbers of the averaged baselines
  std::vector<double> time_s;       ///< (index) * frame_interval_s
  std::vector<double> baseline_m;   ///< mean over the runs, made non-decreasing (below)
  std::vector<double> mean_m;       ///< plain mean over the runs that registered the image
  std::vector<double> spread_m;     ///< run-to-run standard deviation (0 with one run)
  std::vector<double> roll_deg;     ///< mean camera roll over the runs that registered the image
  std::vector<int> runs_used;       ///< runs that registered the image
  int monotone_adjusted = 0;        ///< images whose mean was changed to make it non-decreasing

  /// Telemetry whose baselines_to_csv is this calibration: a camera looking north at (-b, 0, 0)
  /// (kLeft) or (+b, 0, 0) (kRight), rolled by roll_deg, as io::read_baselines reads it back.
  [[nodiscard]] Telemetry telemetry(sim::Side direction = sim::Side::kLeft) const;
};

/// Measures one run: registration of every image against a keyframe (the first image, then the
/// previous image whenever the shift passes keyframe_shift_fraction), chained to the first
/// image; then the scale D / f and the flight line. Images must match the camera's size; the
/// camera's distortion is removed first, and fx != fy is resampled to square pixels. A failed
/// image is marked and the next one registered against the last good one. Throws InputError
/// naming the file for an image of the wrong size, `source` when the run has fewer than 2
/// images or the second one already fails, and "tile_width_m" when the tile period is needed
/// and cannot be measured.
[[nodiscard]] BaselineRun measure_run(const WallSequence& sequence, const CameraModel& camera,
                                      const BaselineOptions& options);

/// Procedure 1 over several runs: measure_run for each, then the mean per image index over the
/// runs that registered it (the paper averages 5), projected onto non-decreasing sequences
/// (pool-adjacent-violators, least squares). Frame numbers are the first run's. Throws
/// InputError for invalid options ("options"), no runs, runs of different lengths, and an image
/// index that no run registered (naming the first run's file).
[[nodiscard]] BaselineCalibration calibrate_baselines(const std::vector<WallSequence>& runs,
                                                      const CameraModel& camera,
                                                      const BaselineOptions& options);

/// Human-readable summary: per run (D, flight angle, keyframes, failed frames) and per image
/// (mean, spread, per-run displacement).
[[nodiscard]] std::string baseline_report(const BaselineCalibration& calibration);

/// Tile period along direction `angle_deg` (from +u) in an 8-bit grey image, px: the first
/// autocorrelation peak past the central lobe, refined over as many periods as fit. 0 when no
/// periodicity shows. Used by measure_run for the tile-size scale.
[[nodiscard]] double tile_period_px(const cv::Mat& grey, double angle_deg, double min_period_px = 6);

}  // namespace flyloc::calibration
