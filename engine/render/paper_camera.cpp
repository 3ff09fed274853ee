#include "engine/render/paper_camera.h"

#include <cmath>
#include <stdexcept>

namespace ctcr::engine::render {
namespace {

/// Rotation of the turned camera frame in the cropped camera frame, and the
/// matching change of intrinsics for an N x N image.
Eigen::Matrix3d TurnCamera(const std::string& rotation, int n, CameraIntrinsics& k) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // columns: new axes in the old frame
  const double last = n - 1.0;
  const CameraIntrinsics k0 = k;
  if (rotation == "none") return R;
  if (rotation == "cw90") {  // u' = N-1-v, v' = u: old top row becomes the right column
    k.fx = k0.fy; k.fy = k0.fx; k.cx = last - k0.cy; k.cy = k0.cx;
    R.col(0) = Eigen::Vector3d(0, -1, 0);
    R.col(1) = Eigen::Vector3d(1, 0, 0);
  } else if (rotation == "ccw90") {  // u' = v, v' = N-1-u
    k.fx = k0.fy; k.fy = k0.fx; k.cx = k0.cy; k.cy = last - k0.cx;
    R.col(0) = Eigen::Vector3d(0, 1, 0);
    R.col(1) = Eigen::Vector3d(-1, 0, 0);
  } else if (rotation == "180") {
    k.cx = last - k0.cx; k.cy = last - k0.cy;
    R.col(0) = Eigen::Vector3d(-1, 0, 0);
    R.col(1) = Eigen::Vector3d(0, -1, 0);
  } else {
    throw std::invalid_argument("PaperCameraConfig.rotation: '" + rotation +
                                "' is not one of none, cw90, ccw90, 180");
  }
  return R;
}

}  // namespace

CameraIntrinsics PaperIntrinsics(const PaperCameraConfig& c) {
  if (std::string err = c.Check(); !err.empty())
    throw std::invalid_argument("PaperCameraConfig: " + err);
  if (c.output_px <= 0) throw std::invalid_argument("PaperCameraConfig.output_px must be > 0");
  const double ox = 0.5 * (c.native_width_px - c.crop_px);   // px cut from the left
  const double oy = 0.5 * (c.native_height_px - c.crop_px);  // px cut from the top
  const double s = static_cast<double>(c.output_px) / c.crop_px;
  CameraIntrinsics k;
  k.width = k.height = c.output_px;
  k.fx = s * c.native_fx_px;
  k.fy = s * c.native_fy_px;
  // Pixel centres: u_out + 0.5 = s (u_crop + 0.5).
  k.cx = s * (c.native_cx_px - ox + 0.5) - 0.5;
  k.cy = s * (c.native_cy_px - oy + 0.5) - 0.5;
  TurnCamera(c.rotation, c.output_px, k);
  return k;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_W_eye, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W) {
  const Eigen::Vector3d view = p_W_target - p_W_eye;
  if (view.norm() < 1e-12) throw std::invalid_argument("LookAt: eye and target coincide");
  const Eigen::Vector3d z = view.normalized();
  const Eigen::Vector3d up_perp = up_W - up_W.dot(z) * z;
  if (up_perp.norm() < 1e-9 * std::max(1.0, up_W.norm()))
    throw std::invalid_argument("LookAt: up_W is zero or along the view direction");
  const Eigen::Vector3d y = -up_perp.normalized();  // image y points down
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = y.cross(z);
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = p_W_eye;
  return X;
}

CameraModel MakePaperCamera(const PaperCameraConfig& c, const Eigen::Vector3d& p_W_target,
                            const Eigen::Vector3d& robot_dir_W) {
  CameraModel cam;
  cam.intrinsics = PaperIntrinsics(c);
  const Eigen::Vector3d h(robot_dir_W.x(), robot_dir_W.y(), 0.0);
  if (h.norm() < 1e-9)
    throw std::invalid_argument("MakePaperCamera: robot_dir_W has no horizontal part");
  // Straight-down native view with the top of the native image facing the robot.
  Eigen::Matrix3d R_W_nadir;
  R_W_nadir.col(2) = -Eigen::Vector3d::UnitZ();
  R_W_nadir.col(1) = -h.normalized();
  R_W_nadir.col(0) = R_W_nadir.col(1).cross(R_W_nadir.col(2));
  const double tilt = c.tilt_deg * M_PI / 180.0;
  const Eigen::Matrix3d R_W_native =
      R_W_nadir * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  CameraIntrinsics scratch = cam.intrinsics;  // turn already applied to intrinsics above
  const Eigen::Matrix3d R_native_final = TurnCamera(c.rotation, c.output_px, scratch);
  cam.X_W_camera.linear() = R_W_native * R_native_final;
  cam.X_W_camera.translation() = p_W_target - c.distance_m * R_W_native.col(2);
  return cam;
}

Eigen::Vector2d Project(const CameraIntrinsics& k, const Eigen::Vector3d& p_C) {
  return {k.fx * p_C.x() / p_C.z() + k.cx, k.fy * p_C.y() / p_C.z() + k.cy};
}

}  // namespace ctcr::engine::render
