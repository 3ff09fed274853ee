#pragma once
// The "liquid around the tip" window: how much liquid the suction can reach
// from where the tip is in the image, and the liquid surface there.

#include <Eigen/Core>

#include "controller/frame.h"
#include "controller/image_mask.h"

namespace ctcr::controller {

struct LiquidWindow {
  int liquid_px = 0;                 ///< liquid pixels in the window
  bool surface_found = false;        ///< some of them have depth
  Eigen::Vector3d p_B_surface = Eigen::Vector3d::Zero();  ///< surface under the tip pixel, m
};

/// Counts `liquid` pixels in the square of half-size `half_px` around
/// `tip_px` (clipped to the image) and lifts the median of their depths at
/// the tip pixel.
LiquidWindow LiquidAroundTip(const ImageMask& liquid, const Frame& frame,
                             const CameraCalibration& calib, const Eigen::Vector2d& tip_px,
                             int half_px);

}  // namespace ctcr::controller
