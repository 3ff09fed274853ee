#include "controller/tip_estimator.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "controller/camera_geometry.h"
#include "controller/detail/mask_ops.h"

namespace ctcr::controller {

namespace {
// Median over the visible half of a cylinder seen side on: the front surface
// lies r * sqrt(1 - x^2) ahead of the axis for x uniform in [-1, 1] across the
// silhouette, whose median is sqrt(3)/2 r.
constexpr double kSurfaceToAxisFraction = 0.8660254037844386;
}  // namespace

RingDetection DetectRing(const ImageMask& mask, const Frame& frame, const CameraCalibration& calib,
                         const TipEstimatorConfig& config) {
  RingDetection out;
  // Rings cover a few dozen pixels: label only their bounding box.
  int u0 = mask.width, v0 = mask.height, u1 = -1, v1 = -1;
  for (int v = 0; v < mask.height; ++v) {
    const std::uint8_t* row = mask.data.data() + static_cast<std::size_t>(v) * mask.width;
    for (int u = 0; u < mask.width; ++u)
      if (row[u]) {
        u0 = std::min(u0, u); u1 = std::max(u1, u);
        v0 = std::min(v0, v); v1 = std::max(v1, v);
      }
  }
  if (u1 < 0) return out;
  const cv::Rect roi(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
  const cv::Mat full(mask.height, mask.width, CV_8UC1, const_cast<std::uint8_t*>(mask.data.data()));
  cv::Mat labels;
  const auto comps = detail::Components(full(roi), config.min_marker_px, &labels);
  if (comps.empty()) return out;
  detail::Component c = comps.front();
  out.visible = true;
  out.pixel_count = c.area_px;
  out.centroid_px = {c.centroid_px.x + roi.x, c.centroid_px.y + roi.y};

  // Depth median over the whole blob (labels are ROI-local, the frame is not): a ring is
  // ~100 px at the paper's camera, so no cap on the samples is needed (the one here leaned
  // the median to the blob's top rows: it broke out of the inner loop only).
  std::vector<float> d;
  for (int y = c.box.y; y < c.box.y + c.box.height; ++y)
    for (int x = c.box.x; x < c.box.x + c.box.width; ++x) {
      if (labels.at<int>(y, x) != c.label) continue;
      const float z = frame.depth_m[static_cast<std::size_t>(y + roi.y) * frame.width + x + roi.x];
      if (IsValidDepth(z)) d.push_back(z);
    }
  if (d.empty()) return out;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  const Eigen::Vector3d p_B_surface =
      UnprojectToBase(calib, out.centroid_px.x(), out.centroid_px.y(), *mid);
  const Eigen::Vector3d ray_B = ViewRayInBase(calib, out.centroid_px.x(), out.centroid_px.y());
  out.has_depth = true;
  out.p_B_axis = p_B_surface + ray_B * (kSurfaceToAxisFraction * config.marker_radius_mm * 1e-3);
  return out;
}

TipDetection EstimateTip(const ToolMasks& masks, const Frame& frame,
                         const CameraCalibration& calib, const TipEstimatorConfig& config,
                         const Eigen::Vector3d& tangent_B) {
  TipDetection t;
  t.green = DetectRing(masks.green, frame, calib, config);
  t.yellow = DetectRing(masks.yellow, frame, calib, config);
  const double g_mm = config.green_center_to_tip_mm * 1e-3;
  const double y_mm = config.yellow_center_to_tip_mm * 1e-3;
  // A degenerate model tangent falls back to the insertion axis +z_B.
  Eigen::Vector3d axis_B =
      tangent_B.norm() > 1e-12 ? tangent_B.normalized() : Eigen::Vector3d::UnitZ();
  if (t.green.has_depth && t.yellow.has_depth) {
    const Eigen::Vector3d d = t.green.p_B_axis - t.yellow.p_B_axis;
    if (d.norm() >= config.min_ring_separation_mm * 1e-3) axis_B = d.normalized();
    t.found = true;
    t.source = "green+yellow";
    t.p_B_tip = t.green.p_B_axis + axis_B * g_mm;
  } else if (t.green.has_depth) {
    t.found = true;
    t.source = "green";
    t.p_B_tip = t.green.p_B_axis + axis_B * g_mm;
  } else if (t.yellow.has_depth) {
    t.found = true;
    t.source = "yellow";
    t.p_B_tip = t.yellow.p_B_axis + axis_B * y_mm;
  }
  return t;
}

}  // namespace ctcr::controller
