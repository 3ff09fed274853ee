#include "scenes/triangle_mesh.h"

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Geometry>

namespace ctcr::scenes {

double TriangleMesh::Volume() const {
  double v6 = 0.0;
  for (const Eigen::Vector3i& t : triangles)
    v6 += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  return v6 / 6.0;
}

double TriangleMesh::Area() const {
  double a2 = 0.0;
  for (const Eigen::Vector3i& t : triangles)
    a2 += (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return 0.5 * a2;
}

bool TriangleMesh::IsWatertight() const {
  if (triangles.empty()) return false;
  const std::uint64_t n = vertices.size();
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * triangles.size());
  for (const Eigen::Vector3i& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      if (a < 0 || b < 0 || static_cast<std::uint64_t>(a) >= n ||
          static_cast<std::uint64_t>(b) >= n || a == b)
        return false;
      if (++directed[static_cast<std::uint64_t>(a) * n + b] > 1) return false;
    }
  }
  for (const auto& [key, count] : directed) {
    const std::uint64_t a = key / n, b = key % n;
    auto it = directed.find(b * n + a);
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

void TriangleMesh::WriteObj(const std::string& path) const {
  std::ofstream f(path);
  if (!f) throw std::invalid_argument("TriangleMesh::WriteObj: cannot write '" + path + "'");
  f << "# ctcr-suction phantom mesh, millimetres\n";
  for (const Eigen::Vector3d& v : vertices)
    f << "v " << v.x() * 1e3 << ' ' << v.y() * 1e3 << ' ' << v.z() * 1e3 << '\n';
  for (const Eigen::Vector3i& t : triangles)
    f << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  if (!f) throw std::invalid_argument("TriangleMesh::WriteObj: write to '" + path + "' failed");
}

}  // namespace ctcr::scenes
