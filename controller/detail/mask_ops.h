#pragma once
// Internal to controller/: OpenCV helpers shared by the segmenters. Not part
// of the public API (public headers stay free of OpenCV types).

#include <vector>

#include <opencv2/core.hpp>

#include "controller/frame.h"
#include "controller/image_mask.h"

namespace ctcr::controller::detail {

/// Non-owning views of a frame's buffers (the frame must outlive them).
inline cv::Mat RgbView(const Frame& f) {
  return cv::Mat(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data()));
}
inline cv::Mat DepthView(const Frame& f) {
  return cv::Mat(f.height, f.width, CV_32FC1, const_cast<float*>(f.depth_m.data()));
}
inline cv::Mat MaskView(ImageMask& m) { return cv::Mat(m.height, m.width, CV_8UC1, m.data.data()); }

/// Opening then closing with elliptical kernels of the given radii (0 = skip).
void OpenClose(cv::Mat& mask, int open_radius_px, int close_radius_px);

struct Component {
  int label = 0;
  int area_px = 0;
  cv::Rect box;
  cv::Point2d centroid_px;
};

/// 8-connected components of `mask` (0/1 or 0/255) with area >= min_area_px,
/// largest first; `labels` receives the label image.
std::vector<Component> Components(const cv::Mat& mask, int min_area_px, cv::Mat* labels);

/// Sets `out` (0/1) to the pixels of the listed components.
void PaintComponents(const cv::Mat& labels, const std::vector<Component>& keep, ImageMask* out);

/// The pixel of component `c` nearest to `p` (p itself when inside).
cv::Point NearestPixelOf(const cv::Mat& labels, const Component& c, cv::Point2d p);

/// Whether any set pixel of `mask` lies within radius_px of `p` (pixel centres).
bool AnyPixelWithin(const ImageMask& mask, cv::Point2d p, int radius_px);

/// The pixel of component `c` farthest from its border.
cv::Point InnermostPixelOf(const cv::Mat& labels, const Component& c);

/// The pixel nearest the centre of the largest connected part of component `c`
/// whose liquid surface lies within tolerance_m above the region's lowest
/// (heights along -calib.gravity_B of the pixels lifted with their own depths;
/// the lowest is the 2nd percentile, so stray edge samples do not set it). The
/// centroid's nearest pixel when no pixel has depth.
cv::Point LowestPoolPixelOf(const cv::Mat& labels, const Component& c, const Frame& frame,
                            const CameraCalibration& calib, double tolerance_m);

/// Median of valid depths over the pixels of component `c` inside `clip`
/// (sampled with a stride so large regions stay cheap); < 0 when none is valid.
double MedianDepthOf(const cv::Mat& labels, const Component& c, const Frame& frame,
                     int max_samples, cv::Rect clip);

}  // namespace ctcr::controller::detail
