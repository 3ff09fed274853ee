#pragma once
// Seeding a lattice of particles in a cavity.

#include <Eigen/Geometry>
#include <vector>

#include "fluid/boundary.h"

namespace ctcr::fluid {

struct SeedRequest {
  SignedDistanceFn sdf_B;            // the solid, body frame (cavity where positive)
  Eigen::Vector3d aabb_min_B = Eigen::Vector3d::Zero();  // m, search box, body frame
  Eigen::Vector3d aabb_max_B = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_W_body = Eigen::Isometry3d::Identity();
  double spacing_m = 5.0e-4;         // m, lattice spacing (= FluidParams::particle_spacing_m)
  double fill_level_W_m = 1.0e9;     // m, keep particles with world z below this
  double target_volume_m3 = 0.0;     // m^3; > 0: keep the lowest N = round(V / spacing^3) particles
  /// m; lattice points closer than this to the wall are dropped. The default
  /// half spacing is consistent with the solver's wall volume, so a seeded
  /// block starts at rest density (no relaxation needed).
  double wall_margin_m = -1.0;       // < 0: spacing / 2
};

struct SeedResult {
  std::vector<Eigen::Vector3d> positions_W;  // m, world frame
  double volume_m3 = 0.0;                    // particles * spacing^3
  bool target_reached = true;                // false if the cavity holds less than the target
};

/// Cubic lattice aligned with the body frame, sorted by world z then x, y
/// (deterministic). @throws std::invalid_argument on a bad spacing or box.
SeedResult SeedLattice(const SeedRequest& request);

}  // namespace ctcr::fluid
