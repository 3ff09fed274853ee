#include "controller/liquid_window.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "controller/camera_geometry.h"

namespace ctcr::controller {

LiquidWindow LiquidAroundTip(const ImageMask& liquid, const Frame& frame,
                             const CameraCalibration& calib, const Eigen::Vector2d& tip_px,
                             int half_px) {
  LiquidWindow w;
  if (!tip_px.allFinite()) return w;
  // Clamp before rounding so far-off tips cannot overflow an int.
  const double lim = 1e6;
  const int u = static_cast<int>(std::lround(std::clamp(tip_px.x(), -lim, lim)));
  const int v = static_cast<int>(std::lround(std::clamp(tip_px.y(), -lim, lim)));
  const int u0 = std::max(0, u - half_px), u1 = std::min(liquid.width - 1, u + half_px);
  const int v0 = std::max(0, v - half_px), v1 = std::min(liquid.height - 1, v + half_px);
  std::vector<float> d;
  for (int y = v0; y <= v1; ++y)
    for (int x = u0; x <= u1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * liquid.width + x;
      if (!liquid.data[i]) continue;
      ++w.liquid_px;
      if (IsValidDepth(frame.depth_m[i])) d.push_back(frame.depth_m[i]);
    }
  if (!d.empty()) {
    auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    w.surface_found = true;
    w.p_B_surface = UnprojectToBase(calib, tip_px.x(), tip_px.y(), *mid);
  }
  return w;
}

}  // namespace ctcr::controller
