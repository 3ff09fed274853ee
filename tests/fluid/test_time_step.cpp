// The adaptive sub-step's bounds beyond the CFL condition (model.cpp: the viscous step).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "fluid/bench/drop_scene.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// A drop that starts at rest with no gravity and no surface tension has nothing to move
// it; the pressure solve's residual leaves it at ~1e-6 m/s. Beyond the viscous step the
// explicit viscosity amplifies that noise until the drop flies apart (1 m/s and more).
constexpr double kRestSpeedMPerS = 1e-3;

TEST(TimeStep, AHoneyThickDropStaysAtRestAtTheDefaultStep) {
  // The viscous step (kViscousStepFraction s^2 / nu): 0.13 and 0.027 ms at 0.5 mm.
  for (double viscosity_pa_s : {0.2, 1.0}) {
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

// A turning body's wall moves at |w| r where the liquid is: the sub-step holds the wall's
// travel to the CFL fraction of a spacing there, as for a translating one. A box holding
// a still pool, turned at 60 rad/s about its corner, moves its far wall at ~0.5 m/s: the
// sub-step falls from dt_max to ~0.4 ms (it stayed at dt_max: the body's origin is at rest).
TEST(TimeStep, ATurningBodysWallsBoundTheSubStep) {
  FluidParams p = BloodParams();
  p.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 4e-3, 6e-3), Eigen::Vector3d(8e-3, 4e-3, 2e-3));
  double r_max = 0.0;  // m, the farthest particle from the turning axis's point (the origin)
  for (int64_t i = 0; i < sc.state.size(); ++i)
    r_max = std::max(r_max, Eigen::Vector3d(sc.state.x[i], sc.state.y[i], sc.state.z[i]).norm());
  constexpr double kOmega = 60.0;  // rad/s about z
  const double dt_bound = p.cfl_number * p.particle_spacing_m / (kOmega * r_max);
  ASSERT_LT(dt_bound, 0.5 * p.dt_max_s) << "the test needs the turning wall to bind";
  // The first step starts from its own pose (no step before it): the box where the pool
  // was seeded, turning at kOmega. Its first sub-step, with the liquid still at rest, is
  // bounded by the wall alone; a world step of dt_max would otherwise be one sub-step
  // (later ones are bounded by the liquid the wall sets moving).
  StepInputs in;
  in.dt_s = p.dt_max_s;
  BoundaryPose pose;
  pose.w_W = Eigen::Vector3d(0.0, 0.0, kOmega);
  in.bodies = {pose};
  const StepResult r = Step(*sc.model, sc.state, in);
  ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
  EXPECT_LE(r.min_dt_s, dt_bound * (1.0 + 1e-12)) << "mean " << r.mean_dt_s;
}

// The sub-step is clamped to dt_min_s after the stability bounds, so a liquid whose
// viscous bound lies below it would run unstable: the model refuses it and names the keys.
TEST(TimeStep, ALiquidTooViscousForDtMinIsRefused) {
  FluidParams p = BloodParams();
  p.dynamic_viscosity_pa_s = 10.0;  // viscous step 2.7e-6 s at 0.5 mm, under dt_min_s 1e-5 s
  try {
    FluidModel m(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* key : {"dynamic_viscosity_pa_s", "particle_spacing_m", "dt_min_s", "2.65"})
      EXPECT_NE(msg.find(key), std::string::npos) << key << " in: " << msg;
  }
  p.dt_min_s = 1e-6;  // below the bound: accepted
  EXPECT_NO_THROW(FluidModel{p});
}

TEST(TimeStep, SurfaceTensionTooStiffForDtMinIsRefused) {
  FluidParams p = BloodParams();
  p.surface_tension_enabled = true;
  p.particle_spacing_m = 2e-5;  // capillary step 4.2e-6 s for blood, under dt_min_s 1e-5 s
  p.dynamic_viscosity_pa_s = 0.0;
  try {
    FluidModel m(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* key : {"surface_tension_n_per_m", "particle_spacing_m", "dt_min_s"})
      EXPECT_NE(msg.find(key), std::string::npos) << key << " in: " << msg;
  }
}

}  // namespace
}  // namespace ctcr::fluid
