#include "engine/mass_properties.h"

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace ctcr::engine {

MassProperties ComputeMassProperties(const scenes::TriangleMesh& mesh, double density) {
  if (!(density > 0.0))
    throw std::invalid_argument("ComputeMassProperties: density_kg_per_m3 = " + std::to_string(density) +
                                " must be > 0");
  // Sums about the vertices' mean, not P's origin: smaller lever arms, less cancellation.
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (const auto& v : mesh.vertices) o += v;
  if (!mesh.vertices.empty()) o /= double(mesh.vertices.size());
  double V = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // integral of x dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x^T dV
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o,
                          c = mesh.vertices[t[2]] - o;
    // Tetrahedron (0, a, b, c), signed by the triangle's orientation.
    const double v = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    V += v;
    first += v * s / 4.0;
    // Its second moment: V/20 (sum of v_i v_i^T + s s^T) over its four vertices (one is 0).
    second += v / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(V > 0.0))
    throw std::invalid_argument("ComputeMassProperties: enclosed volume " + std::to_string(V) +
                                " m^3 is not positive (open mesh or inward normals)");
  MassProperties m;
  m.volume_m3 = V;
  m.mass_kg = density * V;
  const Eigen::Vector3d c = first / V;  // about o
  m.p_P_com = o + c;
  const Eigen::Matrix3d second_com = density * (second - V * c * c.transpose());
  m.I_com_P = second_com.trace() * Eigen::Matrix3d::Identity() - second_com;
  return m;
}

}  // namespace ctcr::engine
