#pragma once
/// Frame sources for `localize --video` and `--images` (decoding by OpenCV, kept private).
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "flyloc/core/frame.hpp"
#include "flyloc/core/telemetry_streams.hpp"

namespace flyloc::io {

/// Frames a live video holds for a consumer slower than its camera: about 2 s at 30 Hz (the
/// RunSession's kMaxWaitingFrames), 180 MB at 720p.
inline constexpr int kLiveQueueFrames = 64;

/// A video as OpenCV's VideoCapture opens it: a file, a camera device (an index "0" or a path
/// "/dev/video0") or a stream URL ("rtsp://host/path", "http://...", "udp://@:5000", anything
/// with "://" that FFmpeg reads). Frame numbers first_frame, first_frame + 1, ...; a file's time
/// is index / fps of the container (its timestamps when it has no frame rate), a live source's
/// the capture clock (steady, 0 at its first frame), and only a file has a count. A live source is
/// read on its own thread from the first next() on, each frame stamped when grabbed; up to
/// live_queue_frames wait for the consumer, and past that the oldest is dropped (dropped() counts
/// them; their frame numbers are skipped). Throws InputError naming it if it cannot be opened or
/// gives no frame.
[[nodiscard]] std::unique_ptr<FrameSource> open_video(const std::string& path, int first_frame = 1,
                                                      int live_queue_frames = kLiveQueueFrames);
/// True for what open_video reads as a live source (a device or a URL): it cannot be read twice.
[[nodiscard]] bool is_live_video(const std::string& name);

/// The regular files a POSIX glob pattern matches (glob(3): `*`, `?`, `[...]`, as the shell),
/// sorted by name; a pattern without wildcards names one file. Every `--images` goes through
/// this. Throws InputError(source, 0, "", "no file matches '...'") when nothing matches.
[[nodiscard]] std::vector<std::string> glob_files(const std::string& pattern, const std::string& source);

struct NumberedFile {
  std::string path;
  int frame = 0;
};

/// The files of glob_files() in frame order. The frame number is the last run of digits in the
/// file's name (f_1.png .. f_40.png, frame_000012.png -> 12), so the order is numeric, not
/// textual; when no name has digits, the files are numbered first_frame, first_frame + 1, ... in
/// name order. Throws InputError naming the files when two share a frame number, when only some
/// names carry one, or when a number does not fit a frame number.
[[nodiscard]] std::vector<NumberedFile> image_sequence(const std::string& pattern, const std::string& source,
                                                       int first_frame = 1);

/// The images' rate when no times are given (the CLI's --fps default, Python's).
inline constexpr double kDefaultImagesFps = 5.0;

/// Images of image_sequence() as frames; time is index / fps. Throws InputError as
/// image_sequence(), or when an image cannot be read.
[[nodiscard]] std::unique_ptr<FrameSource> open_images(const std::string& pattern, double fps = kDefaultImagesFps,
                                                       int first_frame = 1);

/// Images of image_sequence() as frames, each at its frame number's time in `times` (a frames file,
/// io/telemetry.hpp read_frame_times). Throws InputError naming `times_source` for an image whose
/// frame has no time, and as the other open_images.
[[nodiscard]] std::unique_ptr<FrameSource> open_images(const std::string& pattern, std::span<const FrameTime> times,
                                                       const std::string& times_source);

/// Writes an image (PNG/JPEG by extension) atomically; throws InputError on failure.
void write_image(const std::string& path, const ImageBGR& image);

}  // namespace flyloc::io
