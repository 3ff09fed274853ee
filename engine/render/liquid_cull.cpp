#include "engine/render/liquid_cull.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ctcr::engine::render::detail {
namespace {

// The shader works in float32 (unit round-off 6e-8): its camera-frame centre,
// ray and depth carry relative errors of a few round-offs; 1e-6 of the
// distance is over ten times that.
constexpr double kRelFloatError = 1e-6;
// The window depth 0.5 (A + B / z) + 0.5 is formed in float32 in [0, 1]:
// two depths closer than about this many float32 steps of 1 may tie or swap.
constexpr double kDepthSteps = 4.0 * 1.2e-7;
// Uncertainty of the shader's discriminant r^2 - |h|^2 as a fraction of r^2,
// far above its float error (|h| errs by ~1e-7 |c|): pixels this close to a
// sphere's outline count as maybe-covered, never as certainly covered.
constexpr double kDiscBand = 0.02;

}  // namespace

void LiquidCuller::Cull(const std::vector<LiquidCullInput>& sets, const LiquidCullView& view,
                        std::vector<std::vector<Eigen::Vector3f>>& kept) {
  kept.resize(sets.size());
  for (auto& k : kept) k.clear();
  const CameraIntrinsics& k = view.k;
  const int w = k.width, h = k.height;
  const Eigen::Matrix3d R = view.X_C_W.linear();
  const Eigen::Vector3d t = view.X_C_W.translation();
  const double fmax = std::max(k.fx, k.fy);
  const double n = view.near_m, f = view.far_m;
  const double depth_slope = (2.0 * f * n / (f - n)) * 0.5;  // |d window depth / dz| * z^2

  // Spheres as the vertex shader sees them.
  spheres_.clear();
  for (std::size_t s = 0; s < sets.size(); ++s) {
    const double r = sets[s].radius_m;
    const std::vector<Eigen::Vector3f>& p = *sets[s].p_W;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p[i].allFinite())
        throw std::invalid_argument("RenderScene.liquids: a particle position is not finite");
      Sphere sp;
      sp.c = R * p[i].cast<double>() + t;
      sp.r = r;
      sp.set = static_cast<int>(s);
      sp.index = static_cast<std::int32_t>(i);
      // The shader skips c.z <= r; a sphere within rounding of that may go
      // either way, so it stays (drawn = true) but never occludes.
      const double zr = sp.c.z() - r;
      if (zr <= -kRelFloatError * sp.c.norm()) continue;  // certainly skipped: draws nothing
      sp.drawn = true;
      if (zr <= kRelFloatError * sp.c.norm()) {
        sp.uncertain = true;
        spheres_.push_back(sp);
        continue;
      }
      sp.u = k.fx * sp.c.x() / sp.c.z() + k.cx;
      sp.v = k.fy * sp.c.y() / sp.c.z() + k.cy;
      sp.ext = fmax * r * (1.0 + sp.c.head<2>().norm() / zr) / zr;
      // Points are clipped by their centre, so an occluder's centre must be
      // in the view volume with room to spare; and its depth inside the clip
      // planes, where fragment depths are not clamped (clamping makes ties).
      sp.occluder = sp.u >= 0.0 && sp.u <= w - 1.0 && sp.v >= 0.0 && sp.v <= h - 1.0 &&
                    sp.c.z() - r > n * (1.0 + 1e-3) && sp.c.z() + r < f * (1.0 - 1e-3);
      spheres_.push_back(sp);
    }
  }
  if (spheres_.empty()) return;

  ray_x_.resize(w);
  ray_y_.resize(h);
  for (int i = 0; i < w; ++i) ray_x_[i] = (i - k.cx) / k.fx;
  for (int j = 0; j < h; ++j) ray_y_[j] = (j - k.cy) / k.fy;
  auto margin = [&](double z, double dist) {
    return kRelFloatError * dist + kDepthSteps * z * z / depth_slope + 1e-9;
  };
  // Pixels [lo, hi] within `half` of `centre`, clipped to the image; false
  // when none.
  auto range = [](double centre, double half, int size, int& lo, int& hi) {
    // In double first: a sprite far off the image may lie beyond int's range.
    const double l = std::max(0.0, std::ceil(centre - half));
    const double u = std::min(size - 1.0, std::floor(centre + half));
    if (!(l <= u)) return false;  // also false for NaN
    lo = static_cast<int>(l);
    hi = static_cast<int>(u);
    return true;
  };

  // Front to back by centre depth: a sphere is tested against the spheres
  // before it, and only a sphere kept is rasterised as an occluder (one that
  // is hidden everywhere would lower no pixel's bound). An occluder that comes
  // later in this order (rare: it must reach in front of the sphere's centre
  // depth) is missed, which can only keep a sphere, never drop one wrongly.
  // (Counting sort into fine depth bins: linear time, and the order within
  // a bin, like any order, only affects how many spheres are dropped.)
  double z_lo = spheres_.front().c.z(), z_hi = z_lo;
  for (const Sphere& sp : spheres_) {
    z_lo = std::min(z_lo, sp.c.z());
    z_hi = std::max(z_hi, sp.c.z());
  }
  constexpr int kBins = 4096;
  const double to_bin = z_hi > z_lo ? (kBins - 1) / (z_hi - z_lo) : 0.0;
  bin_start_.assign(kBins + 1, 0);
  for (const Sphere& sp : spheres_) ++bin_start_[1 + static_cast<int>((sp.c.z() - z_lo) * to_bin)];
  for (int b = 0; b < kBins; ++b) bin_start_[b + 1] += bin_start_[b];
  order_.resize(spheres_.size());
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    order_[bin_start_[static_cast<int>((spheres_[i].c.z() - z_lo) * to_bin)]++] =
        static_cast<std::int32_t>(i);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  zhi_.assign(static_cast<std::size_t>(w) * h, kInf);
  keep_.assign(spheres_.size(), 0);
  for (const std::int32_t s_index : order_) {
    const Sphere& sp = spheres_[s_index];
    if (!sp.drawn) continue;
    if (sp.uncertain) {
      keep_[s_index] = 1;
      continue;
    }
    // Per pixel: ray v = (x, y, 1) / |(x, y, 1)|, b = v . c; the ray meets
    // the sphere where b^2 - (|c|^2 - r^2) >= 0, at z = (b - sqrt(.)) v_z.
    const double c2 = sp.c.squaredNorm(), r2 = sp.r * sp.r, dist = std::sqrt(c2);
    const double band = kDiscBand * r2 + kRelFloatError * sp.r * dist;
    const double eps = margin(sp.c.z() + sp.r, dist);
    const double cx = sp.c.x(), cy = sp.c.y(), cz = sp.c.z();
    int i0, i1, j0, j1;
    // Test: does a nearer sphere certainly win every pixel the sprite
    // (half-size ext + 1) might reach? A sprite that misses the image draws
    // nothing.
    if (!range(sp.u, sp.ext + 1.01, w, i0, i1) || !range(sp.v, sp.ext + 1.01, h, j0, j1)) continue;
    const double z_min = sp.c.z() - sp.r - eps;  // below any depth of the sphere
    // A fragment nearer than the near plane has its depth clamped (ties).
    bool visible = z_min <= n * (1.0 + 1e-3);
    // Fast path: every pixel of the square nearer than the whole sphere
    // (z_min rounded down to float, so a pass is still a proof).
    const float z_min_f = std::nextafter(static_cast<float>(z_min), 0.0f);
    int not_nearer = 0;
    for (int j = j0; j <= j1; ++j) {
      const float* row = zhi_.data() + static_cast<std::size_t>(j) * w;
      for (int i = i0; i <= i1; ++i) not_nearer += !(row[i] < z_min_f);
    }
    if (!visible && not_nearer > 0) {
      const double q_out = c2 - r2 - band;  // certainly outside where b^2 < q_out
      for (int j = j0; j <= j1 && !visible; ++j) {
        const float* row = zhi_.data() + static_cast<std::size_t>(j) * w;
        const double ry = ray_y_[j], ry2 = ry * ry + 1.0, cyz = ry * cy + cz;
        for (int i = i0; i <= i1; ++i) {
          const double rx = ray_x_[i];
          const double inv = 1.0 / std::sqrt(rx * rx + ry2);
          const double b = (rx * cx + cyz) * inv;
          const double disc = b * b - q_out;  // the discriminant + band
          if (disc < 0.0) continue;           // certainly outside the outline
          const double z = (b - std::sqrt(disc + band)) * inv - eps;
          if (!(static_cast<double>(row[i]) < z)) {
            visible = true;
            break;
          }
        }
      }
    }
    if (!visible) continue;
    keep_[s_index] = 1;
    if (!sp.occluder) continue;
    // Rasterise as an occluder: an upper bound of its depth where it
    // certainly covers. Sprite half-size ext + 1 (at most half the largest
    // point size); a pixel 1 px inside its edge is certainly in.
    const double half = std::min(sp.ext + 1.0, 0.5 * view.max_point_size_px) - 1.0;
    if (!range(sp.u, half, w, i0, i1) || !range(sp.v, half, h, j0, j1)) continue;
    const double q_in = c2 - r2 + band;  // certainly covered where b^2 > q_in
    for (int j = j0; j <= j1; ++j) {
      float* row = zhi_.data() + static_cast<std::size_t>(j) * w;
      const double ry = ray_y_[j], ry2 = ry * ry + 1.0, cyz = ry * cy + cz;
      for (int i = i0; i <= i1; ++i) {
        const double rx = ray_x_[i];
        const double inv = 1.0 / std::sqrt(rx * rx + ry2);
        const double b = (rx * cx + cyz) * inv;
        const double disc = b * b - q_in;
        if (disc <= 0.0) continue;
        const double z = (b - std::sqrt(disc)) * inv + eps;
        // Rounded up past float's half step, so still an upper bound.
        row[i] = std::min(row[i], static_cast<float>(z * (1.0 + 1e-7)));
      }
    }
  }
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    if (keep_[i]) kept[spheres_[i].set].push_back((*sets[spheres_[i].set].p_W)[spheres_[i].index]);
}

}  // namespace ctcr::engine::render::detail
