#include "controller/detail/mask_ops.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "controller/camera_geometry.h"

namespace ctcr::controller::detail {

void OpenClose(cv::Mat& mask, int open_radius_px, int close_radius_px) {
  if (open_radius_px > 0) {
    const cv::Mat k = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * open_radius_px + 1, 2 * open_radius_px + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k);
  }
  if (close_radius_px > 0) {
    const cv::Mat k = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * close_radius_px + 1, 2 * close_radius_px + 1));
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
  }
}

std::vector<Component> Components(const cv::Mat& mask, int min_area_px, cv::Mat* labels) {
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, *labels, stats, centroids, 8, CV_32S);
  std::vector<Component> out;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area_px) continue;
    out.push_back({i, area,
                   cv::Rect(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                            stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)),
                   cv::Point2d(centroids.at<double>(i, 0), centroids.at<double>(i, 1))});
  }
  // Largest first; ties by label so the order is deterministic.
  std::sort(out.begin(), out.end(), [](const Component& a, const Component& b) {
    return a.area_px != b.area_px ? a.area_px > b.area_px : a.label < b.label;
  });
  return out;
}

void PaintComponents(const cv::Mat& labels, const std::vector<Component>& keep, ImageMask* out) {
  *out = ImageMask::Zeros(labels.cols, labels.rows);
  for (const Component& c : keep)
    for (int y = c.box.y; y < c.box.y + c.box.height; ++y) {
      const int* row = labels.ptr<int>(y);
      std::uint8_t* o = out->data.data() + static_cast<std::size_t>(y) * labels.cols;
      for (int x = c.box.x; x < c.box.x + c.box.width; ++x)
        if (row[x] == c.label) o[x] = 1;
    }
}

cv::Point NearestPixelOf(const cv::Mat& labels, const Component& c, cv::Point2d p) {
  const cv::Point pi(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  if (c.box.contains(pi) && labels.at<int>(pi) == c.label) return pi;
  double best = 1e300;
  cv::Point best_p = pi;
  for (int y = c.box.y; y < c.box.y + c.box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = c.box.x; x < c.box.x + c.box.width; ++x) {
      if (row[x] != c.label) continue;
      const double d = (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y);
      if (d < best) { best = d; best_p = {x, y}; }
    }
  }
  return best_p;
}

bool AnyPixelWithin(const ImageMask& mask, cv::Point2d p, int radius_px) {
  const double r2 = double(radius_px) * radius_px;
  const int x0 = std::max(0, static_cast<int>(std::floor(p.x - radius_px)));
  const int x1 = std::min(mask.width - 1, static_cast<int>(std::ceil(p.x + radius_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor(p.y - radius_px)));
  const int y1 = std::min(mask.height - 1, static_cast<int>(std::ceil(p.y + radius_px)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (mask.at(x, y) && (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) <= r2) return true;
  return false;
}

cv::Point InnermostPixelOf(const cv::Mat& labels, const Component& c) {
  // Pad by one pixel so the image border counts as region border.
  const cv::Rect padded(c.box.x - 1, c.box.y - 1, c.box.width + 2, c.box.height + 2);
  cv::Mat region = cv::Mat::zeros(padded.size(), CV_8UC1);
  for (int y = c.box.y; y < c.box.y + c.box.height; ++y)
    for (int x = c.box.x; x < c.box.x + c.box.width; ++x)
      if (labels.at<int>(y, x) == c.label) region.at<std::uint8_t>(y - padded.y, x - padded.x) = 1;
  cv::Mat dist;
  cv::distanceTransform(region, dist, cv::DIST_L2, cv::DIST_MASK_5);
  cv::Point best;
  cv::minMaxLoc(dist, nullptr, nullptr, nullptr, &best);
  return {best.x + padded.x, best.y + padded.y};
}

cv::Point LowestPoolPixelOf(const cv::Mat& labels, const Component& c, const Frame& frame,
                            const CameraCalibration& calib, double tolerance_m) {
  // Heights over the padded box (NaN off the region or without depth), so the
  // image border counts as the low part's border.
  const cv::Rect padded(c.box.x - 1, c.box.y - 1, c.box.width + 2, c.box.height + 2);
  cv::Mat height(padded.size(), CV_64FC1, cv::Scalar(std::nan("")));
  std::vector<double> samples;
  const Eigen::Vector3d up_B = -calib.gravity_B.normalized();
  for (int y = c.box.y; y < c.box.y + c.box.height; ++y) {
    const int* row = labels.ptr<int>(y);
    const float* z = frame.depth_m.data() + static_cast<std::size_t>(y) * frame.width;
    for (int x = c.box.x; x < c.box.x + c.box.width; ++x) {
      if (row[x] != c.label || !IsValidDepth(z[x])) continue;
      const double h = up_B.dot(UnprojectToBase(calib, x, y, z[x]));
      height.at<double>(y - padded.y, x - padded.x) = h;
      samples.push_back(h);
    }
  }
  if (samples.empty()) return NearestPixelOf(labels, c, c.centroid_px);
  auto low = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 50);
  std::nth_element(samples.begin(), low, samples.end());
  cv::Mat pool;
  cv::compare(height, *low + tolerance_m, pool, cv::CMP_LE);  // NaN compares false
  // The centre of the largest low part, as the paper's centre of a region: on a
  // level pool that part is nearly the whole region, and the innermost pixel of
  // a wide level region jumps with every ripple of its outline.
  cv::Mat parts;
  const std::vector<Component> low_parts = Components(pool, 1, &parts);
  const cv::Point p = NearestPixelOf(parts, low_parts.front(), low_parts.front().centroid_px);
  return {p.x + padded.x, p.y + padded.y};
}

double MedianDepthOf(const cv::Mat& labels, const Component& c, const Frame& frame,
                     int max_samples, cv::Rect clip) {
  const cv::Rect box = c.box & clip;
  const int stride = std::max(1, static_cast<int>(std::sqrt(
                                     static_cast<double>(std::min(c.area_px, box.area())) / std::max(1, max_samples))));
  std::vector<float> d;
  for (int y = box.y; y < box.y + box.height; y += stride) {
    const int* row = labels.ptr<int>(y);
    const float* z = frame.depth_m.data() + static_cast<std::size_t>(y) * frame.width;
    for (int x = box.x; x < box.x + box.width; x += stride)
      if (row[x] == c.label && IsValidDepth(z[x])) d.push_back(z[x]);
  }
  if (d.empty()) return -1.0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

}  // namespace ctcr::controller::detail
