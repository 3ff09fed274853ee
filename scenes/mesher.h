#pragma once
// Marching tetrahedra over a signed distance function: a watertight,
// consistently oriented surface (normals toward positive distance).

#include <Eigen/Core>

#include <functional>

#include "scenes/triangle_mesh.h"

namespace ctcr::scenes {

using SdfFunction = std::function<double(const Eigen::Vector3d&)>;

/// Meshes the zero level set of `sdf` (negative inside) within [lo, hi] (m),
/// which must contain the whole negative region, on a cubic grid of `cell_m`.
/// Each cube is split into six tetrahedra around its main diagonal (the same
/// split everywhere, so neighbouring faces match and the mesh is closed);
/// vertices are found on grid edges by linear interpolation and then moved
/// onto the zero level by `projection_steps` Newton steps along the gradient.
TriangleMesh MeshFromSdf(const SdfFunction& sdf, const Eigen::Vector3d& lo,
                         const Eigen::Vector3d& hi, double cell_m, int projection_steps = 3);

}  // namespace ctcr::scenes
