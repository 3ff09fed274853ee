#pragma once
// A signed distance function sampled on a regular body-frame grid (internal).

#include <Eigen/Core>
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
};

}  // namespace ctcr::fluid::detail
