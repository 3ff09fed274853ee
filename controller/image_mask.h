#pragma once
// A binary image as a plain struct, so public headers need no OpenCV type.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ctcr::controller {

/// One byte per pixel, row-major: 0 = out, 1 = in.
struct ImageMask {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> data;

  static ImageMask Zeros(int w, int h) {
    return {w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, 0)};
  }
  bool at(int u, int v) const { return data[static_cast<std::size_t>(v) * width + u] != 0; }
  int Count() const {
    int n = 0;
    for (std::uint8_t x : data) n += x != 0;
    return n;
  }
};

/// Intersection over union of two masks of the same size; 1 when both are empty.
inline double IntersectionOverUnion(const ImageMask& a, const ImageMask& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.data.size() && i < b.data.size(); ++i) {
    const bool x = a.data[i] != 0, y = b.data[i] != 0;
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace ctcr::controller
