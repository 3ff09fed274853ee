#pragma once
// Private to the renderer: RGB-D sensor effects applied to a rendered frame.

#include "engine/render/render_config.h"
#include "engine/render/render_types.h"

#include <cstdint>

namespace ctcr::engine::render::detail {

/// Applies the enabled effects in a fixed order (edge holes, range limits,
/// depth noise, random holes, RGB noise) from an RNG seeded by (seed,
/// stream). Labels stay ground truth.
void ApplySensorNoise(const SensorNoiseConfig& config, std::uint64_t stream, RenderOutput& frame);

}  // namespace ctcr::engine::render::detail
