// scenes/phantom: signed distance against analytic points, spec checks, mesh.
#include "scenes/phantom.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scenes/fill.h"
#include "scenes/scenario.h"

namespace ctcr::scenes {
namespace {

constexpr double kMm = 1e-3;
// Closed-form distances in millimetres evaluated in double: round-off only.
constexpr double kDistTol = 1e-12;  // m
// Central-difference gradient (1 um step) of an SDF with mm-scale curvature.
constexpr double kGradTol = 1e-6;
// The acceptance bound of the issue: mesh volume within 1% of the analytic one.
constexpr double kVolumeRelTol = 1e-2;
// Mesher cell for the volume tests: 0.5 mm keeps every
// cavity's error near 0.2%, well inside the 1% bound.
constexpr double kCellM = 0.5e-3;

Eigen::Vector3d Mm(double x, double y, double z) { return Eigen::Vector3d(x, y, z) * kMm; }

PhantomSpec BowlSpec(double r_mm = 10.0) {
  PhantomSpec s;
  CavitySpec c;
  c.radius_mm = r_mm;
  s.cavities = {c};
  return s;
}

TEST(Phantom, BowlSignedDistanceAtAnalyticPoints) {
  const Phantom p(BowlSpec());
  // In the solid below the bowl: 10 mm to the bowl bottom and to the cube floor.
  EXPECT_NEAR(p.SignedDistance(Mm(0, 0, -20)), -10 * kMm, kDistTol);
  // In the cavity, 5 mm below the top: 5 mm to the spherical wall.
  EXPECT_NEAR(p.SignedDistance(Mm(0, 0, -5)), 5 * kMm, kDistTol);
  // In the solid near the rim: 1 mm under the top face (sphere 2.04 mm, side 3 mm).
  EXPECT_NEAR(p.SignedDistance(Mm(12, 0, -1)), -1 * kMm, kDistTol);
  // Beside the cube, level with the cavity: 5 mm to the side face.
  EXPECT_NEAR(p.SignedDistance(Mm(20, 0, -10)), 5 * kMm, kDistTol);
  // Beyond a cube corner: Euclidean distance to the corner.
  EXPECT_NEAR(p.SignedDistance(Mm(18, 19, 4)), std::sqrt(9.0 + 16.0 + 16.0) * kMm, kDistTol);
  // On the bowl's wall, at 45 degrees.
  const double c = 10.0 / std::sqrt(2.0);
  EXPECT_NEAR(p.SignedDistance(Mm(c, 0, -c)), 0.0, kDistTol);
  // Above the cavity the combination is a lower bound: sign right, value <= the
  // true 10.44 mm to the rim circle (documented in phantom.h).
  const double d = p.SignedDistance(Mm(0, 0, 3));
  EXPECT_GT(d, 0.0);
  EXPECT_LE(d, std::sqrt(109.0) * kMm);
}

TEST(Phantom, GradientPointsFromSolidIntoAir) {
  const Phantom p(BowlSpec());
  // In the cavity SDF = R - |p|: gradient -p/|p|.
  const Eigen::Vector3d q = Mm(0, 6, -3);
  EXPECT_LE((p.Gradient(q) + q.normalized()).norm(), kGradTol);
  // Solid under the top face, away from the rim: +z.
  EXPECT_LE((p.Gradient(Mm(13, 0, -0.5)) - Eigen::Vector3d::UnitZ()).norm(), kGradTol);
  // Solid near the side face x = +15 mm: +x.
  EXPECT_LE((p.Gradient(Mm(14.5, 2, -20)) - Eigen::Vector3d::UnitX()).norm(), kGradTol);
}

TEST(Phantom, CapsuleAndRotatedRoundedBoxDistances) {
  PhantomSpec s;
  CavitySpec cap;
  cap.shape = "capsule";
  cap.a_mm = {-5, -8, -2};
  cap.b_mm = {5, -8, -2};
  cap.radius_mm = 1.5;
  CavitySpec box;
  box.shape = "rounded_box";
  box.center_mm = {0, 5, 0};
  box.half_extents_mm = {6, 3, 2};
  box.rounding_mm = 1;
  box.yaw_deg = 90;  // long side now along y
  s.cavities = {cap, box};
  const Phantom p(s);
  // Capsule: beside its middle, 1.5 mm radius -> 1 mm into the cavity from the wall.
  EXPECT_NEAR(p.CavityDistance(Mm(0, -8, -2.5)), -1.0 * kMm, kDistTol);
  // Capsule end cap: 2 mm past end b along the axis -> 0.5 mm outside it.
  EXPECT_NEAR(p.CavityDistance(Mm(7, -8, -2)), 0.5 * kMm, kDistTol);
  // Box turned 90 deg: it reaches y = 5 +- 6 mm and x = +-3 mm.
  EXPECT_NEAR(p.CavityDistance(Mm(0, 10, -1)), -1.0 * kMm, kDistTol);
  EXPECT_NEAR(p.CavityDistance(Mm(4, 5, -1)), 1.0 * kMm, kDistTol);
  EXPECT_TRUE(p.InCavity(Mm(0, 10, -1)));
  EXPECT_FALSE(p.InCavity(Mm(0, 10, 0.5)));  // above the top face is not cavity
}

TEST(Phantom, SpecRejectsCavitiesThroughTheWallsWithTheirIndex) {
  PhantomSpec s = BowlSpec(10);
  s.cavities[0].center_mm = {5, 0, 0};  // reaches x = 15 mm, the side face
  try {
    Phantom p(s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cavities[0]"), std::string::npos) << e.what();
  }
  PhantomSpec deep = BowlSpec(10);
  deep.cavities[0].center_mm = {0, 0, -20};
  EXPECT_THROW(Phantom{deep}, std::invalid_argument);  // through the floor
  PhantomSpec none;
  EXPECT_THROW(Phantom{none}, std::invalid_argument);
  PhantomSpec round = BowlSpec(5);
  round.cavities[0].shape = "rounded_box";
  round.cavities[0].half_extents_mm = {5, 5, 1};
  round.cavities[0].rounding_mm = 2;  // more than the 1 mm half height
  EXPECT_THROW(Phantom{round}, std::invalid_argument);
}

TEST(Phantom, BowlMeshIsWatertightWithTheAnalyticVolumes) {
  const double r = 10 * kMm;
  const Phantom p(BowlSpec(10));
  const TriangleMesh m = p.Mesh(kCellM);
  ASSERT_TRUE(m.IsWatertight());
  const double cube = std::pow(30 * kMm, 3);
  const double hemisphere = 2.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(m.Volume(), cube - hemisphere, kVolumeRelTol * (cube - hemisphere));
  // The cavity alone, which is the stricter test: 1% of 2.09 mL.
  EXPECT_NEAR(cube - m.Volume(), hemisphere, kVolumeRelTol * hemisphere);
  // Every vertex lies on the zero level set (projected); at the rim, where the
  // SDF has a kink, Newton steps stall at ~2 um: 5 um is 1% of the cell.
  constexpr double kOnSurface = 5e-6;  // m
  double worst = 0.0;
  for (const auto& v : m.vertices) worst = std::max(worst, std::abs(p.SignedDistance(v)));
  EXPECT_LT(worst, kOnSurface);
}

TEST(Phantom, TwoSpheresMeshVolume) {
  const ScenarioSpec s = LoadScenario("two_spheres");
  const Phantom p(s.phantom);
  const TriangleMesh m = p.Mesh(kCellM);
  ASSERT_TRUE(m.IsWatertight());
  const double r = 5.5 * kMm;
  const double cavities = 2 * 2.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(std::pow(30 * kMm, 3) - m.Volume(), cavities, kVolumeRelTol * cavities);
}

TEST(Phantom, TerrainMeshesAgreeWithTheIntegratedCavity) {
  // No closed form for the unions: compare two independent numerical volumes,
  // the mesh's divergence-theorem volume and the column integration of fill.h.
  for (const char* name : {"terrain_flat", "terrain_curved"}) {
    const Phantom p(LoadScenario(name).phantom);
    const TriangleMesh m = p.Mesh(kCellM);
    ASSERT_TRUE(m.IsWatertight()) << name;
    const double integrated = CavityProfile(p).Capacity();
    EXPECT_NEAR(std::pow(30 * kMm, 3) - m.Volume(), integrated, kVolumeRelTol * integrated)
        << name;
  }
}

TEST(Phantom, MeshCellOutOfRangeThrows) {
  const Phantom p(BowlSpec());
  EXPECT_THROW(p.Mesh(0.0), std::invalid_argument);
  EXPECT_THROW(p.Mesh(0.02), std::invalid_argument);  // > cube / 4
}

TEST(Phantom, BodyAndCavityBoxes) {
  const Phantom p(BowlSpec(10));
  EXPECT_TRUE(p.BodyAabb().lo.isApprox(Mm(-15, -15, -30)));
  EXPECT_TRUE(p.BodyAabb().hi.isApprox(Mm(15, 15, 0)));
  EXPECT_TRUE(p.CavityAabb().lo.isApprox(Mm(-10, -10, -10)));
  EXPECT_NEAR(p.CavityAabb().hi.z(), 0.0, kDistTol);  // clipped at the top face
}

}  // namespace
}  // namespace ctcr::scenes
