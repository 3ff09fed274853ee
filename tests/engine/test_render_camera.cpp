// Paper camera: crop/resize/turn intrinsics, LookAt, and the robot entering
// from the right of the rendered image.
#include "engine/render/paper_camera.h"
#include "engine/render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctcr::engine::render {
namespace {

constexpr double kPixelTol = 1e-9;  // closed-form maps, only rounding error
constexpr double kRotTol = 1e-12;

// Projection through the native 1280x720 camera followed by the image
// operations (crop, resize with pixel centres, turn) must equal the
// projection through the equivalent intrinsics and the turned frame.
TEST(PaperCamera, EquivalentIntrinsicsMatchCropResizeTurn) {
  PaperCameraConfig c;
  c.native_cx_px = 641.3;  // off-centre, to catch sign errors
  c.native_cy_px = 357.9;
  for (const char* rot : {"none", "cw90", "ccw90", "180"}) {
    c.rotation = rot;
    const CameraModel cam = MakePaperCamera(c, Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d(1, 0.3, 0));
    // The native frame: undo the turn, which is a rotation about the optical axis.
    PaperCameraConfig plain = c;
    plain.rotation = "none";
    const CameraModel native_cam = MakePaperCamera(plain, Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d(1, 0.3, 0));
    const double s = 540.0 / 720.0, last = 539.0;
    for (const Eigen::Vector3d& p_W : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.02, -0.01, 0.005),
                                      Eigen::Vector3d(-0.015, 0.03, -0.01)}) {
      const Eigen::Vector3d p_N = native_cam.X_W_camera.inverse() * p_W;
      const double u0 = c.native_fx_px * p_N.x() / p_N.z() + c.native_cx_px;
      const double v0 = c.native_fy_px * p_N.y() / p_N.z() + c.native_cy_px;
      const double u1 = s * (u0 - 280.0 + 0.5) - 0.5, v1 = s * (v0 + 0.5) - 0.5;
      double u2 = u1, v2 = v1;
      if (std::string(rot) == "cw90") u2 = last - v1, v2 = u1;
      if (std::string(rot) == "ccw90") u2 = v1, v2 = last - u1;
      if (std::string(rot) == "180") u2 = last - u1, v2 = last - v1;
      const Eigen::Vector2d px = Project(cam.intrinsics, cam.X_W_camera.inverse() * p_W);
      EXPECT_NEAR(px.x(), u2, kPixelTol) << rot;
      EXPECT_NEAR(px.y(), v2, kPixelTol) << rot;
    }
    EXPECT_EQ(cam.intrinsics.width, 540);
    EXPECT_EQ(cam.intrinsics.height, 540);
    EXPECT_NEAR(cam.X_W_camera.linear().determinant(), 1.0, kRotTol);
  }
}

TEST(PaperCamera, TiltIsTwentyDegreesFromStraightDown) {
  PaperCameraConfig c;
  const CameraModel cam = MakePaperCamera(c, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  const Eigen::Vector3d z_W = cam.X_W_camera.linear().col(2);
  EXPECT_NEAR(std::acos(-z_W.z()) * 180.0 / M_PI, 20.0, 1e-9);
  EXPECT_NEAR((cam.X_W_camera.translation()).norm(), c.distance_m, 1e-12);
  // The look-at point is on the optical axis.
  const Eigen::Vector2d px = Project(cam.intrinsics, cam.X_W_camera.inverse() * Eigen::Vector3d::Zero());
  EXPECT_NEAR(px.x(), cam.intrinsics.cx, kPixelTol);
  EXPECT_NEAR(px.y(), cam.intrinsics.cy, kPixelTol);
}

TEST(PaperCamera, LookAtPointsZAtTheTargetAndYDown) {
  const Eigen::Isometry3d X = LookAt({0.1, 0.2, 0.3}, {0.1, 0.5, 0.3}, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(X.linear().col(2).isApprox(Eigen::Vector3d::UnitY(), kRotTol));
  EXPECT_TRUE(X.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), kRotTol));
  EXPECT_NEAR(X.linear().determinant(), 1.0, kRotTol);
  EXPECT_THROW(LookAt({0, 0, 0}, {0, 0, 1}, Eigen::Vector3d::UnitZ()), std::invalid_argument);
}

// The robot base is above and to the +x side of the phantom, its tube comes
// down at an angle to the cavity: in the paper camera's image it enters from
// the right edge and its tip lies towards the centre.
TEST(PaperCamera, RobotEntersFromTheRight) {
  const Eigen::Vector3d robot_dir_W(1.0, 0.2, 0.0);
  const CameraModel cam = MakePaperCamera(PaperCameraConfig{}, Eigen::Vector3d::Zero(), robot_dir_W);
  RenderScene scene;
  TubeBody tube;
  const Eigen::Vector3d p_W_base(0.09, 0.018, 0.06), p_W_tip(0.003, 0.0, 0.002);
  for (int i = 0; i <= 50; ++i) tube.p_W_backbone.push_back(p_W_base + (p_W_tip - p_W_base) * (i / 50.0));
  tube.radius_m.assign(50, 1.52e-3);
  scene.tubes.push_back(tube);
  Renderer r;
  const RenderOutput out = r.Render(scene, cam.intrinsics, cam.X_W_camera);
  const int w = out.width, h = out.height;
  double su = 0, n = 0;
  int right_edge_hits = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (out.labels[v * w + u] == static_cast<std::uint8_t>(Label::kBackground)) continue;
      su += u, n += 1;
      if (u == w - 1) ++right_edge_hits;
      EXPECT_GE(u, w / 2) << "tube pixel on the left half at v = " << v;
    }
  ASSERT_GT(n, 100);
  EXPECT_GT(right_edge_hits, 0);  // it enters across the right edge
  const Eigen::Vector2d tip = Project(cam.intrinsics, cam.X_W_camera.inverse() * p_W_tip);
  EXPECT_NEAR(tip.x(), 0.5 * (w - 1), 0.05 * w);  // tip near the centre
}

}  // namespace
}  // namespace ctcr::engine::render
