#pragma once
// The tip's 3-D position from the ring pixels and depth. The rings are
// painted by arc length from the tip (green distal, yellow proximal), so the
// tip lies ahead of the green ring's centre along the tube axis.

#include <string>

#include <Eigen/Core>

#include "controller/frame.h"
#include "controller/segmenter.h"

namespace ctcr::controller {

struct TipEstimatorConfig {
  int min_marker_px = 4;              ///< fewer ring pixels: the ring is not visible
  double marker_radius_mm = 0.6;      ///< tube radius under the rings (inner tube OD / 2)
  /// Defaults follow the renderer (green ring 0..2 mm from the tip, yellow 2..5 mm).
  double green_center_to_tip_mm = 1.0;
  double yellow_center_to_tip_mm = 3.5;
  double min_ring_separation_mm = 1.0;  ///< below: the ring-to-ring axis is too noisy

  template <class A>
  void Serialize(A& a) {
    a("min_marker_px", min_marker_px, 1, 100000, "Ring pixels needed to call a ring visible");
    a("marker_radius_mm", marker_radius_mm, 0.0, 10.0, "Tube radius under the rings (mm)");
    a("green_center_to_tip_mm", green_center_to_tip_mm, 0.0, 100.0,
      "Arc length from the green ring's centre to the tip (mm)");
    a("yellow_center_to_tip_mm", yellow_center_to_tip_mm, 0.0, 100.0,
      "Arc length from the yellow ring's centre to the tip (mm)");
    a("min_ring_separation_mm", min_ring_separation_mm, 0.0, 100.0,
      "Smallest ring-centre distance for taking the axis from the two rings (mm)");
  }
};

struct RingDetection {
  bool visible = false;              ///< >= min_marker_px pixels in its largest blob
  int pixel_count = 0;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  bool has_depth = false;
  Eigen::Vector3d p_B_axis = Eigen::Vector3d::Zero();  ///< ring centre on the tube axis, m
};

struct TipDetection {
  RingDetection green;
  RingDetection yellow;
  bool found = false;                ///< p_B_tip comes from vision
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();   ///< m
  std::string source = "none";       ///< "green+yellow", "green", "yellow" or "none"
};

/// One ring from its mask (largest 8-connected blob).
RingDetection DetectRing(const ImageMask& mask, const Frame& frame, const CameraCalibration& calib,
                         const TipEstimatorConfig& config);

/// `tangent_B` is the tube's distal direction from the controller's model,
/// used when only one ring gives a 3-D point.
TipDetection EstimateTip(const ToolMasks& masks, const Frame& frame,
                         const CameraCalibration& calib, const TipEstimatorConfig& config,
                         const Eigen::Vector3d& tangent_B);

}  // namespace ctcr::controller
