#include "controller/camera_geometry.h"

#include <gtest/gtest.h>

#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

// Round trips through double arithmetic only.
constexpr double kRoundTripTol = 1e-12;

TEST(CameraGeometry, ProjectUnprojectRoundTrip) {
  const CameraCalibration c = testing::TestCalibration();
  for (double u : {0.0, 100.5, 269.5, 539.0})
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
