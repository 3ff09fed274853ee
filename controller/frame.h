#pragma once
// What the controller receives from a camera (simulated, recorded or live):
// one RGB-D frame and the fixed calibration of the camera that took it.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace ctcr::controller {

/// One RGB-D frame. Pixel (u, v) is column u, row v; index = v * width + u.
struct Frame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major RGB8, 3 * width * height bytes
  std::vector<float> depth_m;     ///< z-depth along the optical axis in m; 0 (or NaN) = invalid
  double stamp_s = 0.0;           ///< acquisition time in s; a fresh frame has a larger stamp
};

/// Pinhole camera, OpenCV convention: z forward, x right, y down; pixel
/// centres at integer coordinates.
struct CameraCalibration {
  int width = 540;
  int height = 540;
  double fx = 500.0;  ///< px
  double fy = 500.0;  ///< px
  double cx = 269.5;  ///< px
  double cy = 269.5;  ///< px
  Eigen::Isometry3d X_B_camera = Eigen::Isometry3d::Identity();  ///< camera pose in the robot base frame
  /// Unit direction of gravity in the base frame: the rig's level, known as the
  /// camera pose is. Only the "lowest" blood target point uses it.
  Eigen::Vector3d gravity_B = Eigen::Vector3d::UnitZ();
};

}  // namespace ctcr::controller
