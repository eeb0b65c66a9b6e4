#include <gtest/gtest.h>

#include <random>

#include "flyloc/geometry/camera.hpp"

namespace flyloc {
namespace {

TEST(Camera, PaperModel) {
  const CameraModel c = CameraModel::paper(1280, 720, 516.49);
  EXPECT_EQ(c.validate(), "");
  EXPECT_DOUBLE_EQ(c.cx(), 639.5);
  EXPECT_DOUBLE_EQ(c.cy(), 359.5);
  // theta = atan(p / R): a pixel p to the right of the centre.
  const double p = 320;
  const Vec3 b = *c.bearing(Vec2(c.cx() + p, c.cy()));
  EXPECT_NEAR(std::atan2(b.x(), b.z()), std::atan(p / 516.49), 1e-15);
  EXPECT_NEAR(b.norm(), 1.0, 1e-15);
  EXPECT_TRUE(c.in_image(Vec2(-0.5, -0.5)));
  EXPECT_TRUE(c.in_image(Vec2(1279.5, 719.5)));
  EXPECT_FALSE(c.in_image(Vec2(1279.6, 10)));
}

TEST(Camera, ValidateNamesTheField) {
  EXPECT_NE(CameraModel(0, 720, 500, 500, 0, 0).validate().find("image_width"), std::string::npos);
  EXPECT_NE(CameraModel(10, 10, -1, 500, 0, 0).validate().find("focal"), std::string::npos);
  EXPECT_NE(CameraModel(10, 10, 5, 5, 0, 0, {1, 2, 3}).validate().find("distortion"), std::string::npos);
}

class CameraRoundTrip : public ::testing::TestWithParam<std::vector<double>> {};

// project(bearing(px)) == px and the bearing Jacobian against central differences, with and
// without distortion (values like OpenCV's sample calibration).
TEST_P(CameraRoundTrip, ProjectBearingAndJacobian) {
  const CameraModel c(1280, 720, 900, 905, 641.2, 358.7, GetParam());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(40, 1240), v(40, 680);
  for (int i = 0; i < 200; ++i) {
    const Vec2 px(u(rng), v(rng));
    Mat32 J;
    const auto b = c.bearing(px, &J);
    ASSERT_TRUE(b);
    const auto back = c.project(*b * 7.0);
    ASSERT_TRUE(back);
    EXPECT_LT((*back - px).norm(), 1e-6) << px.transpose();
    for (int k = 0; k < 2; ++k) {
      const double h = 1e-2;
      Vec2 d = Vec2::Zero();
      d[k] = h;
      const Vec3 num = (*c.bearing(px + d) - *c.bearing(px - d)) / (2 * h);
      EXPECT_LT((num - J.col(k)).norm(), 1e-6 * J.col(k).norm()) << k;
    }
    // The covariance lies on the tangent plane of b.
    const Mat3 S = c.bearing_covariance(px, 2.0);
    EXPECT_LT((S * *b).norm(), 1e-15);
  }
  EXPECT_FALSE(c.project(Vec3(0, 0, -1)).has_value());
}

INSTANTIATE_TEST_SUITE_P(Distortion, CameraRoundTrip,
                         ::testing::Values(std::vector<double>{},
                                           std::vector<double>{-0.28, 0.07, 0.001, -0.0005, 0.0},
                                           std::vector<double>{-0.1, 0.02, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0}));

// Beyond the radius where r_d = r (1 + k1 r^2) stops growing (r_d = 0.544 for k1 = -0.5), a
// pixel has no undistorted ray: undistortPoints still returns one, but it does not map back.
TEST(Camera, PixelsOutsideTheDistortionModelsValidRegionHaveNoBearing) {
  const CameraModel c(1280, 720, 860, 860, 639.5, 359.5, {-0.5, 0, 0, 0, 0});
  ASSERT_EQ(c.validate(), "");
  const Vec2 centre(639.5, 359.5);
  for (const double rd : {0.0, 0.1, 0.3, 0.45}) {  // inside: the bearing projects back to the pixel
    const Vec2 px = centre + 860 * rd * Vec2(0.8, 0.6);
    const auto b = c.bearing(px);
    ASSERT_TRUE(b) << rd;
    EXPECT_LT((*c.project(*b) - px).norm(), kUndistortRoundTripPx) << rd;
  }
  for (const double rd : {0.56, 0.7, 0.85}) EXPECT_FALSE(c.bearing(centre + 860 * rd * Vec2(0.8, 0.6))) << rd;
}

}  // namespace
}  // namespace flyloc
