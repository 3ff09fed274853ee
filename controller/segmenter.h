#pragma once
// Tube and marker segmentation behind one interface, so a learned model (the
// paper used a U-Net with a ResNet18 encoder) can replace the colour rules
// without touching the tip estimator or the decision unit.

#include <string>

#include "controller/frame.h"
#include "controller/image_mask.h"

namespace ctcr::controller {

/// Per-pixel classes of the robot in one frame, each mask frame-sized.
struct ToolMasks {
  ImageMask tube;    ///< tube body (markers excluded)
  ImageMask green;   ///< distal (green) ring
  ImageMask yellow;  ///< proximal (yellow) ring
};

class Segmenter {
 public:
  virtual ~Segmenter() = default;
  /// Masks for a frame that passed CheckFrame(). Must be deterministic and
  /// must not keep state between frames that changes its answer.
  virtual ToolMasks Segment(const Frame& frame) const = 0;
  /// Short name for logs ("colour", "unet-resnet18", ...).
  virtual std::string Name() const = 0;
};

}  // namespace ctcr::controller
