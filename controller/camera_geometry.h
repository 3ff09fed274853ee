#pragma once
// Pixels <-> 3-D points with a pinhole calibration, and robust depth reads.

#include <optional>
#include <string>

#include <Eigen/Core>

#include "controller/frame.h"

namespace ctcr::controller {

/// Point in the camera frame for pixel (u, v) at z-depth `depth_m` (m).
Eigen::Vector3d UnprojectToCamera(const CameraCalibration& calib, double u_px, double v_px,
                                  double depth_m);

/// Same point expressed in the robot base frame B.
Eigen::Vector3d UnprojectToBase(const CameraCalibration& calib, double u_px, double v_px,
                                double depth_m);

/// Pixel (u, v) of a base-frame point; nullopt when it lies behind the camera.
std::optional<Eigen::Vector2d> ProjectFromBase(const CameraCalibration& calib,
                                               const Eigen::Vector3d& p_B);

/// Unit viewing ray through pixel (u, v), expressed in B.
Eigen::Vector3d ViewRayInBase(const CameraCalibration& calib, double u_px, double v_px);

/// True for a usable depth sample: finite and > 0.
inline bool IsValidDepth(float d) { return d > 0.0f && d < 1e30f; }

/// Median of the valid depths in the square window of half-size `half_px`
/// around (u, v); nullopt when none is valid (a depth hole).
std::optional<double> MedianDepthAround(const Frame& frame, int u, int v, int half_px);

/// "" when the frame is usable with this calibration, else what is wrong.
std::string CheckFrame(const Frame& frame, const CameraCalibration& calib);

}  // namespace ctcr::controller
