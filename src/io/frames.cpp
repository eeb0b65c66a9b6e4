#include "flyloc/io/frames.hpp"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <filesystem>
#include <map>
#include <fmt/format.h>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flyloc/core/error.hpp"
#include "flyloc/io/atomic_file.hpp"

namespace flyloc::io {
namespace {

ImageBGR to_image(const cv::Mat& m) {
  cv::Mat bgr;
  if (m.channels() == 1) {
    cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = m;
  }
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  ImageBGR out(bgr.cols, bgr.rows);
  cv::Mat wrap(bgr.rows, bgr.cols, CV_8UC3, out.data.data());
  bgr.copyTo(wrap);
  return out;
}

// A camera device ("0", "/dev/video0") or a stream URL ("rtsp://...") rather than a file.
enum class VideoKind { kFile, kDevice, kUrl };
VideoKind video_kind(const std::string& name) {
  if (!name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); })) {
    return VideoKind::kDevice;
  }
  if (name.rfind("/dev/", 0) == 0) return VideoKind::kDevice;
  if (name.find("://") != std::string::npos) return VideoKind::kUrl;
  return VideoKind::kFile;
}

class VideoSource : public FrameSource {
 public:
  VideoSource(const std::string& name, int first_frame) : path_(name), first_(first_frame), kind_(video_kind(name)) {
    if (kind_ == VideoKind::kFile && !std::filesystem::exists(name)) {
      throw InputError(name, 0, "", "no such video file");
    }
    // OpenCV's backends print their own warnings for unreadable inputs: our error says it once.
    const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    bool opened = false;
    if (kind_ == VideoKind::kDevice && std::isdigit(static_cast<unsigned char>(name[0]))) {
      int index = 0;
      const auto [p, ec] = std::from_chars(name.data(), name.data() + name.size(), index);
      opened = ec == std::errc() && p == name.data() + name.size() && cap_.open(index, cv::CAP_ANY);
    } else if (kind_ == VideoKind::kDevice) {
      opened = cap_.open(name, cv::CAP_V4L2) || cap_.open(name, cv::CAP_ANY);
    } else {
      opened = cap_.open(name, cv::CAP_FFMPEG) || cap_.open(name, cv::CAP_ANY);
    }
    cv::utils::logging::setLogLevel(level);
    if (!opened || !cap_.isOpened()) {
      throw InputError(name, 0, "",
                       kind_ == VideoKind::kDevice ? "cannot open the camera device"
                       : kind_ == VideoKind::kUrl  ? "cannot open the stream (unreachable, or unknown protocol or codec)"
                                                   : "cannot open the video (unknown format or codec)");
    }
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    if (kind_ == VideoKind::kFile && n > 0) count_ = static_cast<int>(n);
  }
  std::optional<Frame> next() override {
    cv::Mat m;
    if (!cap_.grab()) return end();
    // A live source's frame time is the capture clock's (steady, from its first frame); a file's
    // is its position at the container's rate.
    const auto grabbed = std::chrono::steady_clock::now();
    if (!cap_.retrieve(m) || m.empty()) return end();
    Frame f;
    f.index = index_;
    f.frame = first_ + index_;
    if (kind_ == VideoKind::kFile) {
      const double ms = cap_.get(cv::CAP_PROP_POS_MSEC);
      f.time_s = fps_ > 0 ? index_ / fps_ : ms / 1000.0;
    } else {
      if (index_ == 0) start_ = grabbed;
      f.time_s = std::chrono::duration<double>(grabbed - start_).count();
    }
    f.image = to_image(m);
    ++index_;
    return f;
  }
  std::optional<int> count() const override { return count_; }

 private:
  std::optional<Frame> end() const {
    if (index_ == 0) throw InputError(path_, 0, "", "the video has no readable frames");
    return std::nullopt;
  }

  std::string path_;
  cv::VideoCapture cap_;
  int first_ = 1, index_ = 0;
  VideoKind kind_ = VideoKind::kFile;
  double fps_ = 0;
  std::optional<int> count_;
  std::chrono::steady_clock::time_point start_{};
};

// A live source read on its own thread from the first next() on: each frame is stamped when it is
// grabbed, so a consumer slower than the camera gets late frames with their capture times rather
// than frames that waited in the driver's buffer stamped at its own read. Up to `capacity` frames
// wait; past that the oldest is dropped (counted: its frame number is skipped).
class CapturedVideoSource : public FrameSource {
 public:
  CapturedVideoSource(std::unique_ptr<VideoSource> source, int capacity)
      : source_(std::move(source)), capacity_(static_cast<std::size_t>(capacity)) {}
  ~CapturedVideoSource() override {
    {
      const std::lock_guard lock(m_);
      stop_ = true;
    }
    if (thread_.joinable()) thread_.join();  // within one grab: a device's next frame
  }
  CapturedVideoSource(const CapturedVideoSource&) = delete;
  CapturedVideoSource& operator=(const CapturedVideoSource&) = delete;

  std::optional<Frame> next() override {
    // Started here, not at open: the first frame is grabbed when the consumer is ready for it
    // (a receive-clock offset taken at the first frame stays right after a slow start-up).
    if (!thread_.joinable()) thread_ = std::thread([this] { capture(); });
    std::unique_lock lock(m_);
    ready_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (!queue_.empty()) {
      Frame f = std::move(queue_.front());
      queue_.pop_front();
      return f;
    }
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    return std::nullopt;
  }
  [[nodiscard]] std::optional<int> count() const override { return std::nullopt; }
  [[nodiscard]] int dropped() const override {
    const std::lock_guard lock(m_);
    return dropped_;
  }

 private:
  void capture() {
    try {
      for (;;) {
        std::optional<Frame> f = source_->next();
        const std::lock_guard lock(m_);
        if (!f || stop_) break;
        if (queue_.size() == capacity_) {
          queue_.pop_front();
          ++dropped_;
        }
        queue_.push_back(std::move(*f));
        ready_.notify_one();
      }
    } catch (...) {  // an unreadable source: the consumer's next() throws it
      const std::lock_guard lock(m_);
      error_ = std::current_exception();
    }
    const std::lock_guard lock(m_);
    done_ = true;
    ready_.notify_one();
  }

  std::unique_ptr<VideoSource> source_;
  std::size_t capacity_;
  mutable std::mutex m_;
  std::condition_variable ready_;
  std::deque<Frame> queue_;
  int dropped_ = 0;
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

// image_sequence() of the open_images() pattern: its errors name the reader's `images` field.
std::vector<NumberedFile> images_field(const std::string& pattern, int first_frame) {
  try {
    return image_sequence(pattern, "", first_frame);
  } catch (const InputError& e) {
    if (!e.source().empty()) throw;  // about one file: that file is named
    throw InputError("", 0, "images", e.what());
  }
}

class ImageSource : public FrameSource {
 public:
  ImageSource(const std::string& pattern, double fps, int first_frame)
      : files_(images_field(pattern, first_frame)), fps_(fps) {}
  // Each image at its frame's capture time, from a frames file.
  ImageSource(const std::string& pattern, std::span<const FrameTime> times, const std::string& times_source)
      : files_(images_field(pattern, 1)), fps_(0) {
    std::map<int, double> by_frame;
    for (const FrameTime& t : times) by_frame[t.frame] = t.time_s;
    for (const NumberedFile& f : files_) {
      const auto it = by_frame.find(f.frame);
      if (it == by_frame.end()) {
        throw InputError(times_source, 0, "frame", fmt::format("has no time for frame {} (image {})", f.frame, f.path));
      }
      times_.push_back(it->second);
    }
  }
  std::optional<Frame> next() override {
    if (index_ >= files_.size()) return std::nullopt;
    const std::string& path = files_[index_].path;
    const cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
    if (m.empty()) throw InputError(path, 0, "", "cannot read the image");
    Frame f;
    f.index = static_cast<int>(index_);
    f.frame = files_[index_].frame;
    f.time_s = times_.empty() ? f.index / fps_ : times_[index_];
    f.image = to_image(m);
    ++index_;
    return f;
  }
  std::optional<int> count() const override { return static_cast<int>(files_.size()); }

 private:
  std::vector<NumberedFile> files_;
  std::size_t index_ = 0;
  double fps_;
  std::vector<double> times_;  // by index, when the frames file gives them
};

// The last run of digits in the file's name without its extension, as written ("000012").
std::string last_digits(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const auto end = stem.find_last_of("0123456789");
  if (end == std::string::npos) return {};
  auto begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  return stem.substr(begin, end - begin + 1);
}

}  // namespace

std::vector<std::string> glob_files(const std::string& pattern, const std::string& source) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), GLOB_MARK, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) {
      std::string f = g.gl_pathv[i];
      if (!f.empty() && f.back() != '/') files.push_back(std::move(f));  // GLOB_MARK: dirs end in '/'
    }
  }
  ::globfree(&g);
  if (rc == GLOB_NOSPACE) throw InputError(source, 0, "", fmt::format("'{}': out of memory expanding the pattern", pattern));
  if (rc == GLOB_ABORTED) throw InputError(source, 0, "", fmt::format("'{}': a directory could not be read", pattern));
  if (files.empty()) throw InputError(source, 0, "", fmt::format("no file matches '{}'", pattern));
  std::sort(files.begin(), files.end());  // glob sorts by the locale's collation; make it bytewise
  return files;
}

std::vector<NumberedFile> image_sequence(const std::string& pattern, const std::string& source,
                                         int first_frame) {
  const auto files = glob_files(pattern, source);
  std::vector<NumberedFile> out;
  const std::string* with = nullptr;     // a file whose name has a number
  const std::string* without = nullptr;  // and one whose has none
  for (const auto& f : files) {
    const std::string digits = last_digits(f);
    (digits.empty() ? without : with) = &f;
    if (digits.empty()) continue;
    const auto first = digits.find_first_not_of('0');
    const std::string value = first == std::string::npos ? "0" : digits.substr(first);
    int frame = 0;
    const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), frame);
    if (ec != std::errc() || p != value.data() + value.size()) {
      throw InputError(f, 0, "", fmt::format("the frame number {} in the file name is too large", digits));
    }
    out.push_back({f, frame});
  }
  if (with && without) {
    throw InputError(source, 0, "",
                     fmt::format("'{}' mixes names with a frame number ({}) and without one ({}): the frame "
                                 "number is the last number in the file name",
                                 pattern, *with, *without));
  }
  if (!with) {
    for (std::size_t i = 0; i < files.size(); ++i) out.push_back({files[i], first_frame + static_cast<int>(i)});
    return out;
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].frame == out[i - 1].frame) {
      throw InputError(source, 0, "",
                       fmt::format("{} and {} both have frame number {} (the last number in the name)",
                                   out[i - 1].path, out[i].path, out[i].frame));
    }
  }
  return out;
}

bool is_live_video(const std::string& name) { return video_kind(name) != VideoKind::kFile; }

std::unique_ptr<FrameSource> open_video(const std::string& path, int first_frame, int live_queue_frames) {
  if (!(live_queue_frames >= 1)) throw InputError("", 0, "live_queue_frames", "must be at least 1");
  auto source = std::make_unique<VideoSource>(path, first_frame);
  if (!is_live_video(path)) return source;
  return std::make_unique<CapturedVideoSource>(std::move(source), live_queue_frames);
}

std::unique_ptr<FrameSource> open_images(const std::string& pattern, double fps, int first_frame) {
  if (!(fps > 0)) throw InputError("", 0, "fps", "must be positive");
  return std::make_unique<ImageSource>(pattern, fps, first_frame);
}

std::unique_ptr<FrameSource> open_images(const std::string& pattern, std::span<const FrameTime> times,
                                         const std::string& times_source) {
  return std::make_unique<ImageSource>(pattern, times, times_source);
}

void write_image(const std::string& path, const ImageBGR& image) {
  const cv::Mat m(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  std::vector<uchar> buf;
  const std::string ext = std::filesystem::path(path).extension().string();
  if (!cv::imencode(ext.empty() ? ".png" : ext, m, buf)) {
    throw InputError(path, 0, "", "cannot encode the image");
  }
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace flyloc::io
