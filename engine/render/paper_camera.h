#pragma once
// The paper's camera: a RealSense-D405-like 1280x720 pinhole, centre-cropped
// to 720x720, resized to 540x540 and turned a quarter so that the robot
// enters from the right; expressed as equivalent 540x540 intrinsics and a
// (rotated) OpenCV camera frame, so the renderer draws the final image
// directly.

#include "engine/render/render_types.h"

#include <string>

namespace ctcr::engine::render {

struct PaperCameraConfig {
  int native_width_px = 1280;
  int native_height_px = 720;
  double native_fx_px = 640.0;   ///< D405-like (about 90 deg horizontal field of view)
  double native_fy_px = 640.0;
  double native_cx_px = 639.5;
  double native_cy_px = 359.5;
  int crop_px = 720;             ///< centre square kept
  int output_px = 540;           ///< final square size
  /// Quarter turn applied to the cropped image: "cw90" turns the top of the
  /// native image (the side facing the robot) to the right.
  std::string rotation = "cw90";
  /// Rotation about the native camera x axis applied to a straight-down view
  /// whose native image top faces the robot (deg); negative tips the optical
  /// axis away from the robot, so the camera sits on the robot's side.
  double tilt_deg = -20.0;
  double distance_m = 0.08;  ///< camera centre to the look-at point, m (D405 works from 7 cm)

  template <class A>
  void Serialize(A& a) {
    a("native_width_px", native_width_px, 16, 8192, "Native sensor width (px)");
    a("native_height_px", native_height_px, 16, 8192, "Native sensor height (px)");
    a("native_fx_px", native_fx_px, 1.0, 1e5, "Native focal length x (px)");
    a("native_fy_px", native_fy_px, 1.0, 1e5, "Native focal length y (px)");
    a("native_cx_px", native_cx_px, -1e4, 1e4, "Native principal point x (px)");
    a("native_cy_px", native_cy_px, -1e4, 1e4, "Native principal point y (px)");
    a("crop_px", crop_px, 16, 8192, "Centre crop size (px)");
    a("output_px", output_px, 16, 8192, "Output size after resizing (px)");
    a.Choice("rotation", rotation, {"none", "cw90", "ccw90", "180"},
             "Quarter turn of the cropped image");
    a("tilt_deg", tilt_deg, -89.0, 89.0, "Tilt about the native camera x axis (deg)");
    a("distance_m", distance_m, 0.01, 10.0, "Camera centre to the look-at point (m)");
  }
  std::string Check() const {
    if (crop_px > native_width_px || crop_px > native_height_px)
      return "crop_px must not exceed the native image size";
    return "";
  }
};

/// Intrinsics and pose of one camera.
struct CameraModel {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d X_W_camera = Eigen::Isometry3d::Identity();
};

/// Equivalent intrinsics of the cropped, resized and turned image.
/// @throws std::invalid_argument on an inconsistent config.
CameraIntrinsics PaperIntrinsics(const PaperCameraConfig& config);

/// Pose of a camera at p_W_eye looking at p_W_target, image "up" as close as
/// possible to up_W (OpenCV frame: z to the target, y = image down).
/// @throws std::invalid_argument if eye == target or up_W is along the view.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& p_W_eye, const Eigen::Vector3d& p_W_target,
                         const Eigen::Vector3d& up_W);

/// The paper camera looking at p_W_target, with the robot on the right of the
/// final image. robot_dir_W: horizontal direction from the target towards the
/// robot base (its vertical part is ignored). W is z up.
/// @throws std::invalid_argument if robot_dir_W is vertical or zero.
CameraModel MakePaperCamera(const PaperCameraConfig& config, const Eigen::Vector3d& p_W_target,
                            const Eigen::Vector3d& robot_dir_W);

/// Pixel of a point given in the camera frame (OpenCV). z must be > 0.
Eigen::Vector2d Project(const CameraIntrinsics& k, const Eigen::Vector3d& p_C);

}  // namespace ctcr::engine::render
