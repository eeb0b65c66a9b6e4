#pragma once
/// Camera intrinsics files (docs/formats.md): OpenCV FileStorage YAML as OpenCV's calibration
/// tools write it (image_width, image_height, camera_matrix, distortion_coefficients), or the
/// paper's single constant (image_width, image_height, R_px).
#include <string>

#include "flyloc/geometry/camera.hpp"

namespace flyloc::io {

/// Reads a camera file; camera_matrix wins over R_px when both are given. Throws InputError
/// naming the file and key on a missing file, a syntax error, a missing or malformed key, a
/// camera_matrix with skew or not of the form [fx 0 cx; 0 fy cy; 0 0 1], or an invalid camera.
[[nodiscard]] CameraModel read_camera_file(const std::string& path);

/// The OpenCV form (camera_matrix 3x3; distortion_coefficients Nx1 when non-empty) as text.
[[nodiscard]] std::string camera_to_yaml(const CameraModel& camera);
/// Writes camera_to_yaml atomically (atomic_file.hpp).
void write_camera_file(const std::string& path, const CameraModel& camera);

}  // namespace flyloc::io
