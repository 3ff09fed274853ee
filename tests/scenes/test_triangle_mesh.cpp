// scenes/triangle_mesh: volume, area, watertightness, OBJ output.
#include "scenes/triangle_mesh.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace ctcr::scenes {
namespace {

// Round-off of a handful of products of unit-sized numbers.
constexpr double kExact = 1e-12;

// Unit tetrahedron (0,0,0) (1,0,0) (0,1,0) (0,0,1), outward normals.
TriangleMesh Tetrahedron() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(TriangleMesh, TetrahedronVolumeAndArea) {
  const TriangleMesh m = Tetrahedron();
  EXPECT_NEAR(m.Volume(), 1.0 / 6.0, kExact);
  EXPECT_NEAR(m.Area(), 1.5 + std::sqrt(3.0) / 2.0, kExact);
  EXPECT_TRUE(m.IsWatertight());
}

TEST(TriangleMesh, FlippedNormalsGiveNegativeVolumeAndAreNotOriented) {
  TriangleMesh m = Tetrahedron();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(m.Volume(), -1.0 / 6.0, kExact);
  EXPECT_TRUE(m.IsWatertight());  // all flipped: still consistent
  std::swap(m.triangles[0][1], m.triangles[0][2]);  // one face against the others
  EXPECT_FALSE(m.IsWatertight());
}

TEST(TriangleMesh, MissingFaceOrDuplicateFaceIsNotWatertight) {
  TriangleMesh open = Tetrahedron();
  open.triangles.pop_back();
  EXPECT_FALSE(open.IsWatertight());
  TriangleMesh doubled = Tetrahedron();
  doubled.triangles.push_back(doubled.triangles[0]);
  EXPECT_FALSE(doubled.IsWatertight());
  EXPECT_FALSE(TriangleMesh{}.IsWatertight());
}

TEST(TriangleMesh, WritesObjInMillimetres) {
  TriangleMesh m = Tetrahedron();
  for (auto& v : m.vertices) v *= 1e-3;  // a 1 mm tetrahedron
  const std::string path = "test_triangle_mesh.obj";
  m.WriteObj(path);
  std::ifstream f(path);
  std::string line;
  int v = 0, faces = 0;
  std::string second_vertex;
  while (std::getline(f, line)) {
    if (line.rfind("v ", 0) == 0 && ++v == 2) second_vertex = line;
    if (line.rfind("f ", 0) == 0) ++faces;
  }
  EXPECT_EQ(v, 4);
  EXPECT_EQ(faces, 4);
  EXPECT_EQ(second_vertex, "v 1 0 0");
  EXPECT_THROW(m.WriteObj("/nonexistent-dir/m.obj"), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::scenes
