#pragma once
/// The truth of a labelled case (docs/formats.md, "Labelled cases (eval cases)"): truth.json,
/// schema "flyloc.case-truth/1" or the dev set's "flyloc.kitti-truth/1" (the same fields; its
/// others are ignored). One target per case: its world position per frame, and labels that
/// `flyloc eval cases` groups the results by.
#include <optional>
#include <string>
#include <vector>

#include "flyloc/core/types.hpp"

namespace flyloc::io {

inline constexpr const char* kCaseTruthSchema = "flyloc.case-truth/1";
inline constexpr const char* kKittiTruthSchema = "flyloc.kitti-truth/1";

/// The target at one frame (world ENU frame, the frame numbers of the case's telemetry).
struct CaseTruthFrame {
  int frame = 0;
  Vec3 position = Vec3::Zero();         ///< position_m: p_world_target, the object's centre, m
  std::optional<Vec3> velocity;         ///< velocity_mps: v_world_target, m/s
  std::optional<Vec3> camera_position;  ///< camera_m: the camera centre the labeller used, m
};

struct CaseTruth {
  std::string schema;
  std::optional<int> target_id;        ///< target_id: the detections' id the truth is for
  std::optional<std::string> object_class;  ///< class, e.g. "Car"
  std::optional<std::string> pool;     ///< pool: a free-form group name, e.g. "moving_cyclist"
  std::optional<bool> is_static;       ///< static: the target stands still in the window
  std::optional<int> window_frames;    ///< window_frames: the number of frames of the window
  std::optional<bool> manoeuvre;       ///< ego.manoeuvre: the camera turned or changed speed
  std::optional<double> ego_path_length_m;  ///< ego.path_length_m: how far the camera moved, m
  /// dimensions_hwl_m: the object's height, width and length, m (each > 0)
  std::optional<Vec3> dimensions_hwl_m;
  std::vector<CaseTruthFrame> frames;  ///< as in the file; frame numbers unique

  /// The entry of a frame, or nullptr.
  [[nodiscard]] const CaseTruthFrame* find(int frame) const;
};

/// Parses truth.json text. Unknown keys are ignored (the dev set carries many more); a key
/// flyloc reads must have its documented type (null counts as absent for the optional ones).
/// Throws InputError(source_name, line, key path, ...) naming the key, e.g.
/// "frames[3].position_m", for invalid JSON, an unknown schema, a missing `frames`, `frame` or
/// `position_m`, a value of the wrong type or not finite, and a frame given twice.
[[nodiscard]] CaseTruth parse_case_truth(const std::string& text, const std::string& source_name);

/// Reads and parses a truth.json file; throws InputError naming the file as parse_case_truth,
/// or "cannot read" when it is missing or unreadable.
[[nodiscard]] CaseTruth read_case_truth(const std::string& path);

}  // namespace flyloc::io
