#include "controller/colour_segmenter.h"

#include <algorithm>

#include "controller/camera_geometry.h"

namespace ctcr::controller {

ToolMasks ColourSegmenter::Segment(const Frame& frame) const {
  ToolMasks m{ImageMask::Zeros(frame.width, frame.height),
              ImageMask::Zeros(frame.width, frame.height),
              ImageMask::Zeros(frame.width, frame.height)};
  const ColourSegmenterConfig& c = config_;
  const std::size_t n = m.tube.data.size();
  const std::uint8_t* p = frame.rgb.data();
  for (std::size_t i = 0; i < n; ++i, p += 3) {
    const int r = p[0], g = p[1], b = p[2];
    const int sum = r + g + b;
    if (sum == 0) continue;
    const double inv = 1.0 / sum;
    const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
    if (g * inv > c.green_min_chroma && g - std::max(r, b) >= c.green_min_margin) {
      m.green.data[i] = 1;
    } else if (b * inv <= c.yellow_max_blue_chroma && g * inv >= c.yellow_min_green_chroma &&
               hi >= c.yellow_min_value) {
      m.yellow.data[i] = 1;
    } else if (hi >= c.tube_min_value && b - r >= c.tube_min_blue_excess &&
               hi - lo <= c.tube_max_saturation * hi &&
               (!c.tube_requires_depth || IsValidDepth(frame.depth_m[i]))) {
      m.tube.data[i] = 1;
    }
  }
  return m;
}

}  // namespace ctcr::controller
