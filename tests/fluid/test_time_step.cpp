// The adaptive sub-step's bounds beyond the CFL condition (fluid.cpp: the viscous step).
#include <gtest/gtest.h>

#include "fluid/bench/drop_scene.h"

namespace ctcr::fluid {
namespace {

// A drop that starts at rest with no gravity and no surface tension has nothing to move
// it; the pressure solve's residual leaves it at ~1e-6 m/s. Beyond the viscous step the
// explicit viscosity amplifies that noise until the drop flies apart (1 m/s and more).
constexpr double kRestSpeedMPerS = 1e-3;

TEST(TimeStep, AHoneyThickDropStaysAtRestAtTheDefaultStep) {
  for (double viscosity_pa_s : {0.2, 1.0}) {  // the viscous step: 0.66 and 0.13 ms at 0.5 mm
    FluidParams p = BloodParams();
    p.dynamic_viscosity_pa_s = viscosity_pa_s;
    ASSERT_DOUBLE_EQ(p.dt_max_s, 1e-3);
    bench::DropScene d = bench::MakeDropScene(p, 3e-3);
    const StepInputs in = bench::DropStepInputs();
    double vmax = 0.0;
    for (int t = 0; t < 100; ++t) {
      const StepResult r = Step(*d.model, d.state, in);
      ASSERT_EQ(r.status, FluidStatus::kOk) << viscosity_pa_s << " Pa s: " << r.message;
      vmax = std::max(vmax, r.max_speed_m_per_s);
    }
    EXPECT_LT(vmax, kRestSpeedMPerS) << viscosity_pa_s << " Pa s";
  }
}

}  // namespace
}  // namespace ctcr::fluid
