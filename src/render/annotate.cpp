#include "flyloc/render/annotate.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

namespace flyloc::render {

sim::Scenario ground_targets(sim::Scenario scenario) {
  for (auto& t : scenario.targets) {
    t.position.z() = t.height_m / 2;
    t.velocity.z() = 0;
  }
  return scenario;
}

ImageBGR draw_boxes(const ImageBGR& image, std::span<const Detection> boxes, const BoxStyle& style) {
  ImageBGR out = image;
  cv::Mat m(out.height, out.width, CV_8UC3, out.data.data());
  const cv::Scalar colour(style.b, style.g, style.r);
  for (const auto& d : boxes) {
    const cv::Point2d a(d.box.left, d.box.top), b(d.box.left + d.box.width, d.box.top + d.box.height);
    if (!style.dashed) {
      cv::rectangle(m, cv::Point(cvRound(a.x), cvRound(a.y)), cv::Point(cvRound(b.x), cvRound(b.y)), colour,
                    style.thickness, cv::LINE_AA);
    } else {
      const cv::Point2d corners[5] = {a, {b.x, a.y}, b, {a.x, b.y}, a};
      for (int k = 0; k < 4; ++k) {
        const cv::Point2d p = corners[k], q = corners[k + 1];
        const double len = std::hypot(q.x - p.x, q.y - p.y);
        for (double s = 0; s < len; s += 12) {
          const double e = std::min(len, s + 6);
          cv::line(m, p + (q - p) * (s / len), p + (q - p) * (e / len), colour, style.thickness, cv::LINE_AA);
        }
      }
    }
    if (style.label && d.id > 0) {
      cv::putText(m, std::to_string(d.id), cv::Point(cvRound(a.x), cvRound(a.y) - 4), cv::FONT_HERSHEY_SIMPLEX,
                  0.6, colour, 2, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace flyloc::render
