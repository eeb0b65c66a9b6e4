// flyloc used as an installed library: the smallest program that localizes a target.
//
// A drone's camera saw a target in several frames (a detections file: a box per frame), and the
// telemetry gives the camera's pose at each frame. flyloc::run() turns each box into a bearing from
// the camera centre and fits the target's constant-velocity track to all of them (maximum
// likelihood by default, docs/method.md). The answer is the target's position at the last frame
// used, in the telemetry's local ENU frame (docs/notation.md), with a covariance, or a status that
// says why there is none (unobservable, insufficient). `flyloc localize` does the same with more
// flags and output files (apps/flyloc/cmd_localize.cpp).
//
// Usage: flyloc_consumer CAMERA TELEMETRY DETECTIONS [TARGET_ID]   (files as docs/formats.md)
// Prints one line per target: "target ID frame F position X Y Z sigma S status STATUS", metres,
// S = sqrt(trace) of the position covariance. Exit 2 on bad input, naming the file and line.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "flyloc/core/error.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/telemetry.hpp"
#include "flyloc/pipeline/run.hpp"

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) {
    std::fprintf(stderr, "usage: %s CAMERA TELEMETRY DETECTIONS [TARGET_ID]\n", argv[0]);
    return 2;
  }
  try {
    const flyloc::CameraModel camera = flyloc::io::read_camera_file(argv[1]);
    flyloc::RunConfig config;
    config.camera = &camera;
    config.camera_source = argv[1];
    config.poses.per_frame = flyloc::io::read_telemetry(argv[2]);  // a pose per frame, by frame number
    config.poses.source = argv[2];
    config.detections = flyloc::io::read_detections(argv[3]);
    config.detections_source = argv[3];
    if (argc == 5) config.localize.target = std::stoi(argv[4]);
    if (const std::string problem = config.validate(); !problem.empty()) {
      std::fprintf(stderr, "invalid run configuration: %s\n", problem.c_str());
      return 2;
    }
    const flyloc::RunRecord record = flyloc::run(config);
    for (const flyloc::TargetResult& t : record.result.targets) {
      const flyloc::Estimate& e = t.estimate;
      const flyloc::Vec3& p = e.state.position;
      const double sigma = std::sqrt(e.state.covariance.topLeftCorner<3, 3>().trace());
      std::printf("target %d frame %d position %.6f %.6f %.6f sigma %.6f status %s\n", t.id, e.state.frame,
                  p.x(), p.y(), p.z(), sigma, std::string(flyloc::to_string(e.status)).c_str());
    }
  } catch (const flyloc::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
