#pragma once
// Mass, centre of mass and inertia of a closed triangle mesh of uniform density,
// from signed tetrahedra (the origin and each triangle): exact for the polyhedron.

#include <Eigen/Core>

#include "scenes/triangle_mesh.h"

namespace ctcr::engine {

struct MassProperties {
  double volume_m3 = 0.0;
  double mass_kg = 0.0;
  Eigen::Vector3d p_P_com = Eigen::Vector3d::Zero();  ///< centre of mass in the mesh frame P, m
  Eigen::Matrix3d I_com_P = Eigen::Matrix3d::Zero();  ///< inertia about the centre of mass, P axes, kg m^2
};

/// @throws std::invalid_argument if density_kg_per_m3 <= 0 or the enclosed volume is not
/// positive (an open or inward-oriented mesh).
MassProperties ComputeMassProperties(const scenes::TriangleMesh& mesh_P, double density_kg_per_m3);

}  // namespace ctcr::engine
