#include "controller/camera_geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ctcr::controller {

Eigen::Vector3d UnprojectToCamera(const CameraCalibration& calib, double u_px, double v_px,
                                  double depth_m) {
  return {(u_px - calib.cx) / calib.fx * depth_m, (v_px - calib.cy) / calib.fy * depth_m,
          depth_m};
}

Eigen::Vector3d UnprojectToBase(const CameraCalibration& calib, double u_px, double v_px,
                                double depth_m) {
  return calib.X_B_camera * UnprojectToCamera(calib, u_px, v_px, depth_m);
}

std::optional<Eigen::Vector2d> ProjectFromBase(const CameraCalibration& calib,
                                               const Eigen::Vector3d& p_B) {
  const Eigen::Vector3d p_C = calib.X_B_camera.inverse() * p_B;
  if (!(p_C.z() > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(calib.fx * p_C.x() / p_C.z() + calib.cx,
                         calib.fy * p_C.y() / p_C.z() + calib.cy);
}

Eigen::Vector3d ViewRayInBase(const CameraCalibration& calib, double u_px, double v_px) {
  return (calib.X_B_camera.linear() * UnprojectToCamera(calib, u_px, v_px, 1.0)).normalized();
}

std::optional<double> MedianDepthAround(const Frame& frame, int u, int v, int half_px) {
  std::vector<float> d;
  d.reserve(static_cast<std::size_t>((2 * half_px + 1) * (2 * half_px + 1)));
  const int u0 = std::max(0, u - half_px), u1 = std::min(frame.width - 1, u + half_px);
  const int v0 = std::max(0, v - half_px), v1 = std::min(frame.height - 1, v + half_px);
  for (int y = v0; y <= v1; ++y)
    for (int x = u0; x <= u1; ++x) {
      const float z = frame.depth_m[static_cast<std::size_t>(y) * frame.width + x];
      if (IsValidDepth(z)) d.push_back(z);
    }
  if (d.empty()) return std::nullopt;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return static_cast<double>(*mid);
}

std::string CheckFrame(const Frame& frame, const CameraCalibration& calib) {
  if (frame.width <= 0 || frame.height <= 0) return "frame has no pixels";
  if (frame.width != calib.width || frame.height != calib.height)
    return "frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
           " but the calibration is " + std::to_string(calib.width) + "x" +
           std::to_string(calib.height);
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  if (frame.rgb.size() != 3 * n) return "rgb buffer has the wrong size";
  if (frame.depth_m.size() != n) return "depth buffer has the wrong size";
  if (!std::isfinite(frame.stamp_s)) return "frame stamp is not finite";
  return "";
}

}  // namespace ctcr::controller
