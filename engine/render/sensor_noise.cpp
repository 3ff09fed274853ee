#include "engine/render/sensor_noise.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace ctcr::engine::render::detail {

void ApplySensorNoise(const SensorNoiseConfig& c, std::uint64_t stream, RenderOutput& f) {
  if (!c.enabled) return;
  const std::uint64_t seed = static_cast<std::uint64_t>(c.seed);
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
  std::mt19937_64 rng(seq);
  const int w = f.width, h = f.height;
  auto& z = f.depth_m;

  if (c.edge_hole_jump_mm > 0.0) {  // stereo sensors lose depth at occlusion edges
    const float jump = static_cast<float>(c.edge_hole_jump_mm * 1e-3);
    std::vector<std::uint8_t> hole(z.size(), 0);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const float z0 = z[v * w + u];
        const int nbr[2][2] = {{u + 1, v}, {u, v + 1}};
        for (const auto& q : nbr) {
          if (q[0] >= w || q[1] >= h) continue;
          const float z1 = z[q[1] * w + q[0]];
          if ((z0 > 0.0f) != (z1 > 0.0f) || std::abs(z1 - z0) > jump) {
            hole[v * w + u] = 1;
            hole[q[1] * w + q[0]] = 1;
          }
        }
      }
    for (std::size_t i = 0; i < z.size(); ++i)
      if (hole[i]) z[i] = 0.0f;
  }
  const float z_min = static_cast<float>(c.min_range_mm * 1e-3);
  const float z_max = static_cast<float>(c.max_range_mm * 1e-3);
  for (float& d : z) {
    if (c.min_range_mm > 0.0 && d > 0.0f && d < z_min) d = 0.0f;
    if (c.max_range_mm > 0.0 && d > z_max) d = 0.0f;
  }
  if (c.depth_sigma_at_1m_m > 0.0) {
    std::normal_distribution<double> n01(0.0, 1.0);
    for (float& d : z)
      if (d > 0.0f) d = std::max(0.0f, static_cast<float>(d + c.depth_sigma_at_1m_m * d * d * n01(rng)));
  }
  if (c.hole_fraction > 0.0) {
    std::bernoulli_distribution drop(c.hole_fraction);
    for (float& d : z)
      if (drop(rng)) d = 0.0f;
  }
  if (c.rgb_sigma > 0.0) {
    std::normal_distribution<double> n(0.0, c.rgb_sigma);
    for (auto& px : f.rgb)
      px = static_cast<std::uint8_t>(std::clamp(std::lround(px + n(rng)), 0L, 255L));
  }
}

}  // namespace ctcr::engine::render::detail
