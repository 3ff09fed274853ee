// Wall friction (FluidParams::wall_friction): a tall cylindrical cup that starts spinning
// about its axis. With gripping walls its liquid spins up by diffusion from the side wall;
// with free-slip walls the wall pushes only along its normal, which passes through the
// axis, so it exerts no torque. And a film running down a tilted floor, against Nusselt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "fluid/fluid.h"
#include "fluid/seeding.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

constexpr double kOmega = 10.0;      // rad/s, the cup's spin (wall 0.05 m/s)
constexpr double kRadius = 5e-3;     // m
constexpr double kDepth = 15e-3;     // m: the floor's Ekman layer spins the liquid up over
                                     // H / sqrt(nu Omega) = 0.7 s, the side wall in 0.05 s
constexpr double kViscosity = 0.05;  // Pa s
// A liquid at rest in an infinite cylinder whose wall starts turning at Omega reaches the
// mean spin L_z / I_z = Omega (1 - sum_n 8 / j_n^2 exp(-nu j_n^2 t / R^2)), j_n the zeros
// of J1 (the series of the diffusion equation's Bessel modes; sum 8 / j_n^2 = 1).
constexpr double kBesselJ1Zeros[] = {3.83171, 7.01559, 10.17347, 13.32369, 16.47063,
                                     19.61586, 22.76008, 25.90367};
// Once the diffusion length sqrt(nu t) exceeds the kernel's support (1.4 mm at 40 ms) the
// spin follows the series: measured -0.02 at 40 ms, +0.05 at 80 ms, +0.03 at 120 ms (the
// floor adds its spin). Earlier the layer is under-resolved and lags: 0.17 against 0.47
// at 8 ms, 0.45 against 0.66 at 20 ms (fluid/MEASUREMENTS.md).
constexpr double kSpinTol = 0.08;
// Free slip: the baked distance grid is not exactly axisymmetric, and its ripples grip a
// little (a spinning hemispherical bowl's liquid reached 9% of the bowl's rate after 0.3 s
// at the default grid, 4% at a grid of 0.05 mm). This cup: 3.5% at 80 ms; gripping, 99%.
constexpr double kFreeSlipFraction = 0.06;

double SeriesSpin(double nu, double t) {
  double deficit = 0.0;
  for (double j : kBesselJ1Zeros) deficit += 8.0 / (j * j) * std::exp(-nu * j * j * t / (kRadius * kRadius));
  return 1.0 - deficit;
}

// The liquid's mean angular velocity about z: L_z / I_z.
double MeanSpin(const FluidState& s) {
  double l = 0.0, i = 0.0;
  for (int64_t k = 0; k < s.size(); ++k) {
    l += s.x[k] * s.vy[k] - s.y[k] * s.vx[k];
    i += s.x[k] * s.x[k] + s.y[k] * s.y[k];
  }
  return l / i;
}

// Mean spin / Omega at each of times_s (multiples of 4 ms).
std::vector<double> SpinUp(double wall_friction, const std::vector<double>& times_s) {
  FluidParams p = BloodParams();
  p.dynamic_viscosity_pa_s = kViscosity;
  p.wall_friction = wall_friction;
  auto cup_sdf = [](const Eigen::Vector3d& q) {  // open-topped cylinder, cavity positive
    return std::min(kRadius - std::hypot(q.x(), q.y()), q.z());
  };
  const double m = 2.0 * p.support_radius();
  const RigidBoundaryDesc cup{"cup", cup_sdf, Eigen::Vector3d(-kRadius - m, -kRadius - m, -m),
                              Eigen::Vector3d(kRadius + m, kRadius + m, kDepth + m), 0.0};
  const FluidModel model(p, {cup});
  SeedRequest rq{cup_sdf, Eigen::Vector3d(-kRadius, -kRadius, 0.0), Eigen::Vector3d(kRadius, kRadius, kDepth)};
  rq.spacing_m = p.particle_spacing_m;
  FluidState s = MakeState(model, SeedLattice(rq).positions_W);
  StepInputs in;
  in.dt_s = 0.004;
  BoundaryPose pose;
  pose.w_W = Eigen::Vector3d(0, 0, kOmega);
  std::vector<double> spins;
  for (int k = 0; spins.size() < times_s.size(); ++k) {
    const double t = (k + 1) * in.dt_s;
    pose.X_W_body = Eigen::Isometry3d(Eigen::AngleAxisd(kOmega * t, Eigen::Vector3d::UnitZ()));
    in.bodies = {pose};
    const StepResult res = Step(model, s, in);
    EXPECT_EQ(res.status, FluidStatus::kOk) << res.message;
    if (std::abs(t - times_s[spins.size()]) < 1e-9) spins.push_back(MeanSpin(s) / kOmega);
  }
  return spins;
}

TEST(WallFriction, AGrippingCupSpinsItsLiquidUpAsTheSideWallDiffuses) {
  const std::vector<double> t = {0.04, 0.08, 0.12};
  const std::vector<double> spin = SpinUp(1.0, t);
  const double nu = kViscosity / BloodParams().rest_density_kg_per_m3;
  for (size_t k = 0; k < t.size(); ++k)
    EXPECT_NEAR(spin[k], SeriesSpin(nu, t[k]), kSpinTol) << "t " << t[k] << " s";
}

TEST(WallFriction, AFreeSlipCupExertsNoTorque) {
  const double spin = SpinUp(0.0, {0.08}).front();
  EXPECT_LT(std::abs(spin), kFreeSlipFraction);
}

// A film of depth H on a floor tilted by theta, 40 x 20 mm (the box's ends and sides are
// far enough that its middle is a film on an endless plane until 80 ms): a no-slip floor
// holds the mean speed at Nusselt's g sin(theta) H^2 / (3 nu) once the shear has crossed
// the film (H^2 / nu = 27 ms here).
constexpr double kFilmDepth = 3e-3;          // m: 6 lattice layers at 0.5 mm
constexpr double kFilmViscosity = 0.35;      // Pa s (100 x blood: developed in 27 ms)
constexpr double kFilmTilt = 10.0 * std::numbers::pi / 180.0;
// Mean speed / Nusselt's over the film's middle, 40-80 ms. The SPH floor's no-slip plane
// lies b inside the solid, and a slip length b makes the mean speed Nusselt's times
// 1 + 3 b / H. b = 0.21 mm (0.42 spacings) was read off a 3-layer film (1.43 at its peak,
// H 1.5 mm), not this one; for H = 3 mm it predicts 1.21, and this film measured
// 1.21 / 1.20 / 1.21. Half the friction reads 1.41, free slip 4.1-6.0 (accelerating).
constexpr double kSlipLengthM = 0.21e-3;
// The three samples' spread (0.01) and b known to +-0.02 mm (+-0.02 here): a slip length
// of 0.28 mm or of 0.14 mm fails (the bounds were 0.95-1.3, b from -0.1 to 0.3 mm).
constexpr double kFilmSpeedTol = 0.03;

TEST(WallFriction, AFilmRunsDownATiltedFloorAtNusseltsSpeed) {
  FluidParams p = BloodParams();
  p.dynamic_viscosity_pa_s = kFilmViscosity;
  p.wall_friction = 1.0;
  p.gravity_m_per_s2 = {9.81 * std::sin(kFilmTilt), 0.0, -9.81 * std::cos(kFilmTilt)};
  const Eigen::Vector3d size(0.04, 0.02, 0.01);
  testing::BoxScene sc = testing::MakeBoxScene(p, size, Eigen::Vector3d(size.x(), size.y(), kFilmDepth));
  const double u_nusselt = 9.81 * std::sin(kFilmTilt) * kFilmDepth * kFilmDepth / (3.0 * p.kinematic_viscosity());
  StepInputs in;
  in.dt_s = 0.004;
  in.bodies = {BoundaryPose{}};
  for (int k = 1; k <= 20; ++k) {  // to 80 ms
    const StepResult res = Step(*sc.model, sc.state, in);
    ASSERT_EQ(res.status, FluidStatus::kOk) << res.message;
    if (k % 5 != 0 || k < 10) continue;
    double vx = 0.0;
    int n = 0;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      if (std::abs(sc.state.x[i] - 0.5 * size.x()) < 0.005 && std::abs(sc.state.y[i] - 0.5 * size.y()) < 0.005) {
        vx += sc.state.vx[i];
        ++n;
      }
    ASSERT_GT(n, 0);
    const double ratio = vx / n / u_nusselt;
    EXPECT_NEAR(ratio, 1.0 + 3.0 * kSlipLengthM / kFilmDepth, kFilmSpeedTol)
        << "t " << k * in.dt_s << " s";
  }
}

}  // namespace
}  // namespace ctcr::fluid
