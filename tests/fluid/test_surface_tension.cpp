// Surface tension (Akinci 2013 cohesion and curvature) on a free drop without gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "fluid/bench/drop_scene.h"

namespace ctcr::fluid {
namespace {

using bench::MakeDropScene;
using bench::RmsRadius;

// A free blood drop at rest shows the pair forces' spurious currents, 0.014-0.04 m/s at
// 0.5 mm (drop_probe --mode static); one beyond the capillary step flies apart at
// 0.9 m/s. The bound lies between.
constexpr double kRestSpeedMPerS = 0.2;
// The cut lattice rounds off by a few percent of a spacing; flying apart grew the RMS
// radius from 5 to 89 mm in 0.2 s.
constexpr double kRadiusTol = 0.02;
// Cohesion and curvature act in equal and opposite pairs, pressure too, and no wall is
// near: the total momentum is round-off (measured 5e-17 of N vmax).
constexpr double kMomentumTol = 1e-9;

// Rayleigh's l = 2 frequency gives the surface tension the drop acts with. The model
// reads 0.84-1.20x the sigma set over R 3-5 mm at 0.5 mm and swings of 0.1-0.2 of the
// mean square radius (drop_probe; the spread is the cohesion's spurious elasticity,
// fluid/MEASUREMENTS.md). Without the calibration it read 4-5x. The calibration
// (kKirkwoodBuffExcess, model.cpp) was fitted on these same drops, so this test guards it
// against regressions; the held-out test below checks that it carries over. Beyond them it reads stiffer (R 6 mm: 1.5x; R 3 mm at 0.25 mm:
// 1.4x; model.cpp, MEASUREMENTS.md), which is not asserted here.
constexpr double kRayleighSigmaTol = 0.25;
// A radius the fit never saw, R 4.5 mm at 0.5 mm: 0.956x measured (2026-12-25). The fitted
// drops read 0.84-1.12x at this amplitude, hence the band; the coefficient 20% off
// (kKirkwoodBuffExcess 4 for 5) read 1.46x here and failed it. Not every radius carries over so well: R 3.5 mm
// reads 0.74x, outside even the fitted drops' 25% (fluid/MEASUREMENTS.md, 2026-12-25), so
// the calibration holds to 25% from R 4 mm up, not over R 3-5 mm as its note said.
constexpr double kHeldOutRadiusM = 4.5e-3;
constexpr double kHeldOutSigmaTol = 0.15;

// A drop on a floor settles to a spherical cap (Laplace: uniform curvature), so its
// contact angle from height and volume and from height and base radius agree. Half a
// spacing of error in the height moves either by ~4 deg at R 3 mm, 0.5 mm; they agreed
// within 2.4-4.8 deg (drop_probe --mode sessile, 0.3-0.4 s).
constexpr double kCapAgreementRad = 8.0 * std::numbers::pi / 180.0;
// adhesion 0.5 -> 1 moved the angle from 130-131 to 85 deg; a response of under 20 deg
// would mean the wall's pull is lost.
constexpr double kAngleResponseRad = 20.0 * std::numbers::pi / 180.0;
// At adhesion 1.5 the drop spread into a film one layer thick (2.5 deg).
constexpr double kFilmAngleRad = 15.0 * std::numbers::pi / 180.0;

FluidParams Blood(double spacing_m) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = spacing_m;
  p.surface_tension_enabled = true;
  return p;
}

TEST(SurfaceTension, ABloodDropHoldsTogetherAtTheDefaultStep) {
  const FluidParams p = Blood(5e-4);
  ASSERT_DOUBLE_EQ(p.dt_max_s, 1e-3);  // 1.64x the capillary step at 0.5 mm: the test's point
  bench::DropScene d = MakeDropScene(p, 5e-3);
  const double r0 = RmsRadius(d.state);
  const StepInputs in = bench::DropStepInputs();
  double vmax = 0.0;
  for (int t = 0; t < 200; ++t) {
    const StepResult r = Step(*d.model, d.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    if (t >= 100) vmax = std::max(vmax, r.max_speed_m_per_s);
  }
  EXPECT_LT(vmax, kRestSpeedMPerS);
  EXPECT_NEAR(RmsRadius(d.state) / r0, 1.0, kRadiusTol);
}

TEST(SurfaceTension, ADropRingsAtRayleighsFrequency) {
  const FluidParams p = Blood(5e-4);
  for (double radius_m : {3e-3, 5e-3}) {
    const bench::Oscillation o = bench::MeasureQuadrupoleOscillation(p, radius_m, 0.2, 0.4);
    ASSERT_EQ(o.t_s.size(), 400u) << "a step failed";
    EXPECT_NEAR(o.effective_sigma(p, radius_m) / p.surface_tension_n_per_m, 1.0, kRayleighSigmaTol)
        << "R " << radius_m * 1e3 << " mm: w " << o.fit.natural_omega() << " rad/s, Rayleigh "
        << o.rayleigh_omega;
  }
}

// A radius the calibration never saw (it was fitted on R 3, 4 and 5 mm): the constant must
// carry over, not only reproduce the drops it was fitted on.
TEST(SurfaceTension, ADropOfAHeldOutRadiusRingsAtRayleighsFrequency) {
  const FluidParams p = Blood(5e-4);
  const bench::Oscillation o = bench::MeasureQuadrupoleOscillation(p, kHeldOutRadiusM, 0.2, 0.4);
  ASSERT_EQ(o.t_s.size(), 400u) << "a step failed";
  const double ratio = o.effective_sigma(p, kHeldOutRadiusM) / p.surface_tension_n_per_m;
  std::printf("R %.1f mm: effective sigma %.3f x the set one\n", kHeldOutRadiusM * 1e3, ratio);
  EXPECT_NEAR(ratio, 1.0, kHeldOutSigmaTol);
}

bench::Cap SettledCap(double adhesion) {
  FluidParams p = Blood(5e-4);
  p.adhesion = adhesion;
  bench::DropScene d = bench::MakeSessileScene(p, 3e-3);
  const StepInputs in = bench::DropStepInputs();
  for (int t = 0; t < 300; ++t) {
    const StepResult r = Step(*d.model, d.state, in);
    EXPECT_EQ(r.status, FluidStatus::kOk) << r.message;
  }
  return bench::MeasureCap(d.state, p.particle_spacing_m);
}

TEST(SurfaceTension, ADropOnAFloorSettlesToACapWhoseAngleFollowsTheAdhesion) {
  const bench::Cap weak = SettledCap(0.5), neutral = SettledCap(1.0), film = SettledCap(1.5);
  for (const bench::Cap& cap : {weak, neutral})
    EXPECT_NEAR(cap.theta_volume_rad, cap.theta_base_rad, kCapAgreementRad)
        << "height " << cap.height_m * 1e3 << " mm, base radius " << cap.base_radius_m * 1e3 << " mm";
  EXPECT_GT(weak.theta_volume_rad - neutral.theta_volume_rad, kAngleResponseRad);
  EXPECT_LT(film.theta_volume_rad, kFilmAngleRad);
}

TEST(SurfaceTension, PairForcesKeepTheDropsMomentumZero) {
  FluidParams p = Blood(5e-4);
  // Viscosity off: its Morris form weights a pair by the neighbour's density alone, so it
  // conserves momentum only where the two densities agree (here it left 2e-6 of N vmax).
  p.dynamic_viscosity_pa_s = 0.0;
  bench::DropScene d = MakeDropScene(p, 2.5e-3);
  const StepInputs in = bench::DropStepInputs();
  bench::StartQuadrupoleMode(d.state, 10.0);  // symmetric about the centre: zero momentum
  double speed_scale = 0.0;
  for (int t = 0; t < 50; ++t) {
    const StepResult r = Step(*d.model, d.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    speed_scale = std::max(speed_scale, r.max_speed_m_per_s);
  }
  Eigen::Vector3d v_sum = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < d.state.size(); ++i) v_sum += d.state.velocity(i);
  EXPECT_LT(v_sum.norm(), kMomentumTol * double(d.state.size()) * speed_scale);
}

}  // namespace
}  // namespace ctcr::fluid
