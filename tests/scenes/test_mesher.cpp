// scenes/mesher: marching tetrahedra over analytic SDFs.
#include "scenes/mesher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace ctcr::scenes {
namespace {

double Sphere(const Eigen::Vector3d& p) { return p.norm() - 1.0; }

TEST(Mesher, SphereIsClosedAndItsVolumeConverges) {
  // Vertices on the surface, chords inside it: the error falls as cell^2
  // (relative ~ cell^2 / (4 R^2) for a sphere); at cell = R/10 it is < 0.5%.
  constexpr double kRelTolAtTenthRadius = 5e-3;
  const double exact = 4.0 / 3.0 * std::numbers::pi;
  const TriangleMesh coarse = MeshFromSdf(Sphere, {-1, -1, -1}, {1, 1, 1}, 0.2);
  const TriangleMesh fine = MeshFromSdf(Sphere, {-1, -1, -1}, {1, 1, 1}, 0.1);
  EXPECT_TRUE(coarse.IsWatertight());
  EXPECT_TRUE(fine.IsWatertight());
  const double e_coarse = std::abs(coarse.Volume() - exact) / exact;
  const double e_fine = std::abs(fine.Volume() - exact) / exact;
  EXPECT_LT(e_fine, kRelTolAtTenthRadius);
  EXPECT_LT(e_fine, 0.5 * e_coarse);  // halving the cell at least halves the error
}

TEST(Mesher, ProjectionPutsVerticesOnTheSurface) {
  // Three Newton steps on an exact SDF: residual far below a micrometre of
  // the unit sphere (the steps converge quadratically from ~1e-3).
  constexpr double kOnSurface = 1e-9;
  const TriangleMesh m = MeshFromSdf(Sphere, {-1, -1, -1}, {1, 1, 1}, 0.1);
  double worst = 0.0;
  for (const auto& v : m.vertices) worst = std::max(worst, std::abs(Sphere(v)));
  EXPECT_LT(worst, kOnSurface);
  // Without projection vertices sit on grid edges, off the surface.
  const TriangleMesh raw = MeshFromSdf(Sphere, {-1, -1, -1}, {1, 1, 1}, 0.1, 0);
  double worst_raw = 0.0;
  for (const auto& v : raw.vertices) worst_raw = std::max(worst_raw, std::abs(Sphere(v)));
  EXPECT_GT(worst_raw, 1e-4);
}

TEST(Mesher, BoxWithSharpEdgesKeepsItsVolume) {
  // A 2 x 1 x 0.5 box: flat faces are exact; only the edges and corners get
  // chamfered, a band of about one cell, so ~1% at a tenth of the thinnest side.
  constexpr double kRelTol = 1e-2;
  auto box = [](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d(1.0, 0.5, 0.25);
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
  const TriangleMesh m = MeshFromSdf(box, {-1, -0.5, -0.25}, {1, 0.5, 0.25}, 0.05);
  EXPECT_TRUE(m.IsWatertight());
  EXPECT_NEAR(m.Volume(), 1.0, kRelTol);
  // Outward normals: the +z face triangles point up.
  int up = 0, down = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    if ((a.z() + b.z() + c.z()) / 3.0 > 0.2499) {
      ((b - a).cross(c - a).z() > 0.0 ? up : down)++;
    }
  }
  EXPECT_GT(up, 0);
  EXPECT_EQ(down, 0);
}

}  // namespace
}  // namespace ctcr::scenes
