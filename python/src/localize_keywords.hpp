#pragma once
// The keywords localize() and Session() share (bind_localize.cpp), checked as the CLI checks its
// flags: a keyword out of range or without effect raises InputError naming it.
#include <string>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/detection/make_detector.hpp"
#include "flyloc/pipeline/localize.hpp"

namespace flyloc::python {

/// method, pixel_sigma, loss, loss_scale, frames, at_frame, target, max_range_sigma_ratio, the
/// cues (agl_m, size_prior_m, ground_slope_deg) and auto's allowances.
[[nodiscard]] LocalizeOptions localize_options(Kwargs& k);
/// detector, min_height_px, model; with `mot`, detector='mot' replays the keyword detections.
[[nodiscard]] detection::DetectorOptions detector_options(Kwargs& k, bool mot);
/// An error about a configuration field (no file, no line: a target without detections, images
/// that match no file) rethrown as the keyword's, source `fn`; any other rethrown as it is.
[[noreturn]] void as_keyword_error(const InputError& e, const std::string& fn);

}  // namespace flyloc::python
