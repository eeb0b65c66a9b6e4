#pragma once
/// Frame sources for `localize --video` and `--images` (decoding by OpenCV, kept private).
#include <memory>
#include <string>

#include "flyloc/pipeline/frames.hpp"

namespace flyloc::io {

/// A video file: frame numbers first_frame, first_frame + 1, ...; time index / fps of the
/// container (its timestamps when it has no frame rate). Throws InputError if it cannot be opened.
[[nodiscard]] std::unique_ptr<FrameSource> open_video(const std::string& path, int first_frame = 1);

/// Images matching a glob (cv::glob: `dir/*.png`), sorted by name. The frame number is the last
/// run of digits in the file name (frame_000012.png -> 12), else first_frame + index; time is
/// index / fps. Throws InputError if nothing matches or an image cannot be read.
[[nodiscard]] std::unique_ptr<FrameSource> open_images(const std::string& pattern, double fps = 5.0,
                                                       int first_frame = 1);

/// Writes an image (PNG/JPEG by extension) atomically; throws InputError on failure.
void write_image(const std::string& path, const ImageBGR& image);

}  // namespace flyloc::io
