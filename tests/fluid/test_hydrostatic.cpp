// Hydrostatic column of blood at rest in an open box.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

constexpr double kMeanDensityErrorMax = 5e-3;  // issue 4: mean density error under 0.5%
constexpr double kPressureGradientTol = 0.10;  // issue 4: within 10% of rho g
constexpr double kWallForceTol = 0.02;         // issue 4: wall force = weight within 2%

TEST(Hydrostatic, ColumnAtRest) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = 5e-4;
  const double W = 4e-3, H = 8e-3;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(W, W, 2 * H), Eigen::Vector3d(W, W, H));
  const int64_t n0 = sc.state.size();
  StepInputs in;
  in.dt_s = 0.004;
  StepResult r;
  std::vector<double> ke;
  Eigen::Vector3d force_avg = Eigen::Vector3d::Zero();
  int force_n = 0;
  const int steps = 100;  // 0.4 s: settles within ~0.15 s
  for (int k = 0; k < steps; ++k) {
    r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    ke.push_back(testing::KineticEnergy(*sc.model, sc.state));
    if (k >= steps - 25) {
      force_avg += r.body_loads[0].force_W;
      ++force_n;
    }
    if (k % 10 == 0)
      std::printf("step %d ke %.3e err %.4f max %.4f dt %.2e it %d F %.4e\n", k, ke.back(),
                  r.mean_density_error, r.max_density_error, r.mean_dt_s, r.solver_iterations,
                  r.body_loads[0].force_W.z());
  }
  ASSERT_EQ(sc.state.size(), n0);
  EXPECT_LT(r.mean_density_error, kMeanDensityErrorMax);
  // Settled, the column's velocity divergence starts within its tolerance, so each
  // sub-step's divergence solve runs only its minimum; the density solves hold the
  // weight and run at least as many.
  EXPECT_EQ(r.divergence_iterations, r.substeps * p.min_solver_iterations);
  EXPECT_GE(r.solver_iterations - r.divergence_iterations, r.substeps * p.min_solver_iterations);

  // Pressure gradient: least squares p(z) over particles away from walls and surface.
  double zmax = 0.0;
  for (int64_t i = 0; i < sc.state.size(); ++i) zmax = std::max(zmax, sc.state.z[i]);
  double sz = 0, sp = 0, szz = 0, szp = 0;
  int cnt = 0;
  const double margin = p.support_radius();
  for (int64_t i = 0; i < sc.state.size(); ++i) {
    const Eigen::Vector3d x = sc.state.position(i);
    if (x.x() < margin || x.x() > W - margin || x.y() < margin || x.y() > W - margin) continue;
    // One support radius below the surface: the top layers are under-dense and unpressurised.
    if (x.z() < margin || x.z() > zmax - margin) continue;
    sz += x.z(); sp += sc.state.pressure_pa[i]; szz += x.z() * x.z(); szp += x.z() * sc.state.pressure_pa[i];
    ++cnt;
  }
  ASSERT_GT(cnt, 20);
  const double slope = (cnt * szp - sz * sp) / (cnt * szz - sz * sz);
  const double rho_g = p.rest_density_kg_per_m3 * 9.81;
  std::printf("dp/dz %.1f Pa/m vs -rho g %.1f\n", slope, -rho_g);
  // Measured 1.01-1.06 rho g over the last 0.1 s (hydrostatic wall pressure, model.cpp);
  // 1.036 with wall_pressure_factor 1.5 at dt_max 1 ms.
  EXPECT_NEAR(-slope / rho_g, 1.0, kPressureGradientTol);

  // Total wall force (averaged over the last 0.1 s) equals the weight.
  force_avg /= force_n;
  const double weight = double(n0) * sc.model->particle_mass_kg() * 9.81;
  std::printf("wall force %.5e N vs weight %.5e N\n", -force_avg.z(), weight);
  EXPECT_NEAR(-force_avg.z() / weight, 1.0, kWallForceTol);
  EXPECT_LT(std::abs(force_avg.x()) + std::abs(force_avg.y()), kWallForceTol * weight);

  // Kinetic energy decays: the last 0.1 s holds far less than the first 0.1 s.
  double early = 0, late = 0;
  for (int k = 0; k < 25; ++k) early = std::max(early, ke[k]);
  for (int k = steps - 25; k < steps; ++k) late = std::max(late, ke[k]);
  std::printf("ke early %.3e late %.3e\n", early, late);
  EXPECT_LT(late, 0.1 * early);
}

}  // namespace
}  // namespace ctcr::fluid
