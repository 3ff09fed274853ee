#include "fluid/seeding.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ctcr::fluid {

SeedResult SeedLattice(const SeedRequest& req) {
  if (!(req.spacing_m > 0.0))
    throw std::invalid_argument("SeedRequest.spacing_m must be > 0, got " + std::to_string(req.spacing_m));
  if (!req.sdf_B) throw std::invalid_argument("SeedRequest.sdf_B is empty");
  const Eigen::Vector3d ext = req.aabb_max_B - req.aabb_min_B;
  if (!(ext.array() > 0.0).all())
    throw std::invalid_argument("SeedRequest: aabb_max_B must exceed aabb_min_B");
  const double s = req.spacing_m;
  const double margin = req.wall_margin_m < 0.0 ? 0.5 * s : req.wall_margin_m;
  const int nx = static_cast<int>(std::floor(ext.x() / s));
  const int ny = static_cast<int>(std::floor(ext.y() / s));
  const int nz = static_cast<int>(std::floor(ext.z() / s));
  if (double(nx) * ny * nz > 2.0e8)
    throw std::invalid_argument("SeedRequest: box / spacing gives over 2e8 lattice points");
  // Lattice points sit at cell centres, so a flat wall on the box face is s/2 away.
  SeedResult out;
  // Keep a tiny tolerance so points exactly at the margin (flat walls) are kept.
  const double tol = 1e-9 * s;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector3d p_B = req.aabb_min_B + s * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        if (req.sdf_B(p_B) < margin - tol) continue;
        const Eigen::Vector3d p_W = req.X_W_body * p_B;
        if (p_W.z() > req.fill_level_W_m) continue;
        out.positions_W.push_back(p_W);
      }
  std::stable_sort(out.positions_W.begin(), out.positions_W.end(),
                   [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                     if (a.z() != b.z()) return a.z() < b.z();
                     if (a.x() != b.x()) return a.x() < b.x();
                     return a.y() < b.y();
                   });
  if (req.target_volume_m3 > 0.0) {
    const auto n = static_cast<size_t>(std::llround(req.target_volume_m3 / (s * s * s)));
    if (n > out.positions_W.size()) out.target_reached = false;
    else out.positions_W.resize(n);
  }
  out.volume_m3 = double(out.positions_W.size()) * s * s * s;
  return out;
}

}  // namespace ctcr::fluid
