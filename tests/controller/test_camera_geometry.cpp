#include "controller/camera_geometry.h"

#include <gtest/gtest.h>

#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

// Round trips and the hand-computed answers below: double round-off only.
constexpr double kRoundTripTol = 1e-12;

TEST(CameraGeometry, ProjectUnprojectRoundTrip) {
  const CameraCalibration c = testing::TestCalibration();
  for (double u : {0.0, 100.5, 270.5, 539.0})
    for (double v : {0.0, 333.25, 539.0}) {
      const Eigen::Vector3d p_B = UnprojectToBase(c, u, v, 0.12);
      const auto px = ProjectFromBase(c, p_B);
      ASSERT_TRUE(px.has_value());
      EXPECT_NEAR(px->x(), u, kRoundTripTol);
      EXPECT_NEAR(px->y(), v, kRoundTripTol);
      // z-depth: the point's coordinate along the optical axis.
      EXPECT_NEAR((c.X_B_camera.inverse() * p_B).z(), 0.12, kRoundTripTol);
    }
}

// Known answers by hand from the pinhole model of TestCalibration (fx = 480,
// fy = 495, cx = 270.5, cy = 268.5 px; pixel centres at integer coordinates,
// so pixel u sits at u - cx with no half-pixel shift):
//   camera:  x_C = (u - cx) z / fx,  y_C = (v - cy) z / fy,  z_C = z;
//   base:    p_B = R p_C + t = (z_C - 0.1, y_C, 0.09 - x_C)  (m),
// and back: u = fx x_C / z_C + cx, v = fy y_C / z_C + cy. Swapped focal
// lengths, swapped principal point or a half-pixel shift all miss by >= 0.1 mm
// or >= 0.5 px.
TEST(CameraGeometry, UnprojectsAHandComputedPixel) {
  const CameraCalibration c = testing::TestCalibration();
  // Pixel (318, 219) at z = 0.12 m: x_C = 47.5 * 0.12 / 480 = 0.011875 m,
  // y_C = -49.5 * 0.12 / 495 = -0.012 m.
  const Eigen::Vector3d p_C = UnprojectToCamera(c, 318.0, 219.0, 0.12);
  EXPECT_NEAR(p_C.x(), 0.011875, kRoundTripTol);
  EXPECT_NEAR(p_C.y(), -0.012, kRoundTripTol);
  EXPECT_NEAR(p_C.z(), 0.12, kRoundTripTol);
  const Eigen::Vector3d p_B = UnprojectToBase(c, 318.0, 219.0, 0.12);
  EXPECT_NEAR(p_B.x(), 0.02, kRoundTripTol);
  EXPECT_NEAR(p_B.y(), -0.012, kRoundTripTol);
  EXPECT_NEAR(p_B.z(), 0.078125, kRoundTripTol);
}

TEST(CameraGeometry, ProjectsAHandComputedPoint) {
  const CameraCalibration c = testing::TestCalibration();
  // p_B = (0.05, 0.009, 0.06) m: p_C = (0.03, 0.009, 0.15) m, so
  // u = 480 * 0.2 + 270.5 = 366.5 px and v = 495 * 0.06 + 268.5 = 298.2 px.
  const auto px = ProjectFromBase(c, Eigen::Vector3d(0.05, 0.009, 0.06));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 366.5, kRoundTripTol);
  EXPECT_NEAR(px->y(), 298.2, kRoundTripTol);
}

TEST(CameraGeometry, PrincipalPointLooksAlongOpticalAxis) {
  const CameraCalibration c = testing::TestCalibration();
  const Eigen::Vector3d ray = ViewRayInBase(c, c.cx, c.cy);
  EXPECT_NEAR((ray - c.X_B_camera.linear().col(2)).norm(), 0.0, kRoundTripTol);
  EXPECT_FALSE(ProjectFromBase(c, c.X_B_camera.translation() - ray).has_value())
      << "a point behind the camera has no pixel";
}

TEST(CameraGeometry, MedianDepthSkipsHoles) {
  Frame f;
  f.width = f.height = 5;
  f.rgb.assign(75, 0);
  f.depth_m = std::vector<float>(25, 0.0f);
  f.depth_m[12] = 0.3f;
  f.depth_m[13] = 0.1f;
  f.depth_m[7] = 0.2f;
  f.depth_m[11] = std::numeric_limits<float>::quiet_NaN();
  const auto d = MedianDepthAround(f, 2, 2, 1);
  ASSERT_TRUE(d.has_value());
  EXPECT_FLOAT_EQ(static_cast<float>(*d), 0.2f);
  EXPECT_FALSE(MedianDepthAround(f, 0, 4, 0).has_value());
}

TEST(CameraGeometry, CheckFrameNamesTheProblem) {
  const CameraCalibration c = testing::TestCalibration();
  Frame f;
  EXPECT_NE(CheckFrame(f, c).find("no pixels"), std::string::npos);
  f.width = f.height = 540;
  f.rgb.assign(3 * 540 * 540, 0);
  f.depth_m.assign(540 * 540, 0.0f);
  EXPECT_EQ(CheckFrame(f, c), "");
  f.depth_m.pop_back();
  EXPECT_NE(CheckFrame(f, c).find("depth"), std::string::npos);
  f.depth_m.push_back(0.0f);
  f.width = 270;
  EXPECT_NE(CheckFrame(f, c).find("calibration"), std::string::npos);
  f.width = 540;
  f.stamp_s = std::numeric_limits<double>::infinity();
  EXPECT_NE(CheckFrame(f, c).find("stamp"), std::string::npos);
}

}  // namespace
}  // namespace ctcr::controller
