#pragma once
// A signed distance function sampled on a regular body-frame grid (internal).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "fluid/boundary.h"

namespace ctcr::fluid::detail {

struct BakedSdf {
  std::string name;
  Eigen::Vector3d lo, hi;   // m, grid box, body frame
  double dx = 0.0;          // m, node spacing
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> data;  // per node: distance (m), gradient x, y, z

  /// Samples desc.sdf_B on nodes spaced `spacing` over the AABB (threads: workers).
  BakedSdf(const RigidBoundaryDesc& desc, double spacing, int threads);
  /// Trilinear distance (m) and unit normal (out of the solid), body frame.
  double Distance(const Eigen::Vector3d& p_B, Eigen::Vector3d* n_B) const;
  /// Starts loading the nodes that Distance and VolumeDistance at p_B read. The
  /// grids are tens of MB and successive queries share no nodes, so each query
  /// waited for memory (measured: ~170 ns each in the Bowl, fluid/MEASUREMENTS.md).
  void Prefetch(const Eigen::Vector3d& p_B) const;

  /// Volume distance: at each node the quadrature of the kernel over the solid
  /// (eroded by `shift`) is turned into the distance d_eff at which a flat wall
  /// would hold that much volume, psi_flat(d_eff) = psi(node). d_eff equals the
  /// distance at flat walls and is smooth in corners, where the distance itself
  /// has kinks that a trilinear grid blurs; so trilinear d_eff gives accurate
  /// wall volumes everywhere. psi_flat: the model's flat-wall table (with shift).
  void BakeVolumeDistance(double h, double shift, double scale, const std::function<double(double)>& kernel_w,
                          const std::function<double(double)>& psi_flat, int threads);
  /// Trilinear d_eff (m) and its gradient, body frame; the plain distance without a bake.
  double VolumeDistance(const Eigen::Vector3d& p_B, Eigen::Vector3d* grad_B) const;
  std::vector<float> corr;  // per node: d_eff, gradient x, y, z

 private:
  size_t Node(int i, int j, int k) const { return (size_t(k) * ny + j) * nx + i; }
  /// The grid cell (i, j, k: its lowest node) of a point c inside the box, and c in
  /// node units: what Distance, VolumeDistance and Prefetch all look up.
  Eigen::Vector3d Cell(const Eigen::Vector3d& c, int* i, int* j, int* k) const;
};

}  // namespace ctcr::fluid::detail
