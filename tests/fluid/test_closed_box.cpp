// Closed box: a liquid block collapses and sloshes; energy must not grow.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// Energy may rise only by solver round-off: 1% of the potential energy released
// by the collapse (the pressure solve stops at a density tolerance, not exactly).
constexpr double kEnergyRiseTol = 0.01;

TEST(ClosedBox, EnergyNeverIncreasesAndMassIsExact) {
  FluidParams p = WaterParams();
  p.particle_spacing_m = 5e-4;
  p.surface_tension_n_per_m = 0.0;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 3e-3, 6e-3), Eigen::Vector3d(3e-3, 3e-3, 4e-3),
                                  /*open_top=*/false);
  RelaxSeededState(*sc.model, sc.state);  // the lattice is not at rest in corners
  const int64_t n0 = sc.state.size();
  const double mass0 = double(n0) * sc.model->particle_mass_kg();
  StepInputs in;
  in.dt_s = 0.004;
  auto energy = [&] { return testing::KineticEnergy(*sc.model, sc.state) + testing::PotentialEnergy(*sc.model, sc.state); };
  const double e0 = energy();
  std::vector<double> e{e0};
  for (int k = 0; k < 40; ++k) {  // 0.16 s: collapse, run-up and slosh
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    ASSERT_EQ(sc.state.size(), n0);
    e.push_back(energy());
  }
  const double released = e0 - e.back();
  std::printf("E0 %.4e released %.4e\n", e0, released);
  ASSERT_GT(released, 0.0);
  double lowest = e0;
  for (size_t k = 1; k < e.size(); ++k) {
    EXPECT_LE(e[k] - lowest, kEnergyRiseTol * released) << "step " << k;
    lowest = std::min(lowest, e[k]);
  }
  EXPECT_EQ(sc.state.size(), n0);
  EXPECT_EQ(double(sc.state.size()) * sc.model->particle_mass_kg(), mass0);
  EXPECT_EQ(sc.state.removed_count, 0);
}

}  // namespace
}  // namespace ctcr::fluid
