// FluidModel::WallVolume: the wall volume fraction and gradient the solver's contacts
// take, at a flat wall, against the flat-wall table it is fitted from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// The baked volume distance is stored in floats (1e-7 relative of ~1 mm, times a slope of
// ~1,300/m) and the table is linear between samples h/128 apart: 5e-4 of psi either way.
constexpr double kPsiTol = 5e-4;
// Its gradient is a central difference over two grid steps of the same floats: 0.5%.
constexpr double kGradRelTol = 5e-3;
// The barrier reads the baked floor distance (floats: 1e-7 relative of z, so u is off by
// 1e-7 at most and its b u^2 by 1e-8) and adds its slope (~500 1/m) to the same sum.
constexpr double kBarrierPsiTol = 1e-8;
constexpr double kBarrierGradTol = 1e-3;  // 1/m

// The fitted flat-wall psi at distance d (m), from the public table.
double FlatPsi(const FluidModel& m, double d) {
  const FluidModel::VolumeFractionTable t = m.wall_volume_table();
  const double u = std::clamp((d + m.wall_shift_m() - t.d0_m) / t.step_m, 0.0, double(t.psi.size() - 1) - 1e-9);
  const size_t i = static_cast<size_t>(u);
  return m.wall_scale() * ((1 - (u - i)) * t.psi[i] + (u - i) * t.psi[i + 1]);
}

TEST(WallVolume, AtAFlatFloorIsTheFittedFlatWallTable) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = 5e-4;
  // An 8 mm box filled 3 mm: the points lie 4 mm from every side wall.
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 8e-3, 8e-3), Eigen::Vector3d(8e-3, 8e-3, 3e-3));
  const FluidModel& m = *sc.model;
  const double h = m.support_radius_m();
  for (const double z : {0.05e-3, 0.089e-3, 0.25e-3, 0.5e-3, 0.8e-3}) {
    Eigen::Vector3d g;
    const double psi = m.WallVolume(0, Eigen::Vector3d(4.1e-3, 3.9e-3, z), &g);
    EXPECT_NEAR(psi, FlatPsi(m, z), kPsiTol) << "z = " << z;
    const double e = 1e-6;  // m: the table's slope by a central difference
    const double slope = (FlatPsi(m, z + e) - FlatPsi(m, z - e)) / (2 * e);
    EXPECT_NEAR(g.z(), slope, kGradRelTol * std::abs(slope)) << "z = " << z;
    EXPECT_NEAR(g.x(), 0.0, kGradRelTol * std::abs(slope)) << "z = " << z;
    EXPECT_NEAR(g.y(), 0.0, kGradRelTol * std::abs(slope)) << "z = " << z;
  }
  // Out of the support's reach: nothing, and no gradient.
  Eigen::Vector3d g;
  EXPECT_EQ(m.WallVolume(0, Eigen::Vector3d(4e-3, 4e-3, h), &g), 0.0);
  EXPECT_EQ(g, Eigen::Vector3d::Zero());
}

TEST(WallVolume, TheBarrierAddsItsVolumeBelowItsReach) {
  // FluidParams::wall_barrier b adds b u^2, u = (r - d) / r, below r = 1.5 clearances, and
  // its gradient -2 b u / r along the wall's normal.
  FluidParams p = BloodParams();
  p.particle_spacing_m = 5e-4;
  const Eigen::Vector3d size(8e-3, 8e-3, 8e-3), fill(8e-3, 8e-3, 3e-3);
  auto plain = testing::MakeBoxScene(p, size, fill);
  p.wall_barrier = 0.03;
  auto barrier = testing::MakeBoxScene(p, size, fill);
  const double r = 1.5 * p.wall_clearance_factor * p.particle_spacing_m;
  for (const double z : {0.02e-3, 0.075e-3, 0.1e-3, 0.2e-3}) {
    const Eigen::Vector3d x(4.1e-3, 3.9e-3, z);
    Eigen::Vector3d g0, g1;
    const double psi0 = plain.model->WallVolume(0, x, &g0), psi1 = barrier.model->WallVolume(0, x, &g1);
    const double u = std::max(r - z, 0.0) / r;
    EXPECT_NEAR(psi1 - psi0, 0.03 * u * u, kBarrierPsiTol) << "z = " << z;
    EXPECT_NEAR(g1.z() - g0.z(), -2.0 * 0.03 * u / r, kBarrierGradTol) << "z = " << z;
    EXPECT_NEAR(g1.x() - g0.x(), 0.0, kBarrierGradTol) << "z = " << z;
  }
}

}  // namespace
}  // namespace ctcr::fluid
