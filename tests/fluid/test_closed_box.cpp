// Closed box: a liquid block collapses and sloshes; energy must not grow.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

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
  // kg: each particle's mass (its fraction of the lattice mass while a sink fades it out).
  auto mass = [&] {
    double m = 0.0;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      m += sc.model->particle_mass_kg() *
           (sc.state.mass_fraction.empty() ? 1.0 : sc.state.mass_fraction[i]);
    return m;
  };
  const double mass0 = mass();
  StepInputs in;
  in.dt_s = 0.004;
  auto energy = [&] { return testing::KineticEnergy(*sc.model, sc.state) + testing::PotentialEnergy(*sc.model, sc.state); };
  const double e0 = energy();
  std::vector<double> e{e0};
  for (int k = 0; k < 40; ++k) {  // 0.16 s: collapse, run-up and slosh
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    // Mass exact: no particle made, removed, faded or lost through a wall or the lid.
    ASSERT_EQ(sc.state.size(), n0) << "step " << k;
    EXPECT_EQ(r.removed_this_step + r.emitted_this_step, 0) << "step " << k;
    EXPECT_TRUE(sc.state.mass_fraction.empty()) << "step " << k;
    EXPECT_EQ(mass(), mass0) << "step " << k;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      ASSERT_GT(sc.box(sc.state.position(i)), 0.0) << "step " << k << ": particle " << i << " left the box";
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
  EXPECT_EQ(sc.state.initial_count, n0);
  EXPECT_EQ(sc.state.removed_count + sc.state.emitted_count, 0);
}

// A relaxation that fails says so: a non-finite particle stops the first step (NaN).
TEST(RelaxSeededState, ThrowsWithTheStepsMessageOnANonFiniteState) {
  auto sc = testing::MakeBoxScene(WaterParams(), Eigen::Vector3d(3e-3, 3e-3, 3e-3),
                                  Eigen::Vector3d(3e-3, 3e-3, 2e-3), /*open_top=*/false);
  sc.state.vz[0] = std::numeric_limits<double>::quiet_NaN();
  try {
    RelaxSeededState(*sc.model, sc.state);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite position or velocity"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ctcr::fluid
