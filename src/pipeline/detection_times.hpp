#pragma once
// Internal to pipeline: the frame times run() and run_live() push detections at.
#include <vector>

#include "flyloc/pipeline/run.hpp"

namespace flyloc::detail {

/// Each detection's frame, and at_frame's, with its time: from the configuration's fps (and first
/// frame time) or its frame_times. Throws InputError naming the detection's file and line (or the
/// at_frame field) for a frame the frame times do not list.
[[nodiscard]] std::vector<FrameTime> detection_times(const RunConfig& c);

}  // namespace flyloc::detail
