// Thumbnails: the one place in the report that sees OpenCV (resize and JPEG encoding).
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "flyloc/report/html.hpp"

namespace flyloc::report {

std::string ThumbnailOptions::validate() const {
  if (width_px < 16 || width_px > 4096) return "width_px must be in 16..4096";
  if (quality < 1 || quality > 100) return "quality must be in 1..100";
  if (max_frames < 1) return "max_frames must be at least 1";
  return {};
}

Thumbnail make_thumbnail(int frame, double time_s, const ImageBGR& image, const ThumbnailOptions& o) {
  Thumbnail t;
  t.frame = frame;
  t.time_s = time_s;
  if (image.empty()) return t;
  const cv::Mat src(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  const int w = std::clamp(o.width_px, 16, std::max(16, image.width));
  const int h = std::max(1, static_cast<int>(std::lround(image.height * static_cast<double>(w) / image.width)));
  cv::Mat small;
  cv::resize(src, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);  // area averaging: no aliasing
  std::vector<uchar> buf;
  cv::imencode(".jpg", small, buf, {cv::IMWRITE_JPEG_QUALITY, std::clamp(o.quality, 1, 100)});
  t.width = w;
  t.height = h;
  t.scale = static_cast<double>(w) / image.width;
  t.jpeg.assign(buf.begin(), buf.end());
  return t;
}

std::vector<Thumbnail> thumbnails_from(FrameSource& source, const ThumbnailOptions& o, std::span<const int> keep,
                                       const std::function<void(int, int)>& progress) {
  const std::set<int> always(keep.begin(), keep.end());
  const int total = source.count().value_or(0);
  const int stride = total > o.max_frames && o.max_frames > 0 ? (total + o.max_frames - 1) / o.max_frames : 1;
  std::vector<Thumbnail> out;
  int i = 0;
  while (auto f = source.next()) {
    if (i % stride == 0 || always.count(f->frame)) out.push_back(make_thumbnail(f->frame, f->time_s, f->image, o));
    ++i;
    if (progress) progress(i, total);
  }
  return out;
}

}  // namespace flyloc::report
