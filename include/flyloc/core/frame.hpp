#pragma once
/// Frames in, as plain records: io implements FrameSource for videos, cameras and image folders;
/// the pipeline and the tests take any FrameSource.
#include <optional>
#include <vector>

#include "flyloc/core/image.hpp"

namespace flyloc {

struct Frame {
  int index = 0;        ///< 0-based position in the source
  int frame = 0;        ///< frame number (matches telemetry rows by frame number)
  double time_s = 0;    ///< capture time if the source knows it (video timestamps), else index / fps
  ImageBGR image;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, or empty at the end. Throws InputError on an unreadable frame.
  virtual std::optional<Frame> next() = 0;
  /// Number of frames if known (for progress), else empty.
  [[nodiscard]] virtual std::optional<int> count() const = 0;
  /// Frames a live source dropped so far because the consumer fell behind (their numbers skipped).
  [[nodiscard]] virtual int dropped() const { return 0; }
};

/// Frames held in memory (rendered flights, tests).
class MemoryFrameSource : public FrameSource {
 public:
  explicit MemoryFrameSource(std::vector<Frame> frames) : frames_(std::move(frames)) {}
  std::optional<Frame> next() override {
    if (i_ >= frames_.size()) return std::nullopt;
    return frames_[i_++];
  }
  [[nodiscard]] std::optional<int> count() const override { return static_cast<int>(frames_.size()); }

 private:
  std::vector<Frame> frames_;
  std::size_t i_ = 0;
};

}  // namespace flyloc
