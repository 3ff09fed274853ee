#include "scenes/mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

namespace ctcr::scenes {
namespace {

// Kuhn split of the unit cube (corner index = x + 2y + 4z) into six
// tetrahedra sharing the diagonal 0-7: one per axis order.
constexpr std::array<std::array<int, 4>, 6> kTets = {{
    {0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7},
}};

}  // namespace

TriangleMesh MeshFromSdf(const SdfFunction& sdf, const Eigen::Vector3d& lo,
                         const Eigen::Vector3d& hi, double cell_m, int projection_steps) {
  // Pad by one cell so the grid's boundary lies in air, and shift by an odd
  // fraction of a cell so that flat faces (the cube's) never fall exactly on
  // grid nodes, where interpolated vertices would coincide.
  constexpr double kOffsetCells = 1.3137;
  const Eigen::Vector3d origin = lo.array() - kOffsetCells * cell_m;
  Eigen::Vector3i n;
  for (int i = 0; i < 3; ++i)
    n[i] = static_cast<int>(std::ceil((hi[i] - origin[i]) / cell_m)) + 2;
  const std::int64_t nx = n.x(), ny = n.y(), nz = n.z();
  auto node_id = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return i + nx * (j + ny * k);
  };
  auto node_pos = [&](std::int64_t id) {
    const std::int64_t i = id % nx, j = (id / nx) % ny, k = id / (nx * ny);
    return Eigen::Vector3d(origin.x() + i * cell_m, origin.y() + j * cell_m,
                           origin.z() + k * cell_m);
  };
  std::vector<double> value(static_cast<std::size_t>(nx * ny * nz));
  for (std::int64_t id = 0; id < nx * ny * nz; ++id) value[id] = sdf(node_pos(id));

  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, int> edge_vertex;
  const std::uint64_t nn = static_cast<std::uint64_t>(nx * ny * nz);
  auto vertex_on = [&](std::int64_t a, std::int64_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(a) * nn + static_cast<std::uint64_t>(b);
    auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    const double va = value[a], vb = value[b];
    const double t = va / (va - vb);  // signs differ, so the denominator is non-zero
    const Eigen::Vector3d p = node_pos(a) + t * (node_pos(b) - node_pos(a));
    const int idx = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(p);
    edge_vertex.emplace(key, idx);
    return idx;
  };
  auto mid = [&](std::int64_t a, std::int64_t b) -> Eigen::Vector3d {
    return 0.5 * (node_pos(a) + node_pos(b));
  };
  // Emits triangle (e0, e1, e2) given by grid edges, turned so that its normal
  // (taken from the edge midpoints, never degenerate) points along `out`.
  auto emit = [&](const std::array<std::int64_t, 2>& e0, const std::array<std::int64_t, 2>& e1,
                  const std::array<std::int64_t, 2>& e2, const Eigen::Vector3d& out) {
    const Eigen::Vector3d m0 = mid(e0[0], e0[1]), m1 = mid(e1[0], e1[1]), m2 = mid(e2[0], e2[1]);
    const bool flip = (m1 - m0).cross(m2 - m0).dot(out) < 0.0;
    const int a = vertex_on(e0[0], e0[1]);
    const int b = vertex_on(e1[0], e1[1]);
    const int c = vertex_on(e2[0], e2[1]);
    mesh.triangles.emplace_back(a, flip ? c : b, flip ? b : c);
  };

  for (std::int64_t k = 0; k + 1 < nz; ++k) {
    for (std::int64_t j = 0; j + 1 < ny; ++j) {
      for (std::int64_t i = 0; i + 1 < nx; ++i) {
        std::array<std::int64_t, 8> c;
        bool any_in = false, any_out = false;
        for (int q = 0; q < 8; ++q) {
          c[q] = node_id(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
          (value[c[q]] < 0.0 ? any_in : any_out) = true;
        }
        if (!any_in || !any_out) continue;
        for (const auto& tet : kTets) {
          std::array<std::int64_t, 4> ins{}, outs{};
          int ni = 0, no = 0;
          for (int q : tet) {
            if (value[c[q]] < 0.0) ins[ni++] = c[q]; else outs[no++] = c[q];
          }
          if (ni == 0 || no == 0) continue;
          if (ni == 1 || no == 1) {
            const bool lone_in = ni == 1;
            const std::int64_t lone = lone_in ? ins[0] : outs[0];
            const auto& rest = lone_in ? outs : ins;
            const Eigen::Vector3d centre =
                (node_pos(rest[0]) + node_pos(rest[1]) + node_pos(rest[2])) / 3.0;
            const Eigen::Vector3d out = lone_in ? Eigen::Vector3d(centre - node_pos(lone))
                                                : Eigen::Vector3d(node_pos(lone) - centre);
            emit({lone, rest[0]}, {lone, rest[1]}, {lone, rest[2]}, out);
          } else {
            const Eigen::Vector3d out =
                0.5 * (node_pos(outs[0]) + node_pos(outs[1]) - node_pos(ins[0]) - node_pos(ins[1]));
            // Quad around the tetrahedron: I0O0, I0O1, I1O1, I1O0.
            const std::array<std::int64_t, 2> q0{ins[0], outs[0]}, q1{ins[0], outs[1]},
                q2{ins[1], outs[1]}, q3{ins[1], outs[0]};
            emit(q0, q1, q2, out);
            emit(q0, q2, q3, out);
          }
        }
      }
    }
  }

  // Newton steps onto the zero level; each move is capped at one cell so a
  // kink in the SDF (rims, cube edges) cannot throw a vertex across the mesh.
  constexpr double kGradStepCells = 1e-3;
  const double h = kGradStepCells * cell_m;
  for (Eigen::Vector3d& p : mesh.vertices) {
    for (int s = 0; s < projection_steps; ++s) {
      // Central differences: one-sided ones straddle the SDF's kinks (rims,
      // cube edges) and left vertices 0.1 mm off the surface there.
      const double d = sdf(p);
      Eigen::Vector3d g;
      for (int a = 0; a < 3; ++a) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e[a] = h;
        g[a] = (sdf(p + e) - sdf(p - e)) / (2.0 * h);
      }
      const double g2 = g.squaredNorm();
      if (g2 <= 0.0) break;
      Eigen::Vector3d step = d * g / g2;
      const double len = step.norm();
      if (len > cell_m) step *= cell_m / len;
      p -= step;
    }
  }
  return mesh;
}

}  // namespace ctcr::scenes
