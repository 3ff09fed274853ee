#pragma once
// Blood (liquid) by colour: red ratio r / (r + g + b) above a threshold, a
// morphological clean-up, connected regions, the largest one as the target,
// its centre from the mask lifted to 3-D with depth and calibration.

#include <span>
#include <string>

#include <Eigen/Core>

#include "controller/frame.h"
#include "controller/image_mask.h"
#include "controller/segmenter.h"

namespace ctcr::controller {

struct BloodSegmentationConfig {
  /// Default 0.55: the renderer's liquid sits at red ratio 0.91 without
  /// specular light but comes down to 0.56-0.64 under the camera-facing fill
  /// highlight, the white phantom at ~0.345 whatever the lighting, and the
  /// yellow marker (r ~ g, b low) at <= 0.50. 0.55 keeps 0.05 to the yellow
  /// marker but only 0.01 to the worst liquid pixel (see README.md).
  double red_ratio_threshold = 0.55;
  int min_rgb_sum = 20;        ///< darker pixels have no reliable colour ratio (ambient-lit liquid sums ~35)
  int open_radius_px = 1;      ///< removes isolated speckles
  int close_radius_px = 2;     ///< fills specular holes inside the pool
  int min_region_px = 15;      ///< smaller regions are noise (~1 mm^2 at the paper camera)
  /// centroid: the paper's region centre; innermost: farthest from the region's
  /// border; lowest: the centre of the region's lowest pool (by gravity,
  /// CameraCalibration::gravity_B), so a wet floor joining two pools into one
  /// region does not put the target on the floor between them.
  std::string target_point = "centroid";
  /// lowest: liquid surface up to this above the region's lowest still counts as
  /// its lowest pool (mm). Above the depth noise of a level surface, well below a
  /// pool's depth below a wet floor (controller/README.md).
  double lowest_pool_tolerance_mm = 0.5;
  int depth_window_px = 4;     ///< half-size of the window whose median depth lifts the target
  double max_liquid_fraction = 0.6;  ///< more of the image "liquid" than this is implausible
  /// A region within this of the pixel the robot is moving to stays the
  /// target though another has grown larger: two pools of similar size would
  /// otherwise swap targets from frame to frame and the robot never arrives.
  /// 0 turns the preference off.
  int keep_target_radius_px = 8;

  template <class A>
  void Serialize(A& a) {
    a("red_ratio_threshold", red_ratio_threshold, 0.34, 1.0,
      "A pixel is liquid when r / (r + g + b) exceeds this");
    a("min_rgb_sum", min_rgb_sum, 0, 765, "Pixels with r + g + b below this are never liquid");
    a("open_radius_px", open_radius_px, 0, 10, "Morphological opening radius (speckle removal)");
    a("close_radius_px", close_radius_px, 0, 10, "Morphological closing radius (hole filling)");
    a("min_region_px", min_region_px, 1, 100000, "Smallest connected liquid region kept");
    a.Choice("target_point", target_point, {"centroid", "innermost", "lowest"},
             "Target pixel: region centroid (snapped into the region), its innermost pixel, or "
             "the centre of its lowest pool");
    a("lowest_pool_tolerance_mm", lowest_pool_tolerance_mm, 0.0, 100.0,
      "Target point lowest: surface up to this above the region's lowest is its lowest pool (mm)");
    a("depth_window_px", depth_window_px, 0, 50,
      "Half-size of the depth window around the target pixel");
    a("max_liquid_fraction", max_liquid_fraction, 0.01, 1.0,
      "Image fraction above which a liquid detection is treated as bad input");
    a("keep_target_radius_px", keep_target_radius_px, 0, 10000,
      "A region this close to the current target pixel stays the target (0: always the largest)");
  }
};

/// Places the decision unit has given up on (it could not remove the liquid
/// there): a region whose target point lies within radius_m of one of them is
/// skipped, and the next largest region becomes the target.
struct TargetExclusion {
  std::span<const Eigen::Vector3d> p_B;  ///< m, base frame (a view: the places stay the caller's)
  double radius_m = 0.0;                 ///< m
};

/// Where the robot is heading: the image pixel of its current target, if any.
struct TargetPreference {
  bool active = false;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
  /// The robot in this frame (tube and rings), or null. Where no region is
  /// near `px` but the robot is, the target is behind it, not gone: the
  /// approaching tube covers a small pool just before it arrives.
  const ToolMasks* tool = nullptr;
};

struct BloodDetection {
  ImageMask liquid;          ///< every kept liquid region (cleaned)
  int liquid_px = 0;         ///< pixels in `liquid`
  double liquid_fraction = 0.0;  ///< liquid_px / image pixels
  int region_count = 0;      ///< kept regions
  int excluded_regions = 0;  ///< kept regions skipped as targets (TargetExclusion)
  bool kept_target = false;  ///< the target is the preferred region, not the largest
  /// No region is near the preferred pixel, but the tool covers pixels within
  /// keep_target_radius_px of it: the preferred target is hidden, and the
  /// target fields below hold the best visible region (if any) for a caller
  /// that does not keep the hidden one.
  bool target_hidden = false;
  bool found = false;        ///< a target region exists
  int target_area_px = 0;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  ///< centroid of the target region
  Eigen::Vector2d target_px = Eigen::Vector2d::Zero();    ///< target pixel (inside the region)
  bool has_depth = false;    ///< false when the region is a depth hole
  double target_depth_m = 0.0;
  Eigen::Vector3d p_B_target = Eigen::Vector3d::Zero();   ///< liquid surface point in B, m
};

/// Red-ratio mask before clean-up (for tests and threshold studies).
ImageMask RedRatioMask(const Frame& frame, double red_ratio_threshold, int min_rgb_sum);

/// The full blood pipeline on one frame. The frame must pass CheckFrame().
/// Regions are tried largest first, except that the largest region within
/// keep_target_radius_px of an active preference goes before all; excluded
/// ones are counted, not targeted. With no region that near, a tool pixel that
/// near sets target_hidden.
BloodDetection SegmentBlood(const Frame& frame, const CameraCalibration& calib,
                            const BloodSegmentationConfig& config,
                            const TargetExclusion& exclude = {},
                            const TargetPreference& prefer = {});

}  // namespace ctcr::controller
