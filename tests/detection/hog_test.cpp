// HOG people detector on real pedestrians from OpenCV's vtest.avi (Debian opencv-doc).
//
// We cannot hand-label the video here, so the references are weak but honest:
//  - on whole frames, a box counts as a person if it overlaps the moving foreground found by
//    MOG2 background subtraction over the preceding frames (static false positives do not);
//  - for the size sweep, one person is cut out of a frame with the foreground mask (a blob that
//    HOG also detects at its native size, so that it is a whole, isolated person) and pasted into
//    a synthetic grass-like background at known sizes: there the pasted box is exact truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>

#include "flyloc/detection/hog_detector.hpp"
#include "support/require_installed.hpp"

namespace flyloc::detection {
namespace {

constexpr const char* kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

struct Frame {
  int index = 0;
  cv::Mat bgr;
  cv::Mat foreground;  ///< 255 = moving foreground (shadows excluded), cleaned by morphology
};

/// Frames 0, 50, ..., 200 with their foreground masks (MOG2 is fed every frame up to 200).
struct Video {
  std::map<int, Frame> frames;
};

const Video& video() {
  static const Video v = [] {
    Video out;
    cv::VideoCapture cap(kVideo);
    if (!cap.isOpened()) return out;
    auto mog = cv::createBackgroundSubtractorMOG2(500, 16, /*detectShadows=*/true);
    const cv::Mat open = cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3});
    const cv::Mat close = cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7});
    cv::Mat img;
    for (int i = 0; i <= 200 && cap.read(img); ++i) {
      cv::Mat fg;
      mog->apply(img, fg);
      cv::threshold(fg, fg, 200, 255, cv::THRESH_BINARY);  // shadows are 127
      cv::morphologyEx(fg, fg, cv::MORPH_OPEN, open);
      cv::morphologyEx(fg, fg, cv::MORPH_CLOSE, close);
      if (i % 50 == 0) out.frames[i] = {i, img.clone(), fg};
    }
    return out;
  }();
  return v;
}

// An installed video that OpenCV cannot read is a failure, not a skip.
#define REQUIRE_VIDEO()                                                      \
  do {                                                                       \
    FLYLOC_REQUIRE_INSTALLED(kVideo, "opencv-doc");                          \
    ASSERT_FALSE(video().frames.empty()) << "OpenCV read no frames from " << kVideo; \
  } while (false)


/// Whole-frame detections at frames 0, 50, ..., 200 with upscaling for 64-px people (cached).
const std::vector<ScoredBox>& detections_at(int f) {
  static std::map<int, std::vector<ScoredBox>> cache;
  auto it = cache.find(f);
  if (it == cache.end()) {
    HogDetector hog({.min_height_px = 64});  // upscale 1.5: vtest people are ~70-110 px
    it = cache.emplace(f, hog.detect(video().frames.at(f).bgr, f)).first;
  }
  return it->second;
}

/// A person cut out of vtest.avi: pixels and mask of a foreground blob with a person's shape
/// that HOG also finds (IoU >= 0.5 with the blob box), so it is one whole, isolated person.
struct Sprite {
  cv::Mat bgr, mask;  // mask CV_8U, 255 inside the person
};

const Sprite& sprite() {
  static const Sprite s = [] {
    Sprite best;
    double best_iou = 0;
    HogDetector hog;
    for (int f : {50, 100, 150, 200}) {
      const Frame& fr = video().frames.at(f);
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(fr.foreground, labels, stats, centroids);
      for (int k = 1; k < n; ++k) {
        const cv::Rect r(stats.at<int>(k, 0), stats.at<int>(k, 1), stats.at<int>(k, 2),
                         stats.at<int>(k, 3));
        const double aspect = double(r.height) / r.width;
        const double fill = stats.at<int>(k, 4) / double(r.area());
        const bool inside = r.x > 2 && r.y > 2 && r.br().x < fr.bgr.cols - 2 &&
                            r.br().y < fr.bgr.rows - 2;
        if (r.height < 85 || aspect < 2.0 || aspect > 3.6 || fill < 0.45 || !inside) continue;
        const Box blob{double(r.x), double(r.y), double(r.width), double(r.height)};
        // Confirm with a (cheap) HOG search around the blob at its size.
        const SearchRegion around{{blob.left - blob.width, blob.top - blob.height / 2,
                                   3 * blob.width, 2 * blob.height},
                                  0.8 * blob.height, 1.2 * blob.height};
        for (const auto& d : hog.detect(fr.bgr, f, std::span(&around, 1))) {
          const double o = iou(d.box, blob);
          if (o > best_iou) {
            best_iou = o;
            best.bgr = fr.bgr(r).clone();
            best.mask = (labels(r) == k);
          }
        }
      }
    }
    return best_iou >= 0.5 ? best : Sprite{};
  }();
  return s;
}

/// Grass-like texture: green with seeded per-pixel noise, lightly blurred.
cv::Mat grass(int w, int h, unsigned seed) {
  cv::Mat noise(h, w, CV_8UC3);
  cv::theRNG().state = seed;
  cv::randn(noise, cv::Scalar(60, 120, 70), cv::Scalar(18, 28, 18));
  cv::GaussianBlur(noise, noise, {3, 3}, 0.8);
  return noise;
}

/// Pastes the sprite scaled to height_px with its top-left at (x, y); returns the pasted box.
Box paste(cv::Mat& dst, const Sprite& sp, int height_px, int x, int y) {
  const double f = double(height_px) / sp.bgr.rows;
  const int w = std::max(1, int(std::lround(sp.bgr.cols * f)));
  cv::Mat img, mask;
  cv::resize(sp.bgr, img, {w, height_px}, 0, 0, f > 1 ? cv::INTER_LINEAR : cv::INTER_AREA);
  cv::resize(sp.mask, mask, {w, height_px}, 0, 0, cv::INTER_LINEAR);
  cv::Mat alpha;
  mask.convertTo(alpha, CV_32F, 1.0 / 255);
  cv::GaussianBlur(alpha, alpha, {3, 3}, 0);
  cv::Mat roi = dst(cv::Rect(x, y, w, height_px));
  for (int r = 0; r < height_px; ++r) {
    for (int c = 0; c < w; ++c) {
      const float a = alpha.at<float>(r, c);
      auto& d = roi.at<cv::Vec3b>(r, c);
      const auto& s = img.at<cv::Vec3b>(r, c);
      for (int ch = 0; ch < 3; ++ch) d[ch] = cv::saturate_cast<uchar>(a * s[ch] + (1 - a) * d[ch]);
    }
  }
  return {double(x), double(y), double(w), double(height_px)};
}

/// Fraction of a box's pixels that are foreground.
double foreground_fraction(const cv::Mat& fg, const Box& b) {
  const cv::Rect r = cv::Rect(to_rect(b)) & cv::Rect(0, 0, fg.cols, fg.rows);
  if (r.empty()) return 0;
  return cv::countNonZero(fg(r)) / double(r.area());
}

TEST(Hog, ValidateNamesTheField) {
  EXPECT_EQ(HogOptions{}.validate(), "");
  EXPECT_NE(HogOptions{.win_stride_px = 5}.validate().find("win_stride_px"), std::string::npos);
  EXPECT_NE(HogOptions{.scale = 1.0}.validate().find("scale"), std::string::npos);
  EXPECT_NE(HogOptions{.min_height_px = 0}.validate().find("min_height_px"), std::string::npos);
  EXPECT_NE(HogOptions{.shrink_height = 1.5}.validate().find("shrink_height"), std::string::npos);
}

TEST(Hog, AutomaticUpscaleFollowsTheSmallestHeight) {
  EXPECT_DOUBLE_EQ(HogDetector({.min_height_px = 96}).full_frame_upscale(), 1.0);
  EXPECT_DOUBLE_EQ(HogDetector({.min_height_px = 48}).full_frame_upscale(), 2.0);
  EXPECT_DOUBLE_EQ(HogDetector({.min_height_px = 192}).full_frame_upscale(), 0.5);
  EXPECT_DOUBLE_EQ(HogDetector({.min_height_px = 10}).full_frame_upscale(), 3.0);  // capped
  EXPECT_DOUBLE_EQ(HogDetector({.upscale = 1.7, .min_height_px = 10}).full_frame_upscale(), 1.7);
}

TEST(Hog, ShrinkKeepsTheCentreAndAppliesTheFactors) {
  // The same detections with and without shrinking (NMS off: it sees different boxes).
  REQUIRE_VIDEO();
  cv::Mat img = grass(320, 256, 3u);
  (void)paste(img, sprite(), 110, 150, 70);
  const auto tight = HogDetector({.nms_iou = 2}).detect(img, 0);
  const auto window = HogDetector({.nms_iou = 2, .shrink_to_person = false}).detect(img, 0);
  ASSERT_FALSE(tight.empty());
  ASSERT_EQ(tight.size(), window.size());
  for (std::size_t i = 0; i < tight.size(); ++i) {
    EXPECT_NEAR(tight[i].box.center().x(), window[i].box.center().x(), 1e-9);
    EXPECT_NEAR(tight[i].box.center().y(), window[i].box.center().y(), 1e-9);
    EXPECT_NEAR(tight[i].box.width, 0.5 * window[i].box.width, 1e-9);
    EXPECT_NEAR(tight[i].box.height, 0.75 * window[i].box.height, 1e-9);
    EXPECT_EQ(tight[i].score, window[i].score);
  }
}

TEST(Hog, FindsMovingPeopleOnVtestFrames) {
  REQUIRE_VIDEO();
  int boxes = 0, on_foreground = 0;
  for (int f : {50, 100, 150, 200}) {  // frame 0 has no background model yet
    const Frame& fr = video().frames.at(f);
    const auto& found = detections_at(f);
    EXPECT_GE(found.size(), 3u) << "frame " << f;
    for (const auto& b : found) {
      ++boxes;
      on_foreground += foreground_fraction(fr.foreground, b.box) >= 0.15;
    }
  }
  EXPECT_GE(on_foreground, 0.7 * boxes) << on_foreground << " of " << boxes;
}

TEST(Hog, UpscalingFindsMorePeopleThanNativeScale) {
  REQUIRE_VIDEO();
  HogDetector native({.upscale = 1.0});
  std::size_t n_native = 0, n_up = 0;
  for (int f : {50, 100, 150, 200}) {
    n_native += native.detect(video().frames.at(f).bgr, f).size();
    n_up += detections_at(f).size();
  }
  EXPECT_GT(n_up, n_native + 4) << n_up << " vs " << n_native;
}

TEST(Hog, FindsAPastedPersonAtEverySize) {
  REQUIRE_VIDEO();
  const Sprite& sp = sprite();
  ASSERT_FALSE(sp.bgr.empty()) << "no isolated person found in vtest.avi";
  for (int h : {64, 100, 200, 400}) {
    const int W = std::max(320, h), H = std::max(256, h * 3 / 2);
    cv::Mat img = grass(W, H, 7u + unsigned(h));
    const Box truth = paste(img, sp, h, W / 2 - h / 5, (H - h) / 2);
    HogDetector hog({.min_height_px = 56});
    const auto found = hog.detect(img, 0);
    double best = 0;
    for (const auto& b : found) best = std::max(best, iou(b.box, truth));
    EXPECT_GE(best, 0.5) << "height " << h << ", " << found.size() << " boxes";
    EXPECT_LE(found.size(), 1u) << "height " << h;
    if (h == 64) {  // too small for the 128-px window at native scale
      double native_best = 0;
      for (const auto& b : HogDetector({.upscale = 1.0}).detect(img, 0))
        native_best = std::max(native_best, iou(b.box, truth));
      EXPECT_LT(native_best, 0.5);
    }
  }
}

TEST(Hog, NoDetectionsOnEmptyTexturedBackgrounds) {
  HogDetector hog({.min_height_px = 56});
  for (unsigned seed : {1u, 2u, 3u}) {
    const cv::Mat img = grass(640, 480, seed);
    EXPECT_TRUE(hog.detect(img, 0).empty()) << "seed " << seed;
  }
}

TEST(Hog, RegionSearchFindsTheSamePersonOverFewerPixels) {
  REQUIRE_VIDEO();
  const Sprite& sp = sprite();
  ASSERT_FALSE(sp.bgr.empty());
  for (int h : {64, 150}) {
    cv::Mat img = grass(1280, 720, 11u + unsigned(h));
    const Box truth = paste(img, sp, h, 700, 300);
    HogDetector hog({.min_height_px = 56});
    const auto full = hog.detect(img, 0);
    const double full_pixels = hog.last_pixels_searched();
    ASSERT_EQ(full.size(), 1u) << "height " << h;
    ASSERT_GE(iou(full[0].box, truth), 0.5);
    // A tracker's prediction: 3x the person box around a slightly wrong centre, +-20 % height.
    const Box roi{truth.left - truth.width + 5, truth.top - truth.height - 4, 3 * truth.width,
                  3 * truth.height};
    const SearchRegion region{roi, 0.8 * h, 1.2 * h};
    const auto local = hog.detect(img, 0, std::span(&region, 1));
    ASSERT_EQ(local.size(), 1u) << "height " << h;
    EXPECT_GE(iou(local[0].box, full[0].box), 0.7) << "height " << h;
    EXPECT_LT(hog.last_pixels_searched(), 0.05 * full_pixels) << "height " << h;
    // Searching the right place for the wrong size, or the wrong place, finds nothing.
    const SearchRegion too_big{roi, 3.0 * h, 4.0 * h};
    EXPECT_TRUE(hog.detect(img, 0, std::span(&too_big, 1)).empty()) << "height " << h;
    const SearchRegion elsewhere{{100, 100, roi.width, roi.height}, 0.8 * h, 1.2 * h};
    EXPECT_TRUE(hog.detect(img, 0, std::span(&elsewhere, 1)).empty()) << "height " << h;
  }
}

TEST(Hog, RegionAtTheImageBorderIsClipped) {
  REQUIRE_VIDEO();
  cv::Mat img = grass(640, 360, 5u);
  const Box truth = paste(img, sprite(), 90, 4, 250);  // near the bottom-left corner
  HogDetector hog;
  const SearchRegion region{{-100, 200, 200, 400}, 70, 110};  // partly outside
  const auto found = hog.detect(img, 0, std::span(&region, 1));
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GE(iou(found[0].box, truth), 0.5);
}

}  // namespace
}  // namespace flyloc::detection
