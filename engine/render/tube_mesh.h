#pragma once
// Private to the renderer: a swept triangle mesh around a tube backbone.

#include "engine/render/render_types.h"

#include <cstdint>
#include <vector>

namespace ctcr::engine::render::detail {

/// Interleaved vertices: position W (3, m), normal W (3), arc length from the
/// distal tip (1, m).
struct TubeMesh {
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  static constexpr int kFloatsPerVertex = 7;
};

/// Rings at every backbone point (oriented by the mean tangent, so segments
/// join without gaps), an annulus where the radius steps, discs at both ends.
/// @throws std::invalid_argument if radius_m does not hold one radius per
///   segment, or a value is non-finite or a radius not positive.
void AppendTubeMesh(const TubeBody& body, int sides, TubeMesh& mesh);

}  // namespace ctcr::engine::render::detail
