// scenes/fill: cavity volume below a level and the level for a volume.
#include "scenes/fill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "scenes/scenario.h"

namespace ctcr::scenes {
namespace {

constexpr double kMm = 1e-3;
// Column integration at 0.2 mm on mm-sized cavities: the midpoint rule over
// the footprint misses at most a fraction of a column along the rim, ~0.3%.
constexpr double kIntegrationRelTol = 3e-3;
// The acceptance bound of the issue for the fill.
constexpr double kFillRelTol = 3e-2;

// Spherical cap of depth h in a sphere of radius r: pi h^2 (3r - h) / 3.
double Cap(double r, double h) { return std::numbers::pi * h * h * (3 * r - h) / 3.0; }

Phantom Bowl() {
  PhantomSpec s;
  CavitySpec c;
  c.radius_mm = 10;
  s.cavities = {c};
  return Phantom(s);
}

TEST(Fill, HemisphereVolumeBelowLevelsMatchesTheCapFormula) {
  const Phantom p = Bowl();
  const CavityProfile profile(p);
  const double r = 10 * kMm;
  for (double z_mm : {-9.0, -7.5, -5.0, -2.0, -0.5, 0.0}) {
    const double exact = Cap(r, r + z_mm * kMm);
    EXPECT_NEAR(profile.VolumeBelow(z_mm * kMm), exact, kIntegrationRelTol * exact) << z_mm;
  }
  EXPECT_EQ(profile.VolumeBelow(-11 * kMm), 0.0);
  EXPECT_DOUBLE_EQ(profile.VolumeBelow(5 * kMm), profile.Capacity());  // the rim caps it
  // Column centres miss the axis by ~0.14 mm: the deepest found lies
  // rho^2 / (2 r) ~ 1 um above the true bottom.
  constexpr double kBottomTol = 5e-6;  // m
  EXPECT_NEAR(profile.BottomZ(), -r, kBottomTol);
}

TEST(Fill, LevelForTheBowlsLiquidHoldsItWithinThreePercent) {
  const Phantom p = Bowl();
  const double v = 1.5e-6;  // 1.5 mL
  const double z = FillLevelForVolume(p, v);
  // Judge by the closed form at the returned level, not by the integrator itself.
  const double exact_at_level = Cap(10 * kMm, 10 * kMm + z);
  EXPECT_NEAR(exact_at_level, v, kFillRelTol * v);
  // Bisection to 1 nm in level: ~3e-13 m^3 over a 3 cm^2 liquid surface.
  constexpr double kBisectionRelTol = 1e-6;
  EXPECT_NEAR(VolumeBelowLevel(p, z), v, kBisectionRelTol * v);
}

TEST(Fill, TwoSpheresShareTheLevelEqually) {
  const Phantom p(LoadScenario("two_spheres").phantom);
  const double v = 0.5e-6;
  const double z = FillLevelForVolume(p, v);
  const double exact_at_level = 2 * Cap(5.5 * kMm, 5.5 * kMm + z);
  EXPECT_NEAR(exact_at_level, v, kFillRelTol * v);
}

TEST(Fill, EveryScenarioFitsAndAGridCountAgreesWithinThreePercent) {
  // An independent estimate: count cell centres in the cavity below the level
  // (a different quadrature from the column bisection). Cells are thin in z
  // (0.05 mm) and their layers end at the level, because a flat pool floor or
  // liquid surface otherwise shifts the count by half a layer times ~4 cm^2.
  constexpr double kVoxel = 0.25e-3, kLayer = 0.05e-3;
  for (const std::string& name : ScenarioNames()) {
    const ScenarioSpec s = LoadScenario(name);
    const Phantom p(s.phantom);
    const double z = FillLevelForVolume(p, s.LiquidVolume());
    EXPECT_LT(z, 0.0) << name;
    const Aabb box = p.CavityAabb();
    long count = 0;
    for (double x = box.lo.x() + kVoxel / 2; x < box.hi.x(); x += kVoxel)
      for (double y = box.lo.y() + kVoxel / 2; y < box.hi.y(); y += kVoxel)
        for (double zz = z - kLayer / 2; zz > box.lo.z(); zz -= kLayer)
          count += p.InCavity(Eigen::Vector3d(x, y, zz)) ? 1 : 0;
    const double voxels = count * kVoxel * kVoxel * kLayer;
    EXPECT_NEAR(voxels, s.LiquidVolume(), kFillRelTol * s.LiquidVolume()) << name;
  }
}

TEST(Fill, VolumeBeyondTheRimOrNotPositiveIsRejected) {
  const Phantom p = Bowl();
  EXPECT_THROW(FillLevelForVolume(p, 3e-6), std::invalid_argument);  // 2.09 mL cavity
  EXPECT_THROW(FillLevelForVolume(p, 0.0), std::invalid_argument);
  EXPECT_THROW(CavityProfile(p, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::scenes
