#pragma once
// Colour rules for the tube body and the two rings (the Segmenter the
// controller uses unless it is given another).

#include <string>

#include "controller/segmenter.h"

namespace ctcr::controller {

/// Chromaticities c = channel / (r + g + b); values in 0..255 units. Defaults
/// sit between the renderer's colours (engine/render/render_config.h): green
/// ring (0.10, 0.75, 0.20) has c_g ~ 0.7, yellow ring (0.95, 0.85, 0.10) has
/// c_b ~ 0.05 and c_g ~ 0.45, the metallic tube (0.62, 0.63, 0.66) is the only
/// bright grey with blue above red (the white phantom has red above blue).
struct ColourSegmenterConfig {
  double green_min_chroma = 0.42;    ///< c_g above this ...
  int green_min_margin = 20;         ///< ... and g - max(r, b) at least this
  double yellow_max_blue_chroma = 0.22;
  double yellow_min_green_chroma = 0.30;  ///< excludes red liquid (c_g ~ 0.04)
  int yellow_min_value = 60;         ///< max(r, g, b) at least this
  int tube_min_value = 45;           ///< brighter than the background
  int tube_min_blue_excess = 1;      ///< b - r at least this (cool grey)
  double tube_max_saturation = 0.25; ///< (max - min) / max at most this
  bool tube_requires_depth = true;   ///< the background has no depth

  template <class A>
  void Serialize(A& a) {
    a("green_min_chroma", green_min_chroma, 0.0, 1.0, "Green ring: g / (r + g + b) above this");
    a("green_min_margin", green_min_margin, 0, 255, "Green ring: g - max(r, b) at least this");
    a("yellow_max_blue_chroma", yellow_max_blue_chroma, 0.0, 1.0,
      "Yellow ring: b / (r + g + b) at most this");
    a("yellow_min_green_chroma", yellow_min_green_chroma, 0.0, 1.0,
      "Yellow ring: g / (r + g + b) at least this");
    a("yellow_min_value", yellow_min_value, 0, 255, "Yellow ring: max(r, g, b) at least this");
    a("tube_min_value", tube_min_value, 0, 255, "Tube: max(r, g, b) at least this");
    a("tube_min_blue_excess", tube_min_blue_excess, -255, 255, "Tube: b - r at least this");
    a("tube_max_saturation", tube_max_saturation, 0.0, 1.0,
      "Tube: (max - min) / max of (r, g, b) at most this");
    a("tube_requires_depth", tube_requires_depth, "Tube pixels must have valid depth");
  }
};

class ColourSegmenter final : public Segmenter {
 public:
  explicit ColourSegmenter(ColourSegmenterConfig config = {}) : config_(config) {}
  ToolMasks Segment(const Frame& frame) const override;
  std::string Name() const override { return "colour"; }
  const ColourSegmenterConfig& config() const { return config_; }

 private:
  ColourSegmenterConfig config_;
};

}  // namespace ctcr::controller
