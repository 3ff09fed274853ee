#pragma once
// A closed triangle surface in the phantom frame P (metres), as the SDF
// mesher produces it; FCL, Bullet and the renderer all consume this one type.

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ctcr::scenes {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< m, frame P
  std::vector<Eigen::Vector3i> triangles;  ///< counter-clockwise seen from outside (outward normals)

  /// Enclosed volume in m^3 by the divergence theorem (positive for outward normals).
  double Volume() const;
  /// Total surface area in m^2.
  double Area() const;
  /// True when every directed edge (a,b) is matched by exactly one (b,a): closed,
  /// edge-manifold and consistently oriented.
  bool IsWatertight() const;
  /// Writes a Wavefront OBJ (vertices in millimetres, so viewers show a 30-unit cube).
  /// @throws std::invalid_argument if the file cannot be written.
  void WriteObj(const std::string& path) const;
};

}  // namespace ctcr::scenes
