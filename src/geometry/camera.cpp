#include "flyloc/geometry/camera.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace flyloc {

CameraModel::CameraModel(int width, int height, double fx, double fy, double cx, double cy,
                         std::vector<double> distortion)
    : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy),
      distortion_(std::move(distortion)) {}

CameraModel CameraModel::paper(int width, int height, double R_px) {
  // In double: width - 1 overflows int for INT_MIN (validate() then rejects the size).
  return CameraModel(width, height, R_px, R_px, (width - 1.0) / 2.0, (height - 1.0) / 2.0);
}

std::string CameraModel::validate() const {
  if (width_ <= 0) return "image_width must be a positive integer";
  if (height_ <= 0) return "image_height must be a positive integer";
  for (double v : {fx_, fy_, cx_, cy_}) {
    if (!std::isfinite(v)) return "camera_matrix has a value that is not finite";
  }
  if (fx_ <= 0 || fy_ <= 0) return "camera_matrix focal lengths fx, fy must be positive";
  const auto n = distortion_.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    return "distortion_coefficients must have 4, 5, 8, 12 or 14 values, not " + std::to_string(n);
  }
  for (double v : distortion_) {
    if (!std::isfinite(v)) return "distortion_coefficients has a value that is not finite";
  }
  return {};
}

bool CameraModel::has_distortion() const {
  return std::any_of(distortion_.begin(), distortion_.end(), [](double d) { return d != 0.0; });
}

namespace {

// Undistorted normalized coordinates (x/z, y/z) of a pixel, by OpenCV.
std::optional<Vec2> undistort_normalized(const CameraModel& cam, const Vec2& px) {
  if (!cam.has_distortion()) {
    return Vec2((px.x() - cam.cx()) / cam.fx(), (px.y() - cam.cy()) / cam.fy());
  }
  const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  std::vector<cv::Point2d> src{{px.x(), px.y()}}, dst;
  // Iterate to convergence: OpenCV's default 5 iterations leave pixel-level errors at the edges.
  cv::undistortPoints(src, dst, K, cam.distortion(), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
  if (dst.size() != 1 || !std::isfinite(dst[0].x) || !std::isfinite(dst[0].y)) return std::nullopt;
  // Outside the distortion polynomial's valid region the iteration converges to a ray that does not
  // map back to the pixel (or to nothing): such a pixel has no bearing.
  const Vec2 n(dst[0].x, dst[0].y);
  const auto back = cam.project(Vec3(n.x(), n.y(), 1.0));
  if (!back || !((*back - px).norm() <= kUndistortRoundTripPx)) return std::nullopt;
  return n;
}

}  // namespace

std::optional<Vec3> CameraModel::bearing(const Vec2& px, Mat32* J_b_px) const {
  const auto n = undistort_normalized(*this, px);
  if (!n) return std::nullopt;
  const Vec3 ray(n->x(), n->y(), 1.0);
  const double norm = ray.norm();
  const Vec3 b = ray / norm;
  if (J_b_px) {
    // d b / d ray = (I - b b^T) / |ray|; d ray / d px from the (un)distortion.
    Mat32 J_ray_px = Mat32::Zero();
    if (!has_distortion()) {
      J_ray_px(0, 0) = 1.0 / fx_;
      J_ray_px(1, 1) = 1.0 / fy_;
    } else {
      // Central differences of OpenCV's undistortion (it exposes no derivative w.r.t. pixels).
      const double h = 1e-3;
      for (int k = 0; k < 2; ++k) {
        Vec2 dp = Vec2::Zero();
        dp[k] = h;
        const auto a = undistort_normalized(*this, px + dp);
        const auto c = undistort_normalized(*this, px - dp);
        if (!a || !c) return std::nullopt;
        J_ray_px.block<2, 1>(0, k) = (*a - *c) / (2 * h);
      }
    }
    *J_b_px = (Mat3::Identity() - b * b.transpose()) / norm * J_ray_px;
  }
  return b;
}

std::optional<Vec2> CameraModel::project(const Vec3& p_cam) const {
  if (!(p_cam.z() > 0)) return std::nullopt;
  if (!has_distortion()) {
    return Vec2(fx_ * p_cam.x() / p_cam.z() + cx_, fy_ * p_cam.y() / p_cam.z() + cy_);
  }
  const cv::Matx33d K(fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1);
  std::vector<cv::Point3d> obj{{p_cam.x(), p_cam.y(), p_cam.z()}};
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, distortion_, img);
  return Vec2(img[0].x, img[0].y);
}

bool CameraModel::in_image(const Vec2& px) const {
  return px.x() >= -0.5 && px.y() >= -0.5 && px.x() <= width_ - 0.5 && px.y() <= height_ - 0.5;
}

Mat3 CameraModel::bearing_covariance(const Vec2& px, double sigma_px) const {
  Mat32 J;
  if (!bearing(px, &J)) return Mat3::Constant(std::numeric_limits<double>::quiet_NaN());
  return sigma_px * sigma_px * J * J.transpose();
}

}  // namespace flyloc
