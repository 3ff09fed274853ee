// A digest of a fluid state: equal digests mean bit-identical positions and
// velocities, to check that a change (an optimisation, a build flag, another
// machine) changed no result.
#pragma once

#include <cstdint>
#include <cstring>

#include "fluid/fluid.h"

namespace ctcr::fluid {

/// FNV-1a (64 bit) taken a double at a time, not a byte: over the bits of x, y, z,
/// vx, vy, vz, in particle order.
inline uint64_t StateDigest(const FluidState& state) {
  uint64_t digest = 1469598103934665603ull;
  for (const auto* col : {&state.x, &state.y, &state.z, &state.vx, &state.vy, &state.vz})
    for (double v : *col) {
      uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      digest = (digest ^ bits) * 1099511628211ull;
    }
  return digest;
}

}  // namespace ctcr::fluid
