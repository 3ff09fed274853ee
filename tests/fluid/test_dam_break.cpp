// Dam break at decimetre scale against Martin and Moyce (1952).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

constexpr double kFrontTol = 0.10;  // issue 4: front within 10% of the data (SPH fronts lead)

double Front(const FluidState& s, double /*spacing*/) {
  // Fifth-largest x: a few spray particles ahead of the front are not the front.
  std::vector<double> x = s.x;
  std::nth_element(x.begin(), x.end() - 5, x.end());
  return *(x.end() - 5);
}

void RunDamBreak(double a, double spacing) {
  FluidParams p = WaterParams();
  p.particle_spacing_m = spacing;
  p.surface_tension_n_per_m = 0.0;  // Bond number ~ 1e3 at this scale
  p.adhesion = 0.0;
  p.dt_max_s = 1e-3;
  const double width = 4 * spacing;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(5 * a, width, 3 * a), Eigen::Vector3d(a, width, 2 * a));
  const double g = 9.81;
  const double t_scale = std::sqrt(a / (2 * g));  // t = T sqrt(a / 2g)
  const double data[5][2] = {{0.84, 1.22}, {1.43, 1.67}, {1.98, 2.33}, {2.51, 3.00}, {2.98, 3.67}};
  StepInputs in;
  for (const auto& tz : data) {
    const double t = tz[0] * t_scale;
    in.dt_s = t - sc.state.time_s;
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    const double z = Front(sc.state, spacing) / a;
    std::printf("T %.2f Z %.3f (data %.2f) dt %.2e\n", tz[0], z, tz[1], r.mean_dt_s);
    EXPECT_NEAR(z / tz[1], 1.0, kFrontTol) << "T = " << tz[0];
  }
}

// Measured (2026-12-15): Z = 1.310, 1.828, 2.405, 3.077, 3.742, i.e. +7, +9.5, +3, +3, +2%
// against the data with wall_pressure_factor 1.5 (Akinci factor 1: +4, +7, +3, +2, +1%;
// before the hydrostatic wall pressure, model.cpp: +7..+11%).
TEST(DamBreak, MartinMoyceFrontAtDecimetreScale) { RunDamBreak(0.05, 2.5e-3); }
// Twice the column at the same spacing (4x the particles, ~30 s): run by hand with
// --gtest_also_run_disabled_tests. Measured +9, +9, +5, +5, +4% (wall factor 1.5; 1: +7, +9, +5, +4, +3%).
TEST(DamBreakSlow, DISABLED_MartinMoyceFrontFine) { RunDamBreak(0.1, 2.5e-3); }

}  // namespace
}  // namespace ctcr::fluid
