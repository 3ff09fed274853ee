#include "controller/blood_segmentation.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "controller/camera_geometry.h"
#include "controller/detail/mask_ops.h"

namespace ctcr::controller {

namespace {
// Enough depth samples for a stable median of a large region, few enough to be cheap.
constexpr int kRegionDepthSamples = 4000;
}  // namespace

ImageMask RedRatioMask(const Frame& frame, double red_ratio_threshold, int min_rgb_sum) {
  ImageMask m = ImageMask::Zeros(frame.width, frame.height);
  // r / (r+g+b) > t  <=>  r * 2^16 > round(t * 2^16) * (r+g+b): integer-exact
  // up to the threshold's 2^-16 quantisation, and branch-free per pixel.
  const int t = static_cast<int>(std::lround(red_ratio_threshold * 65536.0));
  const std::uint8_t* p = frame.rgb.data();
  const std::size_t n = m.data.size();
  for (std::size_t i = 0; i < n; ++i, p += 3) {
    const int sum = p[0] + p[1] + p[2];
    m.data[i] = static_cast<std::uint8_t>((sum >= min_rgb_sum) &
                                          (static_cast<long long>(p[0]) * 65536 >
                                           static_cast<long long>(t) * sum));
  }
  return m;
}

BloodDetection SegmentBlood(const Frame& frame, const CameraCalibration& calib,
                            const BloodSegmentationConfig& config,
                            const TargetExclusion& exclude, const TargetPreference& prefer) {
  BloodDetection out;
  ImageMask raw = RedRatioMask(frame, config.red_ratio_threshold, config.min_rgb_sum);
  cv::Mat mask = detail::MaskView(raw);
  detail::OpenClose(mask, config.open_radius_px, config.close_radius_px);

  cv::Mat labels;
  std::vector<detail::Component> regions =
      detail::Components(mask, config.min_region_px, &labels);
  detail::PaintComponents(labels, regions, &out.liquid);
  out.region_count = static_cast<int>(regions.size());
  for (const auto& r : regions) out.liquid_px += r.area_px;
  out.liquid_fraction =
      static_cast<double>(out.liquid_px) / (static_cast<double>(frame.width) * frame.height);

  // The preferred region first; the rest keep their largest-first order.
  if (prefer.active && config.keep_target_radius_px > 0) {
    const cv::Point2d p(prefer.px.x(), prefer.px.y());
    const double r2 = double(config.keep_target_radius_px) * config.keep_target_radius_px;
    const auto near = std::find_if(regions.begin(), regions.end(), [&](const detail::Component& c) {
      const double bx = std::max({double(c.box.x) - p.x, 0.0, p.x - double(c.box.x + c.box.width - 1)});
      const double by = std::max({double(c.box.y) - p.y, 0.0, p.y - double(c.box.y + c.box.height - 1)});
      if (bx * bx + by * by > r2) return false;  // its box is already too far
      const cv::Point q = detail::NearestPixelOf(labels, c, p);
      return (q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y) <= r2;
    });
    if (near != regions.end()) {
      out.kept_target = near != regions.begin();
      std::rotate(regions.begin(), near, near + 1);
    } else if (prefer.tool != nullptr) {
      const int r = config.keep_target_radius_px;
      out.target_hidden = detail::AnyPixelWithin(prefer.tool->tube, p, r) ||
                          detail::AnyPixelWithin(prefer.tool->green, p, r) ||
                          detail::AnyPixelWithin(prefer.tool->yellow, p, r);
    }
  }

  const cv::Rect whole(0, 0, frame.width, frame.height);
  const int w = config.depth_window_px;
  for (const detail::Component& region : regions) {  // largest first
    const cv::Point t =
        config.target_point == "innermost" ? detail::InnermostPixelOf(labels, region)
        : config.target_point == "lowest"
            ? detail::LowestPoolPixelOf(labels, region, frame, calib,
                                        config.lowest_pool_tolerance_mm * 1e-3)
            : detail::NearestPixelOf(labels, region, region.centroid_px);
    // Local median first (the surface is tilted in view, so the region median
    // is off by the tilt); the whole region's median when the window is a hole.
    // Only the region's own pixels count, so a tube in front of the pool does not.
    double z = detail::MedianDepthOf(labels, region, frame, (2 * w + 1) * (2 * w + 1),
                                     cv::Rect(t.x - w, t.y - w, 2 * w + 1, 2 * w + 1));
    if (z <= 0.0) z = detail::MedianDepthOf(labels, region, frame, kRegionDepthSamples, whole);
    const bool has_depth = z > 0.0;
    const Eigen::Vector3d p_B =
        has_depth ? UnprojectToBase(calib, t.x, t.y, z) : Eigen::Vector3d::Zero();
    // A depth hole cannot be placed, so it is never excluded.
    if (has_depth && std::any_of(exclude.p_B.begin(), exclude.p_B.end(),
                                 [&](const Eigen::Vector3d& q) {
                                   return (q - p_B).norm() <= exclude.radius_m;
                                 })) {
      ++out.excluded_regions;
      continue;
    }
    out.found = true;
    out.target_area_px = region.area_px;
    out.centroid_px = {region.centroid_px.x, region.centroid_px.y};
    out.target_px = {t.x, t.y};
    out.has_depth = has_depth;
    out.target_depth_m = has_depth ? z : 0.0;
    out.p_B_target = p_B;
    break;
  }
  return out;
}

}  // namespace ctcr::controller
