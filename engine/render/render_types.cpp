#include "engine/render/render_types.h"

namespace ctcr::engine::render {

const char* LabelName(Label label) {
  switch (label) {
    case Label::kBackground: return "background";
    case Label::kPhantom: return "phantom";
    case Label::kLiquid: return "liquid";
    case Label::kTube: return "tube";
    case Label::kGreenMarker: return "green_marker";
    case Label::kYellowMarker: return "yellow_marker";
  }
  return "unknown";
}

}  // namespace ctcr::engine::render
