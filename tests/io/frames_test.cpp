#include <gtest/gtest.h>

#include <chrono>

#include <filesystem>
#include <fstream>
#include <thread>

#include "flyloc/core/error.hpp"
#include "flyloc/io/frames.hpp"
#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("flyloc-frames-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Frames, ImageFolderRoundTripWithFrameNumbersFromNames) {
  const fs::path d = fresh_dir("images");
  for (int f : {7, 8, 10}) {
    ImageBGR img(32, 16);
    img.data[0] = static_cast<std::uint8_t>(f);  // a marker in the first pixel's blue channel
    write_image((d / ("frame_" + std::to_string(100000 + f).substr(1) + ".png")).string(), img);
  }
  auto src = open_images((d / "*.png").string(), 5.0);
  ASSERT_EQ(src->count(), 3);
  std::vector<int> frames;
  while (auto f = src->next()) {
    frames.push_back(f->frame);
    EXPECT_EQ(f->image.width, 32);
    EXPECT_EQ(f->image.data[0], f->frame);  // PNG is lossless
    EXPECT_DOUBLE_EQ(f->time_s, f->index / 5.0);
  }
  EXPECT_EQ(frames, (std::vector<int>{7, 8, 10}));
  fs::remove_all(d);
}

TEST(Frames, ImagesAtTheTimesOfAFramesFile) {
  const fs::path d = fresh_dir("times");
  for (int f : {1, 2, 3}) write_image((d / ("f" + std::to_string(f) + ".png")).string(), ImageBGR(8, 8));
  // Uneven capture times, as a camera triggered by hand takes them; more frames listed than images.
  const std::vector<FrameTime> times{{1, 100.2, 2}, {2, 100.6, 3}, {3, 101.13, 4}, {4, 102.0, 5}};
  auto src = open_images((d / "*.png").string(), times, "frames.csv");
  std::vector<double> got;
  while (auto f = src->next()) got.push_back(f->time_s);
  EXPECT_EQ(got, (std::vector<double>{100.2, 100.6, 101.13}));
  try {
    (void)open_images((d / "*.png").string(), std::vector<FrameTime>{{1, 0.0, 2}, {3, 1.0, 3}}, "frames.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "frames.csv");
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(Frames, ErrorsNameTheInput) {
  const fs::path d = fresh_dir("errors");
  try {  // the reader's fields, not the CLI's flags
    (void)open_images((d / "*.png").string());
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "");
    EXPECT_EQ(e.field(), "images");
    EXPECT_NE(std::string(e.what()).find("no file matches"), std::string::npos) << e.what();
  }
  try {
    (void)open_images((d / "*.png").string(), 0.0);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "fps");
  }
  std::ofstream(d / "bad.png") << "not a png";
  auto src = open_images((d / "*.png").string());
  try {
    (void)src->next();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (d / "bad.png").string());
  }
  std::ofstream(d / "bad.avi") << "not a video";
  EXPECT_THROW((void)open_video((d / "bad.avi").string()), InputError);
  EXPECT_THROW((void)open_video((d / "missing.avi").string()), InputError);
  fs::remove_all(d);
}

TEST(Frames, ReadsARealVideo) {
  const std::string vtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  ASSERT_TRUE(fs::exists(vtest)) << "scripts/install-deps.sh installs opencv-doc";
  auto src = open_video(vtest, 1);
  for (int i = 0; i < 3; ++i) {
    const auto f = src->next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame, i + 1);
    EXPECT_EQ(f->image.width, 768);
    EXPECT_EQ(f->image.height, 576);
  }
}

// Live sources (a device, a stream URL) open as VideoCapture does and are timed by the capture
// clock; the same video through FFmpeg's file: protocol is such a stream.
TEST(Frames, AStreamUrlIsTimedByTheCaptureClock) {
  const std::string vtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  ASSERT_TRUE(fs::exists(vtest)) << "scripts/install-deps.sh installs opencv-doc";
  auto src = open_video("file://" + vtest, 1);
  EXPECT_FALSE(src->count());  // a live source has no length
  const auto before = std::chrono::steady_clock::now();
  double last = -1;
  for (int i = 0; i < 3; ++i) {
    const auto f = src->next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame, i + 1);
    EXPECT_EQ(f->image.width, 768);
    if (i == 0) {
      EXPECT_EQ(f->time_s, 0.0);
    }
    EXPECT_GE(f->time_s, last);  // the steady clock never goes back
    last = f->time_s;
  }
  // Every time lies within the wall time the reads took (the clock is the capture's, not 1/fps).
  EXPECT_LE(last, std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count());
  EXPECT_TRUE(is_live_video("file://" + vtest));
  EXPECT_TRUE(is_live_video("0"));
  EXPECT_TRUE(is_live_video("/dev/video0"));
  EXPECT_FALSE(is_live_video(vtest));
  for (const std::string& bad : {std::string("99"), std::string("/dev/video99"), std::string("nosuch://x")}) {
    try {
      (void)open_video(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), bad);
    }
  }
}

// A live source is read on its own thread: the frames a slow consumer has not taken wait stamped
// with their grab times, and past the queue the oldest are dropped and counted.
TEST(Frames, ALiveSourceIsCapturedAheadOfItsConsumer) {
  const std::string vtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  ASSERT_TRUE(fs::exists(vtest)) << "scripts/install-deps.sh installs opencv-doc";
  const int n = static_cast<int>(open_video(vtest)->count().value());
  auto src = open_video("file://" + vtest, 1, 4);
  const auto before = std::chrono::steady_clock::now();  // frame 1, time 0, is grabbed after this
  const auto first = src->next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->frame, 1);
  // The capture thread reads the rest without the consumer: all but the last four are dropped.
  for (int i = 0; i < 6000 && src->dropped() < n - 5; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(src->dropped(), n - 5) << "the capture thread stalled";
  const double captured = std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
  double last = first->time_s;
  for (int k = n - 3; k <= n; ++k) {
    const auto f = src->next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame, k);  // the dropped frames' numbers are skipped
    EXPECT_EQ(f->index, k - 1);
    EXPECT_GT(f->time_s, last);
    last = f->time_s;
    EXPECT_LE(f->time_s, captured);  // stamped when grabbed, before the consumer asked for it
  }
  EXPECT_FALSE(src->next());
  EXPECT_EQ(src->dropped(), n - 5);
  EXPECT_EQ(open_video(vtest)->dropped(), 0);  // a file is read by its consumer, never dropped
  {  // dropping a source while its thread reads ends the thread
    auto busy = open_video("file://" + vtest);
    ASSERT_TRUE(busy->next());
  }
  EXPECT_THROW((void)open_video(vtest, 1, 0), InputError);
}

}  // namespace
}  // namespace flyloc::io
