// FluidModel: the fixed part of the fluid. The particle mass, the force models'
// coefficients and the sub-step's stability bounds, fixed by the parameters; the wall
// tables (a flat wall's volume fraction, its slope and cohesion; the hydrostatic wall
// pressure and the wall friction matrices) and their fit to the lattice's first layer;
// the bodies' baked SDFs.
// Wall volume: each wall is a half space at the particle's signed distance d, so its
// volume fraction psi(d) = integral of W over the solid is a 1D table.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "fluid/detail/baked_sdf.h"
#include "fluid/fluid.h"
#include "fluid/kernels.h"
#include "fluid/detail/range_checker.h"

namespace ctcr::fluid {

namespace {
constexpr int kTableSize = 1025;      // samples of the wall tables over [-h, h]
// FluidParams::wall_barrier fades out at this many wall clearances: at 2, a barrier of
// 0.03 left the settled 6 mm box of tests/fluid/test_sleep bouncing above its sleep speed.
constexpr double kBarrierReachClearances = 1.5;
// Explicit surface tension is stable only below a capillary time step (Brackbill, Kothe
// and Zemach 1992): dt <= B = sqrt(rho s^3 / (2 pi sigma)). Free blood drops (0.056 N/m,
// drop_probe, fluid/MEASUREMENTS.md) flew apart at 1.53 B (0.25 mm, R 3 mm) and 1.64 B (0.5 mm,
// R 5 mm), and held at 1.15 B and 0.82 B. 0.85 B is 0.5 ms for blood at 0.5 mm.
constexpr double kCapillaryStepFraction = 0.85;
// Explicit viscosity is stable only below a viscous time step: the Morris term's fastest
// rate is about 10 nu / s^2 (its kernel sum, 40 nu / h^2 with h = 2 s), so explicit Euler
// needs dt < 0.2 s^2 / nu. Free drops at 0.5 mm flew apart at 0.24 s^2 / nu (1 Pa s,
// 0.0625 ms) and 0.19 (0.2 Pa s, 0.25 ms): so half of it. Blood: 7.6 ms, never binding.
constexpr double kViscousStepFraction = 0.1;
// The Kirkwood-Buff coefficient makes a free drop ring as if its surface tension were this
// many times the one set: the l = 2 mode, fitted over 0.5 s with swings of 0.1-0.4 of the
// mean square radius, reads 5.0x Rayleigh's sigma within 25% for R 3-5 mm at 0.5 mm
// (drop_probe, fluid/MEASUREMENTS.md). The pair distribution at an SPH surface is not the
// uniform one the relation assumes; and the bulk's cohesion adds a spurious elasticity
// (the residual ringing's period grows as R^1.15, not R^1.5), so larger or finer drops
// read stiffer (R 6 mm: 1.5x; R 3 mm at 0.25 mm: 1.4x).
constexpr double kKirkwoodBuffExcess = 5.0;

/// The one lattice sum: f(i, j, l, r) at every node (i, j, l) s of the cubic lattice
/// within n steps on each axis, r = its distance from the origin, in i, j, l order
/// (the sums' order).
template <class F>
void ForLatticeNodes(int n, double s, F&& f) {
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int l = -n; l <= n; ++l) f(i, j, l, s * std::sqrt(double(i * i + j * j + l * l)));
}

// Akinci cohesion coefficient from the surface tension (N/m) by the Kirkwood-Buff
// relation for a pair force F(r) = gamma m^2 C(r) at number density 1/s^3:
// sigma = (pi / 8) n^2 int r^4 F(r) dr (flat surface, uniform pair distribution),
// divided by the excess a free drop measures against Rayleigh (kKirkwoodBuffExcess).
double CohesionGamma(const FluidParams& p, double h, double mass_kg) {
  if (!p.surface_tension_enabled) return 0.0;
  const double s = p.particle_spacing_m;
  double moment = 0.0;
  const int nq = 4000;
  for (int q = 0; q < nq; ++q) {
    const double r = (q + 0.5) * h / nq;
    moment += r * r * r * r * CohesionKernel(r, h) * h / nq;
  }
  const double n_density = 1.0 / (s * s * s);
  if (!(moment > 0.0)) return 0.0;
  return 8.0 * p.surface_tension_n_per_m /
         (kKirkwoodBuffExcess * std::numbers::pi * n_density * n_density * mass_kg * mass_kg * moment);
}

// The sub-step is clamped to dt_min_s last (Solver::Run): a stability bound below it
// would be overridden and the explicit terms blow up, so refuse such a liquid here.
void CheckStepBounds(const FluidParams& p, double dt_viscous_s, double dt_capillary_s) {
  const double s = p.particle_spacing_m;
  if (dt_viscous_s < p.dt_min_s) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "FluidParams: the viscous step bound %g s (%g particle_spacing_m^2 / nu, "
                  "dynamic_viscosity_pa_s = %g, rest_density_kg_per_m3 = %g, "
                  "particle_spacing_m = %g) is below dt_min_s = %g s: lower "
                  "dynamic_viscosity_pa_s or dt_min_s, or raise particle_spacing_m",
                  dt_viscous_s, kViscousStepFraction, p.dynamic_viscosity_pa_s,
                  p.rest_density_kg_per_m3, s, p.dt_min_s);
    throw std::invalid_argument(msg);
  }
  if (dt_capillary_s < p.dt_min_s) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "FluidParams: the capillary step bound %g s (surface_tension_enabled, "
                  "surface_tension_n_per_m = %g, rest_density_kg_per_m3 = %g, "
                  "particle_spacing_m = %g) is below dt_min_s = %g s: lower "
                  "surface_tension_n_per_m or dt_min_s, or raise particle_spacing_m",
                  dt_capillary_s, p.surface_tension_n_per_m, p.rest_density_kg_per_m3, s,
                  p.dt_min_s);
    throw std::invalid_argument(msg);
  }
}

// Wall tables over d in [-h, h]: psi(d) = integral of W over the half space
// beyond the plane at distance d; dpsi = -A(|d|) with A(z) the kernel
// integral over the plane at distance z; cohesion = normal component of the
// Akinci cohesion kernel integrated over the solid (the wall's pull, FluidParams::adhesion).
struct WallTables {
  double d0 = 0.0, step = 0.0;
  std::vector<double> volume, slope, cohesion;
};
WallTables MakeWallTables(double h, const CubicKernel& k) {
  WallTables out;
  out.d0 = -h;
  out.step = 2.0 * h / (kTableSize - 1);
  const int quad = 2000;
  auto plane = [&](double z, auto f) {  // 2 pi int_z^h f(r) r dr
    z = std::abs(z);
    double acc = 0.0;
    const double dr = (h - z) / quad;
    for (int q = 0; q < quad; ++q) {
      const double r = z + (q + 0.5) * dr;
      acc += f(r) * r * dr;
    }
    return 2.0 * std::numbers::pi * acc;
  };
  std::vector<double> area(kTableSize), coh_area(kTableSize);
  for (int t = 0; t < kTableSize; ++t) {
    const double d = out.d0 + t * out.step;
    area[t] = plane(d, [&](double r) { return k.W(r); });
    coh_area[t] = std::abs(d) * plane(d, [&](double r) { return CohesionKernel(r, h) / r; });
  }
  out.volume.assign(kTableSize, 0.0);
  out.slope.assign(kTableSize, 0.0);
  out.cohesion.assign(kTableSize, 0.0);
  // Integrate from d = h (psi = 0) down to d = 0 with the trapezoid rule, then mirror.
  const int mid = (kTableSize - 1) / 2;
  for (int t = kTableSize - 2; t >= mid; --t) {
    out.volume[t] = out.volume[t + 1] + 0.5 * (area[t] + area[t + 1]) * out.step;
    out.cohesion[t] = out.cohesion[t + 1] + 0.5 * (coh_area[t] + coh_area[t + 1]) * out.step;
  }
  for (int t = 0; t < mid; ++t) {
    out.volume[t] = 1.0 - out.volume[kTableSize - 1 - t];
    out.cohesion[t] = out.cohesion[mid];
  }
  for (int t = 0; t < kTableSize; ++t) out.slope[t] = -area[t];
  return out;
}

// Hydrostatic wall pressure (Adami et al. 2012): the wall carries the particle's
// pressure extrapolated with the hydrostatic gradient, p_b = p_i + rho g . (x_b - x_i).
// Its gradient part, sum_b V_b rho0 (p_b - p_i) / rho_i^2 grad W_ib, integrated over
// the solid half space below a particle at height d, is -(rho0 / rho_i) B(d) g with
// B = -int y y^T W'(r) / r dV = b_t (I - n n^T) + b_n n n^T (B = I in full space).
// Without it a wall particle feels only the pressure gradient of its half
// neighbourhood, the bulk carries the rest: measured, the hydrostatic slope in a
// 4 mm wide column read 1.10 rho g (its wall ring holds 44% of the particles).
// Wall friction (FluidParams::wall_friction) integrates the Morris viscosity term the
// same way: sum_b V_b 10 nu (v_ib . x_ib) / (r^2 + 0.01 h^2) grad W_ib over the solid is
// -10 nu F(d) v_ib with F = -int y y^T W'(r) / (r (r^2 + 0.01 h^2)) dV, split alike.
struct HydroTables {
  double step = 0.0;
  std::vector<double> hydro_t, hydro_n, friction_t, friction_n;
};
HydroTables MakeHydroTables(double h, const CubicKernel& k, int size) {
  HydroTables out;
  out.hydro_t.assign(size, 0.0);
  out.hydro_n.assign(size, 0.0);
  out.friction_t.assign(size, 0.0);
  out.friction_n.assign(size, 0.0);
  out.step = 2.0 * h / (size - 1);
  const int nq = 96;
  for (int t = 0; t < size; ++t) {
    const double d = -h + t * out.step;
    const double z0 = -h, z1 = std::min(-d, h);  // solid: z < -d, particle at 0
    if (z1 <= z0) continue;
    double bn = 0.0, bt = 0.0, fn = 0.0, ft = 0.0;
    const double dz = (z1 - z0) / nq;
    for (int a = 0; a < nq; ++a) {
      const double z = z0 + (a + 0.5) * dz;
      const double rmax = std::sqrt(std::max(h * h - z * z, 0.0));
      const double dr = rmax / nq;
      for (int b = 0; b < nq; ++b) {
        const double rho = (b + 0.5) * dr;
        const double r = std::sqrt(rho * rho + z * z);
        if (r <= 0.0 || r >= h) continue;
        const double f = -k.dW(r) / r * dz * dr;  // >= 0
        bn += 2.0 * std::numbers::pi * rho * z * z * f;
        bt += std::numbers::pi * rho * rho * rho * f;  // x^2 averaged over the angle
        const double fv = f / (r * r + 0.01 * h * h);
        fn += 2.0 * std::numbers::pi * rho * z * z * fv;
        ft += std::numbers::pi * rho * rho * rho * fv;
      }
    }
    out.hydro_n[t] = bn;
    out.hydro_t[t] = bt;
    out.friction_n[t] = fn;
    out.friction_t[t] = ft;
  }
  return out;
}

// The flat-wall fit psi_eff(d) = scale psi(d + shift) and the value-only fit's shift.
struct WallFit {
  double shift = 0.0, hydro_shift = 0.0, scale = 1.0;
};
// Lattice layer 1 beside a flat wall (at s/2) misses psi1 of its neighbourhood; fit the
// shift (and with FluidParams::wall_slope_ratio the scale) of the continuous psi to it.
// With h = 2 s the second layer (at 3s/2) sees a full neighbourhood, so one shift fits
// the first layer exactly and leaves the second at +0.1%.
WallFit FitWallVolume(const FluidParams& p, double h, const CubicKernel& k, int n,
                      double lattice_sum, const WallTables& table) {
  const double s = p.particle_spacing_m;
  double f1 = 0.0;
  ForLatticeNodes(n, s, [&](int, int, int l, double r) {
    const double w = k.W(r);
    if (l >= 0) f1 += w;
  });
  const double psi1 = 1.0 - f1 / lattice_sum;
  auto raw = [&](double d) {
    return detail::LerpTable(table.volume, (d - table.d0) / table.step, detail::TableEnds::kLastInterval);
  };
  WallFit fit;
  {
    double a = -0.5 * s, b = 0.5 * s;  // psi falls with distance: bisection
    for (int it = 0; it < 100; ++it) {
      const double mid_shift = 0.5 * (a + b);
      (raw(0.5 * s + mid_shift) > psi1 ? a : b) = mid_shift;
    }
    fit.shift = fit.hydro_shift = 0.5 * (a + b);
    fit.scale = 1.0;
  }
  if (p.wall_slope_ratio > 0.0) {
    // Also fit the slope: ratio times the first layer's missing density gradient
    // (normal component of sum_j grad W over the lattice half above it, per lattice
    // sum). Ratio 1 makes a layer-1 particle's own density stationary at its
    // place; ratio 2 also balances its pull on its neighbours, so uniform pressure
    // exerts no net force on the wall layer within the variational (symmetric) model.
    // The shift-only fit is 17% short of ratio 1: the wall ring is pressed onto the
    // clearance projection. psi / |psi'| falls with distance: bisect the shift on
    // it, then scale the value.
    double slope1 = 0.0;
    ForLatticeNodes(n, s, [&](int, int, int l, double r) {
      if (l >= 1) slope1 += -k.dW(r) * (l * s) / r;  // grad_z of W(x_i - x_j) for x_j above
    });
    slope1 *= p.wall_slope_ratio / lattice_sum;  // |d psi / d d| wanted at layer 1
    auto draw = [&](double d) { return (raw(d + 1e-3 * s) - raw(d - 1e-3 * s)) / (2e-3 * s); };
    const double target = psi1 / slope1;
    double a = -0.5 * s, b = h - 0.5 * s - 0.02 * h;
    for (int it = 0; it < 100; ++it) {
      const double mid_shift = 0.5 * (a + b);
      const double d = 0.5 * s + mid_shift;
      (raw(d) / -draw(d) > target ? a : b) = mid_shift;
    }
    fit.shift = 0.5 * (a + b);
    fit.scale = psi1 / raw(0.5 * s + fit.shift);
  }
  return fit;
}

}  // namespace

FluidModel::FluidModel(const FluidParams& params, std::vector<RigidBoundaryDesc> bodies)
    : params_(params) {
  detail::RangeChecker rc{"FluidParams"};
  FluidParams copy = params;
  copy.Serialize(rc);
  if (const std::string msg = params.Check(); !msg.empty())
    throw std::invalid_argument("FluidParams: " + msg);
  const double s = params_.particle_spacing_m;
  h_ = params_.support_radius();
  const CubicKernel k(h_);
  // Particle mass so that an undisturbed lattice sits exactly at rest density.
  double lattice_sum = 0.0;
  const int n = static_cast<int>(std::ceil(h_ / s));
  ForLatticeNodes(n, s, [&](int, int, int, double r) { lattice_sum += k.W(r); });
  mass_kg_ = params_.rest_density_kg_per_m3 / lattice_sum;
  // Reported pressure = solver pressure q rho^2: the continuum kernel's gradient
  // consistency c = 1 (-1/3 int r W'(r) dV = 1). The cubic lattice gives 1.02, but liquid
  // that has settled under gravity is not a cubic lattice: in the 4 x 4 x 8 mm column
  // (tests/fluid/test_hydrostatic) the solver pressure's slope measured 1.00-1.06 rho g
  // (force-balance c ~0.97), so the lattice value would only add 2% of error (and the
  // local -1/3 sum V x.grad W, 1.08 there, 8%). The continuum value is the consistent one.

  cohesion_gamma_ = CohesionGamma(params_, h_, mass_kg_);
  wall_gamma_ = params_.adhesion * cohesion_gamma_;
  wall_friction_rate_ = 2.0 * 10.0 * params_.kinematic_viscosity() * params_.wall_friction;  // 2: the mirrored velocity
  if (params_.kinematic_viscosity() > 0.0)
    dt_viscous_s_ = kViscousStepFraction * s * s / params_.kinematic_viscosity();
  if (cohesion_gamma_ > 0.0)
    dt_capillary_s_ = kCapillaryStepFraction *
                      std::sqrt(params_.rest_density_kg_per_m3 * s * s * s /
                                (2.0 * std::numbers::pi * params_.surface_tension_n_per_m));
  CheckStepBounds(params_, dt_viscous_s_, dt_capillary_s_);

  WallTables wall = MakeWallTables(h_, k);
  table_d0_ = wall.d0;
  table_step_ = wall.step;
  wall_volume_table_ = std::move(wall.volume);
  wall_volume_slope_ = std::move(wall.slope);
  wall_cohesion_table_ = std::move(wall.cohesion);
  HydroTables hydro = MakeHydroTables(h_, k, kHydroTableSize);
  hydro_step_ = hydro.step;
  wall_hydro_t_ = std::move(hydro.hydro_t);
  wall_hydro_n_ = std::move(hydro.hydro_n);
  wall_friction_t_ = std::move(hydro.friction_t);
  wall_friction_n_ = std::move(hydro.friction_n);
  const WallFit fit = FitWallVolume(params_, h_, k, n, lattice_sum,
                                    {table_d0_, table_step_, wall_volume_table_, {}, {}});
  wall_shift_ = fit.shift;
  hydro_shift_ = fit.hydro_shift;
  wall_scale_ = fit.scale;

  for (auto& b : bodies) {
    bodies_.push_back(std::make_unique<detail::BakedSdf>(b, s, params_.thread_count));
    bodies_.back()->BakeVolumeDistance(
        h_, wall_shift_, wall_scale_, [k](double r) { return k.W(r); },
        [this](double d) { return WallPsi(d); }, params_.thread_count);
  }
}

FluidModel::~FluidModel() = default;
FluidModel::FluidModel(FluidModel&&) noexcept = default;
FluidModel& FluidModel::operator=(FluidModel&&) noexcept = default;

double FluidModel::WallPsi(double d) const {
  return wall_scale_ * WallTable(wall_volume_table_, d + wall_shift_);
}

void FluidModel::AddWallBarrier(double d, const Eigen::Vector3d& n, double* psi,
                                Eigen::Vector3d* grad) const {
  if (!(params_.wall_barrier > 0.0)) return;  // off: nothing more per contact
  const double r = kBarrierReachClearances * params_.wall_clearance_factor * params_.particle_spacing_m;
  if (d < r) {
    const double u = (r - d) / r;
    *psi += params_.wall_barrier * u * u;
    *grad += (-2.0 * params_.wall_barrier * u / r) * n;
  }
}

double FluidModel::WallVolume(int i, const Eigen::Vector3d& p_B, Eigen::Vector3d* grad_B) const {
  const detail::BakedSdf& body = *bodies_.at(i);
  if (grad_B) grad_B->setZero();
  Eigen::Vector3d n_B;
  const double d = body.Distance(p_B, &n_B);
  if (d + wall_shift_ >= h_) return 0.0;  // as Solver::Contacts
  Eigen::Vector3d gv_B;
  const double dv = body.VolumeDistance(p_B, &gv_B);
  if (dv + wall_shift_ >= h_) return 0.0;
  Eigen::Vector3d g_B;
  double psi = WallVolumeAt(dv + wall_shift_, gv_B, &g_B);
  AddWallBarrier(d, n_B, &psi, &g_B);
  if (grad_B) *grad_B = g_B;
  return psi;
}

const std::string& FluidModel::body_name(int i) const { return bodies_.at(i)->name; }

double FluidModel::BodyDistance(int i, const Eigen::Vector3d& p_B, Eigen::Vector3d* n_B) const {
  return bodies_.at(i)->Distance(p_B, n_B);
}

}  // namespace ctcr::fluid
