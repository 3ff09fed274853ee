// engine/mass_properties: volume, centre of mass and inertia of closed meshes against
// closed forms (a turned and shifted box, a meshed sphere, the Bowl phantom).
#include "engine/mass_properties.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "scenes/mesher.h"
#include "scenes/phantom.h"
#include "scenes/scenario.h"

namespace ctcr::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDensity = 1850.0;  // kg/m^3, the default phantom material
// A 12-triangle box is exact: only double round-off of sums of products of mm-sized
// coordinates (relative 1e-16 each) remains.
constexpr double kExactRel = 1e-10;
// A sphere meshed at cell c has flat facets inside the surface: each facet's chord sag
// is about c^2 / (8 r), so the volume is short by ~3 sag / r and the second moment by
// ~5 sag / r (2e-4 and 4e-4 at c = r / 20); three times that for the facets' spread.
constexpr double kSphereVolumeRel = 1.5e-3;
constexpr double kSphereInertiaRel = 2.5e-3;
// The marching-tetrahedra mesh of the Bowl phantom (0.5 mm cells, vertices projected on
// the surface) cuts the cube's 12 edges and 8 corners by about half a cell: ~12 x 30 mm x
// (0.5 mm)^2 / 2 = 45 mm^3 of 24.9 cm^3, 0.2 %; its centre of mass moves by that share of
// the lever, under 0.05 mm.
constexpr double kBowlMassRel = 4e-3;
constexpr double kBowlComM = 0.05e-3;

scenes::TriangleMesh Box(const Eigen::Vector3d& half, const Eigen::Isometry3d& X) {
  scenes::TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(X * Eigen::Vector3d((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                                             (i & 4 ? 1 : -1) * half.z()));
  // Two counter-clockwise triangles (seen from outside) per face.
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

TEST(MassProperties, TurnedShiftedBoxMatchesTheClosedForm) {
  const Eigen::Vector3d half(5e-3, 10e-3, 15e-3);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(4e-3, -7e-3, -15e-3);
  const scenes::TriangleMesh mesh = Box(half, X);
  ASSERT_TRUE(mesh.IsWatertight());
  const MassProperties m = ComputeMassProperties(mesh, kDensity);
  const Eigen::Vector3d e = 2.0 * half;
  const double V = e.prod(), mass = kDensity * V;
  EXPECT_NEAR(m.volume_m3, V, kExactRel * V);
  EXPECT_NEAR(m.mass_kg, mass, kExactRel * mass);
  EXPECT_LT((m.p_P_com - X.translation()).norm(), kExactRel * e.norm());
  const Eigen::Vector3d I_box = mass / 12.0 *
                                Eigen::Vector3d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                                e.x() * e.x() + e.y() * e.y());
  const Eigen::Matrix3d I = X.linear() * I_box.asDiagonal() * X.linear().transpose();
  EXPECT_LT((m.I_com_P - I).norm(), kExactRel * I.norm()) << m.I_com_P << "\nvs\n" << I;
}

TEST(MassProperties, MeshedSphereMatchesTheClosedForm) {
  const double r = 5e-3;
  const Eigen::Vector3d c(1e-3, -2e-3, 3e-3);
  const auto sdf = [&](const Eigen::Vector3d& p) { return (p - c).norm() - r; };
  const scenes::TriangleMesh mesh = scenes::MeshFromSdf(sdf, c - Eigen::Vector3d::Constant(1.2 * r),
                                                        c + Eigen::Vector3d::Constant(1.2 * r), r / 20.0);
  const MassProperties m = ComputeMassProperties(mesh, kDensity);
  const double V = 4.0 / 3.0 * kPi * r * r * r, mass = kDensity * V;
  EXPECT_NEAR(m.volume_m3 / V, 1.0, kSphereVolumeRel);
  EXPECT_LT((m.p_P_com - c).norm(), kSphereVolumeRel * r);
  const double I = 0.4 * mass * r * r;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.I_com_P(i, i) / I, 1.0, kSphereInertiaRel) << i;
  EXPECT_LT(m.I_com_P.norm() - m.I_com_P.diagonal().norm(), kSphereInertiaRel * I);  // no products
}

// The Bowl: a 30 mm cube (z in [-30, 0] mm) less a 10 mm hemisphere at its top face.
TEST(MassProperties, BowlPhantomIsTheCubeLessItsHemisphere) {
  const scenes::Phantom phantom(scenes::LoadScenario("bowl").phantom);
  const MassProperties m = ComputeMassProperties(phantom.Mesh(0.5e-3), kDensity);
  const double a = 30e-3, r = 10e-3;
  const double V_cube = a * a * a, V_cavity = 2.0 / 3.0 * kPi * r * r * r;
  const double V = V_cube - V_cavity;
  // Centroids: the cube's at -a/2, the hemisphere's 3r/8 below its flat face.
  const double z = (V_cube * (-a / 2) - V_cavity * (-3.0 * r / 8.0)) / V;
  EXPECT_NEAR(m.mass_kg / (kDensity * V), 1.0, kBowlMassRel);
  EXPECT_NEAR(m.p_P_com.z(), z, kBowlComM);
  EXPECT_NEAR(m.p_P_com.x(), 0.0, kBowlComM);
  EXPECT_NEAR(m.p_P_com.y(), 0.0, kBowlComM);
  std::printf("Bowl phantom: %.3f g (closed form %.3f g), centre of mass z %.4f mm (%.4f mm)\n",
              m.mass_kg * 1e3, kDensity * V * 1e3, m.p_P_com.z() * 1e3, z * 1e3);
}

TEST(MassProperties, BadDensityOrInwardMeshThrows) {
  scenes::TriangleMesh box = Box(Eigen::Vector3d::Constant(1e-3), Eigen::Isometry3d::Identity());
  EXPECT_THROW(ComputeMassProperties(box, 0.0), std::invalid_argument);
  for (auto& t : box.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(ComputeMassProperties(box, kDensity), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::engine
