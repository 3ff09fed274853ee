#pragma once
// Test helper: paints RGB-D frames of a tiny scene with known masks -- a white
// phantom plane, red liquid discs, and a grey tube with the green and yellow
// rings -- with a z-buffer, so submerged parts of the tube are hidden by the
// liquid as in the renderer. Colours are the renderer's defaults in 0..255.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "controller/frame.h"
#include "controller/image_mask.h"

namespace ctcr::controller::testing {

inline constexpr std::uint8_t kPhantomRgb[3] = {235, 230, 214};
inline constexpr std::uint8_t kLiquidRgb[3] = {128, 5, 8};
inline constexpr std::uint8_t kTubeRgb[3] = {158, 161, 168};
inline constexpr std::uint8_t kGreenRgb[3] = {26, 191, 51};
inline constexpr std::uint8_t kYellowRgb[3] = {242, 217, 26};

/// Camera looking along +x_B (the test's "down") from x = -0.1 m, the robot
/// entering from the right of the image: x_C = -z_B, y_C = y_B, z_C = x_B.
/// fx != fy and cx != cy, so that code swapping them fails the tests.
inline CameraCalibration TestCalibration() {
  CameraCalibration c;
  c.width = 540;
  c.height = 540;
  c.fx = 480.0;
  c.fy = 495.0;
  c.cx = 270.5;
  c.cy = 268.5;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);
  R.col(1) = Eigen::Vector3d(0, 1, 0);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  c.X_B_camera = Eigen::Isometry3d::Identity();
  c.X_B_camera.linear() = R;
  c.X_B_camera.translation() = Eigen::Vector3d(-0.1, 0.0, 0.09);
  return c;
}

/// A liquid disc on the plane x_B = surface_x_m (perpendicular to the view),
/// centred at (y, z) in B, radius in m. depth_valid = false paints a depth hole.
struct LiquidDisc {
  double y_m = 0.0;
  double z_m = 0.095;
  double radius_m = 0.005;
  double surface_x_m = 0.016;
  bool depth_valid = true;
};

struct ToolPose {
  bool present = false;
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent_B = Eigen::Vector3d::UnitZ();  ///< distal direction
  double radius_m = 0.6e-3;
  double green_end_m = 2e-3;    ///< rings by arc length from the tip
  double yellow_end_m = 5e-3;
  double length_m = 0.03;       ///< drawn length of the body
};

struct SyntheticScene {
  CameraCalibration calib = TestCalibration();
  double phantom_x_m = 0.03;    ///< phantom plane x_B (behind everything)
  std::vector<LiquidDisc> liquid;
  ToolPose tool;
};

/// The frame and its ground-truth masks.
struct SyntheticFrame {
  Frame frame;
  ImageMask liquid, tube, green, yellow;
};

inline SyntheticFrame Paint(const SyntheticScene& s, double stamp_s) {
  const CameraCalibration& c = s.calib;
  const int w = c.width, h = c.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  SyntheticFrame out;
  out.frame.width = w;
  out.frame.height = h;
  out.frame.stamp_s = stamp_s;
  out.frame.rgb.assign(3 * n, 0);
  out.frame.depth_m.assign(n, 0.0f);
  out.liquid = out.tube = out.green = out.yellow = ImageMask::Zeros(w, h);
  std::vector<float> zbuf(n, 1e9f);
  std::vector<std::uint8_t> cls(n, 0);  // 0 phantom, 1 liquid, 2 tube, 3 green, 4 yellow
  const Eigen::Isometry3d X_C_B = c.X_B_camera.inverse();
  const double cam_x = c.X_B_camera.translation().x();

  auto put = [&](std::size_t i, float z, std::uint8_t k, bool write_depth) {
    if (z >= zbuf[i]) return;
    zbuf[i] = z;
    cls[i] = k;
    out.frame.depth_m[i] = write_depth ? z : 0.0f;
  };
  // Phantom plane and liquid discs are perpendicular to the optical axis, so
  // their z-depth is constant.
  for (std::size_t i = 0; i < n; ++i) put(i, static_cast<float>(s.phantom_x_m - cam_x), 0, true);
  for (const LiquidDisc& d : s.liquid) {
    const double z = d.surface_x_m - cam_x;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        // Pinhole written out here, not UnprojectToBase: the painter must not
        // share a bug with the code under test.
        const Eigen::Vector3d p_C((u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z);
        const Eigen::Vector3d p_B = c.X_B_camera * p_C;
        const double dy = p_B.y() - d.y_m, dz = p_B.z() - d.z_m;
        if (dy * dy + dz * dz <= d.radius_m * d.radius_m)
          put(static_cast<std::size_t>(v) * w + u, static_cast<float>(z), 1, d.depth_valid);
      }
  }
  if (s.tool.present) {
    const ToolPose& t = s.tool;
    const Eigen::Vector3d dir = t.tangent_B.normalized();
    constexpr double kSampleStep_m = 5e-5;  // well below a pixel (~0.25 mm)
    for (double a = 0.0; a <= t.length_m; a += kSampleStep_m) {
      const Eigen::Vector3d p_C = X_C_B * (t.p_B_tip - dir * a);
      if (p_C.z() <= 0.0) continue;
      const double u0 = c.fx * p_C.x() / p_C.z() + c.cx, v0 = c.fy * p_C.y() / p_C.z() + c.cy;
      // The cross-section's radius in pixels, per axis (fx != fy: an ellipse).
      const double ru_px = c.fx * t.radius_m / p_C.z(), rv_px = c.fy * t.radius_m / p_C.z();
      const std::uint8_t k = a < t.green_end_m ? 3 : a < t.yellow_end_m ? 4 : 2;
      for (int v = static_cast<int>(std::floor(v0 - rv_px)); v <= static_cast<int>(std::ceil(v0 + rv_px)); ++v)
        for (int u = static_cast<int>(std::floor(u0 - ru_px)); u <= static_cast<int>(std::ceil(u0 + ru_px)); ++u) {
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          const double du = (u - u0) / ru_px, dv = (v - v0) / rv_px;
          const double q = du * du + dv * dv;
          if (q > 1.0) continue;
          // Front surface of the cylinder: r sqrt(1 - q) ahead of the axis.
          put(static_cast<std::size_t>(v) * w + u,
              static_cast<float>(p_C.z() - t.radius_m * std::sqrt(1.0 - q)), k, true);
        }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* col = cls[i] == 0   ? kPhantomRgb
                              : cls[i] == 1 ? kLiquidRgb
                              : cls[i] == 2 ? kTubeRgb
                              : cls[i] == 3 ? kGreenRgb
                                            : kYellowRgb;
    std::copy(col, col + 3, out.frame.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
    out.liquid.data[i] = cls[i] == 1;
    out.tube.data[i] = cls[i] == 2;
    out.green.data[i] = cls[i] == 3;
    out.yellow.data[i] = cls[i] == 4;
  }
  return out;
}

}  // namespace ctcr::controller::testing
