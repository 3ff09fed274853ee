// DFSPH (Bender and Koschier 2017) with analytic wall volumes from baked SDFs.
//
// One fluid sub-step:
//   1. sort particles by grid cell, build neighbour lists with kernel gradients
//      (reused by every later pass of the sub-step), wall contacts per particle;
//   2. density and the DFSPH factor; adaptive CFL dt;
//   3. divergence solve (velocity made divergence-free);
//   4. gravity, viscosity, surface tension, adhesion, sink draw;
//   5. density solve (predicted density = rest density), warm-started from the
//      last sub-step's pressure;
//   6. move, keep particles out of solids, remove at sinks, emit at sources.
// Every parallel loop is a gather over fixed chunks (see thread_pool.h).
// Wall volume: each wall is a half space at the particle's signed distance d,
// so its volume fraction psi(d) = integral of W over the solid is a 1D table.

#include "fluid/fluid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "fluid/baked_sdf.h"
#include "fluid/kernels.h"
#include "fluid/nearly_sorted.h"
#include "fluid/neighbour_runs.h"
#include "fluid/neighbour_slices.h"
#include "fluid/parallel_for.h"
#include "fluid/range_checker.h"
#include "fluid/thread_pool.h"

namespace ctcr::fluid {

namespace {
constexpr int64_t kChunk = 256;       // particles per work chunk (fixed: determinism)
constexpr int kMaxContacts = 4;       // wall contacts kept per particle
constexpr int64_t kPrefetchAhead = 4;  // particles between a wall query's prefetch and its use
constexpr int kTableSize = 1025;      // samples of the wall tables over [-h, h]
constexpr int kMinNeighboursDivergence = 15;  // free-surface particles skip the divergence solve
constexpr int kGmresRestart = 24;     // Krylov vectors kept before a restart
// FluidParams::wall_barrier fades out at this many wall clearances: at 2, a barrier of
// 0.03 left the settled 6 mm box of tests/fluid/test_sleep bouncing above its sleep speed.
constexpr double kBarrierReachClearances = 1.5;
// Trilinear interpolation of a 1-Lipschitz SDF has partial derivatives <= 1 (so gradient
// <= sqrt 3), plus 1 for the distance outside the baked box: 3 bounds both.
constexpr double kBakedLipschitz = 3.0;
constexpr double kClearSlackM = 1e-9;  // m, float rounding of the baked grid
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

}  // namespace

const char* ToString(FluidStatus s) {
  switch (s) {
    case FluidStatus::kOk: return "ok";
    case FluidStatus::kNaN: return "nan";
    case FluidStatus::kBlowup: return "blowup";
  }
  return "?";
}

// ---------------------------------------------------------------- model ----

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
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int l = -n; l <= n; ++l) lattice_sum += k.W(s * std::sqrt(double(i * i + j * j + l * l)));
  mass_kg_ = params_.rest_density_kg_per_m3 / lattice_sum;
  // Physical pressure = solver pressure (q rho^2) times the gradient consistency c of
  // the SPH pressure force in the liquid as it is. The continuum kernel has c = 1
  // exactly (-1/3 int r W'(r) dV = 1); the cubic lattice gives 1.02, but liquid that has
  // settled under gravity is not a cubic lattice: in the 4 x 4 x 8 mm column
  // (tests/fluid/test_hydrostatic) the solver pressure's slope measured 1.00-1.06 rho g
  // (force-balance c ~0.97), so the lattice value would only add 2% of error (and the
  // local -1/3 sum V x.grad W, 1.08 there, 8%). The continuum value is the consistent one.
  pressure_scale_ = 1.0;

  // Akinci cohesion coefficient from the surface tension (N/m) by the Kirkwood-Buff
  // relation for a pair force F(r) = gamma m^2 C(r) at number density 1/s^3:
  // sigma = (pi / 8) n^2 int r^4 F(r) dr (flat surface, uniform pair distribution),
  // divided by the excess a free drop measures against Rayleigh (kKirkwoodBuffExcess).
  if (params_.surface_tension_enabled) {
    double moment = 0.0;
    const int nq = 4000;
    for (int q = 0; q < nq; ++q) {
      const double r = (q + 0.5) * h_ / nq;
      moment += r * r * r * r * CohesionKernel(r, h_) * h_ / nq;
    }
    const double n_density = 1.0 / (s * s * s);
    if (moment > 0.0)
      cohesion_gamma_ = 8.0 * params_.surface_tension_n_per_m /
                        (kKirkwoodBuffExcess * std::numbers::pi * n_density * n_density * mass_kg_ * mass_kg_ * moment);
  }
  wall_gamma_ = params_.adhesion * cohesion_gamma_;
  wall_friction_rate_ = 2.0 * 10.0 * params_.kinematic_viscosity() * params_.wall_friction;  // 2: the mirrored velocity
  if (params_.kinematic_viscosity() > 0.0)
    dt_viscous_s_ = kViscousStepFraction * s * s / params_.kinematic_viscosity();
  if (cohesion_gamma_ > 0.0)
    dt_capillary_s_ = kCapillaryStepFraction *
                      std::sqrt(params_.rest_density_kg_per_m3 * s * s * s /
                                (2.0 * std::numbers::pi * params_.surface_tension_n_per_m));
  // The sub-step is clamped to dt_min_s last (Solver::Run): a stability bound below it
  // would be overridden and the explicit terms blow up, so refuse such a liquid here.
  if (dt_viscous_s_ < params_.dt_min_s) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "FluidParams: the viscous step bound %g s (%g particle_spacing_m^2 / nu, "
                  "dynamic_viscosity_pa_s = %g, rest_density_kg_per_m3 = %g, "
                  "particle_spacing_m = %g) is below dt_min_s = %g s: lower "
                  "dynamic_viscosity_pa_s or dt_min_s, or raise particle_spacing_m",
                  dt_viscous_s_, kViscousStepFraction, params_.dynamic_viscosity_pa_s,
                  params_.rest_density_kg_per_m3, s, params_.dt_min_s);
    throw std::invalid_argument(msg);
  }
  if (dt_capillary_s_ < params_.dt_min_s) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "FluidParams: the capillary step bound %g s (surface_tension_enabled, "
                  "surface_tension_n_per_m = %g, rest_density_kg_per_m3 = %g, "
                  "particle_spacing_m = %g) is below dt_min_s = %g s: lower "
                  "surface_tension_n_per_m or dt_min_s, or raise particle_spacing_m",
                  dt_capillary_s_, params_.surface_tension_n_per_m,
                  params_.rest_density_kg_per_m3, s, params_.dt_min_s);
    throw std::invalid_argument(msg);
  }

  // Wall tables over d in [-h, h]: psi(d) = integral of W over the half space
  // beyond the plane at distance d; dpsi = -A(|d|) with A(z) the kernel
  // integral over the plane at distance z; cohesion = normal component of the
  // Akinci cohesion kernel integrated over the solid (the wall's pull, FluidParams::adhesion).
  table_d0_ = -h_;
  table_step_ = 2.0 * h_ / (kTableSize - 1);
  const int quad = 2000;
  auto plane = [&](double z, auto f) {  // 2 pi int_z^h f(r) r dr
    z = std::abs(z);
    double acc = 0.0;
    const double dr = (h_ - z) / quad;
    for (int q = 0; q < quad; ++q) {
      const double r = z + (q + 0.5) * dr;
      acc += f(r) * r * dr;
    }
    return 2.0 * std::numbers::pi * acc;
  };
  std::vector<double> area(kTableSize), coh_area(kTableSize);
  for (int t = 0; t < kTableSize; ++t) {
    const double d = table_d0_ + t * table_step_;
    area[t] = plane(d, [&](double r) { return k.W(r); });
    coh_area[t] = std::abs(d) * plane(d, [&](double r) { return CohesionKernel(r, h_) / r; });
  }
  wall_volume_table_.assign(kTableSize, 0.0);
  wall_volume_slope_.assign(kTableSize, 0.0);
  wall_cohesion_table_.assign(kTableSize, 0.0);
  // Integrate from d = h (psi = 0) down to d = 0 with the trapezoid rule, then mirror.
  const int mid = (kTableSize - 1) / 2;
  for (int t = kTableSize - 2; t >= mid; --t) {
    wall_volume_table_[t] = wall_volume_table_[t + 1] + 0.5 * (area[t] + area[t + 1]) * table_step_;
    wall_cohesion_table_[t] =
        wall_cohesion_table_[t + 1] + 0.5 * (coh_area[t] + coh_area[t + 1]) * table_step_;
  }
  for (int t = 0; t < mid; ++t) {
    wall_volume_table_[t] = 1.0 - wall_volume_table_[kTableSize - 1 - t];
    wall_cohesion_table_[t] = wall_cohesion_table_[mid];
  }
  for (int t = 0; t < kTableSize; ++t) wall_volume_slope_[t] = -area[t];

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
  wall_hydro_t_.assign(kHydroTableSize, 0.0);
  wall_hydro_n_.assign(kHydroTableSize, 0.0);
  wall_friction_t_.assign(kHydroTableSize, 0.0);
  wall_friction_n_.assign(kHydroTableSize, 0.0);
  hydro_step_ = 2.0 * h_ / (kHydroTableSize - 1);
  {
    const int nq = 96;
    for (int t = 0; t < kHydroTableSize; ++t) {
      const double d = -h_ + t * hydro_step_;
      const double z0 = -h_, z1 = std::min(-d, h_);  // solid: z < -d, particle at 0
      if (z1 <= z0) continue;
      double bn = 0.0, bt = 0.0, fn = 0.0, ft = 0.0;
      const double dz = (z1 - z0) / nq;
      for (int a = 0; a < nq; ++a) {
        const double z = z0 + (a + 0.5) * dz;
        const double rmax = std::sqrt(std::max(h_ * h_ - z * z, 0.0));
        const double dr = rmax / nq;
        for (int b = 0; b < nq; ++b) {
          const double rho = (b + 0.5) * dr;
          const double r = std::sqrt(rho * rho + z * z);
          if (r <= 0.0 || r >= h_) continue;
          const double f = -k.dW(r) / r * dz * dr;  // >= 0
          bn += 2.0 * std::numbers::pi * rho * z * z * f;
          bt += std::numbers::pi * rho * rho * rho * f;  // x^2 averaged over the angle
          const double fv = f / (r * r + 0.01 * h_ * h_);
          fn += 2.0 * std::numbers::pi * rho * z * z * fv;
          ft += std::numbers::pi * rho * rho * rho * fv;
        }
      }
      wall_hydro_n_[t] = bn;
      wall_hydro_t_[t] = bt;
      wall_friction_n_[t] = fn;
      wall_friction_t_[t] = ft;
    }
  }

  // Lattice layers 1 and 2 beside a flat wall (at s/2 and 3s/2) miss psi1 and psi2
  // of their neighbourhood; fit shift and scale of the continuous psi to them.
  double f1 = 0.0, f2 = 0.0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int l = -n; l <= n; ++l) {
        const double w = k.W(s * std::sqrt(double(i * i + j * j + l * l)));
        if (l >= 0) f1 += w;
        if (l >= -1) f2 += w;
      }
  const double psi1 = 1.0 - f1 / lattice_sum, psi2 = 1.0 - f2 / lattice_sum;
  auto raw = [&](double d) {
    double u = (d - table_d0_) / table_step_;
    u = std::clamp(u, 0.0, double(kTableSize - 1) - 1e-9);
    const int t = static_cast<int>(u);
    const double fr = u - t;
    return (1 - fr) * wall_volume_table_[t] + fr * wall_volume_table_[t + 1];
  };
  // With h = 2 s the second layer sees a full neighbourhood (psi2 = 0), so one
  // shift fits the first layer exactly and leaves the second at +0.1%.
  (void)psi2;
  {
    double a = -0.5 * s, b = 0.5 * s;  // psi falls with distance: bisection
    for (int it = 0; it < 100; ++it) {
      const double mid_shift = 0.5 * (a + b);
      (raw(0.5 * s + mid_shift) > psi1 ? a : b) = mid_shift;
    }
    wall_shift_ = hydro_shift_ = 0.5 * (a + b);
    wall_scale_ = 1.0;
  }
  if (params_.wall_slope_ratio > 0.0) {
    // Also fit the slope: ratio times the first layer's missing density gradient
    // (normal component of sum_j grad W over the lattice half above it, per lattice
    // sum). Ratio 1 makes a layer-1 particle's own density stationary at its
    // place; ratio 2 also balances its pull on its neighbours, so uniform pressure
    // exerts no net force on the wall layer within the variational (symmetric) model.
    // The shift-only fit is 17% short of ratio 1: the wall ring is pressed onto the
    // clearance projection. psi / |psi'| falls with distance: bisect the shift on
    // it, then scale the value.
    double slope1 = 0.0;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        for (int l = 1; l <= n; ++l) {
          const double r = s * std::sqrt(double(i * i + j * j + l * l));
          slope1 += -k.dW(r) * (l * s) / r;  // grad_z of W(x_i - x_j) for x_j above
        }
    slope1 *= params_.wall_slope_ratio / lattice_sum;  // |d psi / d d| wanted at layer 1
    auto draw = [&](double d) { return (raw(d + 1e-3 * s) - raw(d - 1e-3 * s)) / (2e-3 * s); };
    const double target = psi1 / slope1;
    double a = -0.5 * s, b = h_ - 0.5 * s - 0.02 * h_;
    for (int it = 0; it < 100; ++it) {
      const double mid_shift = 0.5 * (a + b);
      const double d = 0.5 * s + mid_shift;
      (raw(d) / -draw(d) > target ? a : b) = mid_shift;
    }
    wall_shift_ = 0.5 * (a + b);
    wall_scale_ = psi1 / raw(0.5 * s + wall_shift_);
  }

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

double FluidModel::WallTable(const std::vector<double>& t, double ds) const {
  const double u = (ds - table_d0_) / table_step_;
  if (u <= 0.0) return t.front();
  if (u >= kTableSize - 1) return t.back();
  const int i = static_cast<int>(u);
  const double f = u - i;
  return (1 - f) * t[i] + f * t[i + 1];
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

double FluidModel::HydroTable(const std::vector<double>& table, double ds) const {
  double u = (ds + h_) / hydro_step_;
  u = std::clamp(u, 0.0, double(kHydroTableSize - 1) - 1e-9);
  const int i = static_cast<int>(u);
  const double f = u - i;
  return (1 - f) * table[i] + f * table[i + 1];
}

const std::string& FluidModel::body_name(int i) const { return bodies_.at(i)->name; }

double FluidModel::BodyDistance(int i, const Eigen::Vector3d& p_B, Eigen::Vector3d* n_B) const {
  return bodies_.at(i)->Distance(p_B, n_B);
}

// ------------------------------------------------------------ workspace ----

namespace detail {

struct Contact {
  Eigen::Vector3d grad_psi;  // 1/m, gradient of the wall volume fraction (into the wall)
  Eigen::Vector3d v_b;       // m/s, wall velocity at the particle
  Eigen::Vector3d n;         // unit normal, out of the solid
  double cohesion;           // cohesion kernel integrated over the solid, normal part (only with adhesion)
  double hydro_t, hydro_n;   // hydrostatic wall pressure matrix (FluidModel::wall_hydro_*)
  double friction_t, friction_n;  // 1/m^2, wall viscosity matrix (only with wall friction)
  double psi;                // wall volume fraction
  int id;                    // body index, or body_count() + capsule index
};

// A wall contact's terms of the velocity divergence, for the solver's sweeps: the
// contacts of a slice one after the other (Workspace::wall_first), so a sweep reads
// them in one loop. Read in place, the contacts' slots (kMaxContacts per particle,
// 112 bytes each) and their per-row loop were a tenth of each solver sweep (perf).
struct WallTerm {
  Eigen::Vector3d grad_psi;  // Contact::grad_psi
  Eigen::Vector3d v_b;       // Contact::v_b
  int64_t i;                 // particle
  int lane;                  // its lane in the slice
  int id;                    // Contact::id
};

struct Workspace {
  std::unique_ptr<ThreadPool> pool;
  int threads = 0;
  // Sorting.
  std::vector<std::pair<uint64_t, int64_t>> keyed;
  std::vector<uint64_t> cell_key;
  std::vector<int64_t> cell_start;
  std::vector<double> tmp;
  // Neighbours (neighbour_slices.h), per-chunk build buffers.
  NeighbourSlices nb;
  std::vector<std::vector<int32_t>> chunk_cand;  // the chunk's rows, one after the other
  std::vector<std::vector<double>> chunk_pair;
  std::vector<std::vector<int32_t>> chunk_slot;  // one slice's slot indices
  std::vector<std::vector<int64_t>> chunk_off;   // each row's first in chunk_cand (pass 1)
  // Per particle.
  std::vector<double> rho, cfac, inv_diag, q, dq, qdiv, err, nx, ny, nz, ax, ay, az;
  std::vector<double> r, z, pv, Ap;  // PCG vectors
  std::vector<std::vector<double>> krylov;  // GMRES basis (unsymmetric wall pressure)
  std::vector<char> active;          // PCG active set
  std::vector<int32_t> n_contacts;
  std::vector<double> body_dist;  // m, least baked distance to a body at the sub-step start
  // m, lower bound of body_dist at the next sub-step start (Integrate), per particle;
  // empty when unknown. Contacts skips the queries it rules out of wall reach.
  std::vector<double> body_lb;
  std::vector<BodyLoad> load_partial;  // per chunk and body (AddLoads)
  std::vector<Contact> contacts;
  std::vector<WallTerm> wall;         // the contacts, slice by slice, in lane and contact order
  std::vector<WallTerm> wall_by_particle;  // the same, each chunk's in particle order (AddLoads)
  std::vector<int64_t> wall_first;    // per slice, then one past the last: first in wall
  std::vector<double> partial;  // per-chunk reduction slots
};

/// The state's workspace, made on first use, with a pool of `threads` workers (remade
/// when the count changes): shared by the solver and detail::ParallelFor.
static Workspace& WorkspaceWithPool(FluidState& s, int threads) {
  if (!s.work.ptr) s.work.ptr = std::make_unique<Workspace>();
  Workspace& w = *s.work.ptr;
  if (!w.pool || w.threads != threads) {
    w.pool = std::make_unique<ThreadPool>(threads);
    w.threads = threads;
  }
  return w;
}

WorkspaceHandle::WorkspaceHandle() = default;
WorkspaceHandle::~WorkspaceHandle() = default;
WorkspaceHandle::WorkspaceHandle(const WorkspaceHandle&) {}
WorkspaceHandle& WorkspaceHandle::operator=(const WorkspaceHandle&) {
  ptr.reset();
  return *this;
}
WorkspaceHandle::WorkspaceHandle(WorkspaceHandle&&) noexcept = default;
WorkspaceHandle& WorkspaceHandle::operator=(WorkspaceHandle&&) noexcept = default;

}  // namespace detail

FluidState MakeState(const FluidModel& model, const std::vector<Eigen::Vector3d>& p_W) {
  FluidState s;
  const size_t n = p_W.size();
  s.x.resize(n); s.y.resize(n); s.z.resize(n);
  s.vx.assign(n, 0.0); s.vy.assign(n, 0.0); s.vz.assign(n, 0.0);
  s.pressure_pa.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    s.x[i] = p_W[i].x(); s.y[i] = p_W[i].y(); s.z[i] = p_W[i].z();
  }
  s.initial_count = static_cast<int64_t>(n);
  return s;
}

double VolumeM3(const FluidModel& model, const FluidState& state) {
  return double(state.size()) * model.particle_volume_m3();
}

// --------------------------------------------------------------- solver ----

namespace {

using detail::Contact;
using detail::GatherLanes;
using detail::kLanes;
using detail::LaneD;
using detail::LoadLanes;
using detail::NearlySortedSort;
using detail::NeighbourSlices;
using detail::QuadD;
using detail::RunNeighbours;
using detail::SlotIndices;
using detail::SortedLanes;
using detail::WallTerm;
using detail::Workspace;

struct Poses {
  std::vector<Eigen::Isometry3d> X_W_body;
  std::vector<Eigen::Isometry3d> X_body_W;
  std::vector<Eigen::Vector3d> v_W, w_W;
  std::vector<Capsule> capsules;
};

/// Boxes around the capsules, each grown by a reach plus kClearSlackM: a point outside
/// a capsule's box is farther than the reach from its surface, so a query whose effect
/// needs a distance under the reach can be skipped with identical results. Most
/// particles are far from the tube, and its capsules were queried for every one.
class CapsuleCull {
 public:
  CapsuleCull(const std::vector<Capsule>& caps, double reach) {
    boxes_.reserve(caps.size());
    for (const Capsule& c : caps) {
      const double grow = c.radius_m + std::max(reach, 0.0) + kClearSlackM;
      Eigen::AlignedBox3d box(c.a_W.cwiseMin(c.b_W), c.a_W.cwiseMax(c.b_W));
      box.min().array() -= grow;
      box.max().array() += grow;
      boxes_.push_back(box);
      all_.extend(box);
    }
  }
  bool AnyNear(const Eigen::Vector3d& p) const { return all_.contains(p); }
  bool Near(size_t k, const Eigen::Vector3d& p) const { return boxes_[k].contains(p); }

 private:
  std::vector<Eigen::AlignedBox3d> boxes_;
  Eigen::AlignedBox3d all_;  // empty when there are no capsules
};

// Cubic spline W and (dW/dr)/r times the offset, for m neighbour offsets. Its own
// function with restrict arguments: inlined into the neighbour build, GCC took the
// buffers as possibly aliased and left the loop scalar; here it is vectorised.
struct PairKernelConstants {
  double inv_h, kw, l_h, l_h2;
};
// m: a multiple of kLanes / 2 (the slots of whole slices). Written in lane vectors:
// as a scalar loop GCC did not vectorise it (it may not run the piece the branch on q
// skips, since an operation there could trap) and the branch was unpredictable. Each
// lane forms the scalar loop's operations, so the values are the same.
void PairKernels(int64_t m, const double* __restrict cdx, const double* __restrict cdy,
                 const double* __restrict cdz, const PairKernelConstants& c,
                 double* __restrict out_w, double* __restrict out_gx,
                 double* __restrict out_gy, double* __restrict out_gz) {
  constexpr int kQuad = kLanes / 2;
  const double inv_h = c.inv_h, kw = c.kw, l_h = c.l_h, l_h2 = c.l_h2;
  const QuadD one = QuadD{} + 1.0;
  auto load = [](const double* p) {
    QuadD v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  auto store = [](double* p, const QuadD& v) { std::memcpy(p, &v, sizeof v); };
  for (int64_t t = 0; t < m; t += kQuad) {
    const QuadD dx = load(cdx + t), dy = load(cdy + t), dz = load(cdz + t);
    const QuadD r2 = dx * dx + dy * dy + dz * dz;
    QuadD rr;
    for (int l = 0; l < kQuad; ++l) rr[l] = std::sqrt(r2[l]);
    const QuadD q = rr * inv_h;
    const QuadD a = 1.0 - q;
    const auto inner = q <= 0.5;
    // Cubic spline: dW/dr / r and W, inner (q <= 1/2) and outer pieces.
    const QuadD f = inner ? l_h2 * (3.0 * q - 2.0) : -l_h * a * a / (rr > 0.0 ? rr : one);
    store(out_w + t, inner ? kw * (6.0 * q * q * (q - 1.0) + 1.0) : 2.0 * kw * a * a * a);
    store(out_gx + t, f * dx);
    store(out_gy + t, f * dy);
    store(out_gz + t, f * dz);
  }
}

// The first position p >= from with keys[p] >= key (keys ascending; keys.size() if
// none). From one cell to the next, a bound of the neighbour runs moves a cell or
// two, so a short forward scan finds it; binary searches from scratch, with their
// unpredictable branches, were a fifth of the neighbour search.
int64_t AdvanceToKey(const std::vector<uint64_t>& keys, int64_t from, uint64_t key) {
  const int64_t size = static_cast<int64_t>(keys.size());
  for (int step = 0; step < 4; ++step, ++from)
    if (from == size || keys[from] >= key) return from;
  return std::lower_bound(keys.begin() + from, keys.end(), key) - keys.begin();
}

// Appends a whole particle (no pressure yet, no density: it was not there at the
// sub-step's start) to every per-particle column.
void AppendParticle(FluidState& s, const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W) {
  s.x.push_back(p_W.x()); s.y.push_back(p_W.y()); s.z.push_back(p_W.z());
  s.vx.push_back(v_W.x()); s.vy.push_back(v_W.y()); s.vz.push_back(v_W.z());
  s.pressure_pa.push_back(0.0);
  if (!s.mass_fraction.empty()) s.mass_fraction.push_back(1.0);
  if (!s.density_kg_per_m3.empty())
    s.density_kg_per_m3.push_back(std::numeric_limits<double>::quiet_NaN());
}

// Keeps, in order, the rows of every column that `remove` does not flag.
void KeepUnflagged(const std::vector<std::vector<double>*>& cols, const std::vector<char>& remove) {
  int64_t o = 0;
  for (int64_t i = 0; i < int64_t(remove.size()); ++i) {
    if (remove[i]) continue;
    for (auto* a : cols) (*a)[o] = (*a)[i];
    ++o;
  }
  for (auto* a : cols) a->resize(o);
}

Eigen::Isometry3d Interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1 - t) * a.translation() + t * b.translation();
  const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
  X.linear() = qa.slerp(t, qb).toRotationMatrix();
  return X;
}

// The end of a world step, stepped or held still: its count, and the poses the next
// one starts from (sub-steps interpolate from them).
void EndWorldStep(int body_count, FluidState& s, const StepInputs& in) {
  ++s.step_count;
  s.prev_bodies = in.bodies.empty() ? std::vector<BoundaryPose>(body_count) : in.bodies;
  s.prev_capsules = in.capsules;
  s.has_prev = true;
}

}  // namespace

// In detail, not in the anonymous namespace: FluidModel befriends it by name.
namespace detail {

class Solver {
 public:
  Solver(const FluidModel& m, FluidState& s, const StepInputs& in)
      : m_(m), p_(m.params()), s_(s), in_(in), k_(m.h_) {
    w_ = &detail::WorkspaceWithPool(s_, p_.thread_count);
    rho0_ = p_.rest_density_kg_per_m3;
    wall_c_ = p_.wall_pressure_factor;
    mass_ = m.mass_kg_;
    h_ = m.h_;
    g_ = in.gravity_scale *
         Eigen::Vector3d(p_.gravity_m_per_s2[0], p_.gravity_m_per_s2[1], p_.gravity_m_per_s2[2]);
  }

  StepResult Run();

 private:
  int64_t N() const { return s_.size(); }
  // A particle a sink's capture is fading out (FluidParams::sink_fade_substeps).
  bool Leaving(int64_t i) const { return !s_.mass_fraction.empty() && s_.mass_fraction[i] < 1.0; }
  int64_t Chunks() const { return (N() + kChunk - 1) / kChunk; }
  template <class F>
  void For(F&& f) {  // f(i0, i1, chunk)
    const int64_t n = N();
    const auto chunk = [&](int64_t c) {
      const int64_t i0 = c * kChunk, i1 = std::min(n, i0 + kChunk);
      f(i0, i1, c);
    };
    if (n < p_.min_particles_for_threads) {
      for (int64_t c = 0; c < Chunks(); ++c) chunk(c);  // the same chunks: the same results
    } else {
      w_->pool->Run(Chunks(), chunk);
    }
  }
  // The slices of the work chunk [i0, i1): f(slice, rows), rows = its real lanes.
  template <class F>
  static void ForSlices(int64_t i0, int64_t i1, F&& f) {
    for (int64_t r0 = i0; r0 < i1; r0 += kLanes)
      f(r0 / kLanes, static_cast<int>(std::min<int64_t>(kLanes, i1 - r0)));
  }
  double SumPartials(int64_t chunks) const {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc += w_->partial[c];
    return acc;
  }
  double MaxPartials(int64_t chunks) const {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc = std::max(acc, w_->partial[c]);
    return acc;
  }
  double Table(const std::vector<double>& t, double d) const { return m_.WallTable(t, d); }

  void SetPoses(double frac, Poses* out);
  void SortAndNeighbours();
  void Contacts(const Poses& poses);
  void DensityAndFactor();
  double MaxSpeed(bool* finite);
  double FarthestParticleM(int b) const;  // m, from body b's origin at the sub-step start
  // One pressure solve's outcome: its iterations, and whether it ended within its tolerance.
  struct SolveResult {
    int iterations = 0;
    bool converged = true;
  };
  SolveResult PressureSolve(bool divergence, double dt);
  void NonPressure(double dt, const Poses& poses);
  void SinkDraw();
  int64_t Integrate(double dt, const Poses& end, double step_dt);  // returns the projected count
  int64_t SinkRemove(double dt);
  int64_t Emit(double dt);
  int64_t Spill();
  void AddLoads(const std::vector<double>& qv, double dt, double scale);
  void AddImpulse(int id, const Eigen::Vector3d& J, const Eigen::Vector3d& p_W);

  const FluidModel& m_;
  const FluidParams& p_;
  FluidState& s_;
  const StepInputs& in_;
  CubicKernel k_;
  Workspace* w_ = nullptr;
  double rho0_ = 0, mass_ = 0, h_ = 0;
  double wall_c_ = 1.0;  // wall pressure factor (FluidParams::wall_pressure_factor)

  Eigen::Vector3d g_;
  Poses start_, end_;
  std::vector<BodyLoad> impulses_;  // N s, per body then one for all capsules
  double mean_err_ = 0.0, max_err_ = 0.0;
};

void Solver::SetPoses(double frac, Poses* out) {
  const int nb = m_.body_count();
  out->X_W_body.resize(nb);
  out->X_body_W.resize(nb);
  out->v_W.resize(nb);
  out->w_W.resize(nb);
  for (int b = 0; b < nb; ++b) {
    const BoundaryPose cur = in_.bodies.empty() ? BoundaryPose{} : in_.bodies[b];
    const BoundaryPose prev = s_.has_prev && b < int(s_.prev_bodies.size()) ? s_.prev_bodies[b] : cur;
    out->X_W_body[b] = Interpolate(prev.X_W_body, cur.X_W_body, frac);
    out->X_body_W[b] = out->X_W_body[b].inverse();
    out->v_W[b] = (1 - frac) * prev.v_W + frac * cur.v_W;
    out->w_W[b] = (1 - frac) * prev.w_W + frac * cur.w_W;
  }
  out->capsules = in_.capsules;
  if (s_.has_prev && s_.prev_capsules.size() == in_.capsules.size()) {
    for (size_t c = 0; c < in_.capsules.size(); ++c) {
      const Capsule& a = s_.prev_capsules[c];
      Capsule& o = out->capsules[c];
      o.a_W = (1 - frac) * a.a_W + frac * o.a_W;
      o.b_W = (1 - frac) * a.b_W + frac * o.b_W;
    }
  }
}

void Solver::SortAndNeighbours() {
  Workspace& w = *w_;
  const int64_t n = N();
  if (n == 0) {
    w.nb.first_slot.assign(1, 0);
    w.nb.count.clear();
    return;
  }
  // Cell keys relative to the particles' bounding box (a minimum: any order gives it).
  const int64_t chunks = Chunks();
  w.partial.resize(3 * chunks);
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double lx = s_.x[i0], ly = s_.y[i0], lz = s_.z[i0];
    for (int64_t i = i0 + 1; i < i1; ++i) {
      lx = std::min(lx, s_.x[i]); ly = std::min(ly, s_.y[i]); lz = std::min(lz, s_.z[i]);
    }
    w.partial[3 * c] = lx; w.partial[3 * c + 1] = ly; w.partial[3 * c + 2] = lz;
  });
  Eigen::Vector3d lo(w.partial[0], w.partial[1], w.partial[2]);
  for (int64_t c = 1; c < chunks; ++c)
    lo = lo.cwiseMin(Eigen::Vector3d(w.partial[3 * c], w.partial[3 * c + 1], w.partial[3 * c + 2]));
  const double inv = 1.0 / h_;
  constexpr uint64_t kMask = (1u << 21) - 1;
  auto cell = [&](double v, double l) {
    const double c = std::floor((v - l) * inv);
    return static_cast<uint64_t>(std::clamp(c, 0.0, double(kMask - 1)) + 1.0);  // keep 0 free
  };
  w.keyed.resize(n);
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      const uint64_t key = (cell(s_.x[i], lo.x()) << 42) | (cell(s_.y[i], lo.y()) << 21) |
                           cell(s_.z[i], lo.z());
      w.keyed[i] = {key, i};
    }
  });
  // Nearly sorted from the last sub-step; the (key, index) pairs are unique, so
  // any sort gives the same order.
  if (!std::is_sorted(w.keyed.begin(), w.keyed.end())) {
    NearlySortedSort(w.keyed);
    auto permute = [&](std::vector<double>& a) {
      w.tmp.resize(n);
      For([&](int64_t i0, int64_t i1, int64_t) {
        for (int64_t i = i0; i < i1; ++i) w.tmp[i] = a[w.keyed[i].second];
      });
      a.swap(w.tmp);
    };
    permute(s_.x); permute(s_.y); permute(s_.z);
    permute(s_.vx); permute(s_.vy); permute(s_.vz);
    permute(s_.pressure_pa);
    if (!s_.mass_fraction.empty()) permute(s_.mass_fraction);
    if (int64_t(w.body_lb.size()) == n) permute(w.body_lb);
  }
  w.cell_key.clear();
  w.cell_start.clear();
  for (int64_t i = 0; i < n; ++i)
    if (i == 0 || w.keyed[i].first != w.keyed[i - 1].first) {
      w.cell_key.push_back(w.keyed[i].first);
      w.cell_start.push_back(i);
    }
  w.cell_start.push_back(n);

  w.chunk_cand.resize(chunks);
  w.chunk_pair.resize(chunks);
  w.chunk_slot.resize(chunks);
  w.chunk_off.resize(chunks);
  w.nb.count.resize(n);
  w.nb.first_slot.resize((n + kLanes - 1) / kLanes + 1);
  w.nb.lane.resize(size_t(kLanes) * ((n + kLanes - 1) / kLanes));
  w.nb.slot_of.resize(n);
  const PairKernelConstants kern{1.0 / h_, k_.k, k_.l / h_, k_.l / (h_ * h_)};
  const double h2 = h_ * h_;
  static_assert(kChunk % kLanes == 0, "chunks hold whole slices");
  For([&](int64_t i0, int64_t i1, int64_t c) {
    // Pass 1: each row's neighbours (in cand, at off), the lanes, and each slice's
    // slot count.
    auto& cand = w.chunk_cand[c];
    uint64_t last_key = ~0ull;
    int64_t ranges[9][2];
    int64_t bound[9][2] = {};  // positions in cell_key of each run's first and end cell
    auto& off = w.chunk_off[c];
    off.resize(i1 - i0 + 1);
    // Each row: the exact test over the 9 cell runs (contiguous: vectorised), then a
    // branch-free compaction of the neighbours' indices, rows one after the other.
    int64_t m = 0;
    for (int64_t i = i0; i < i1; ++i) {
      const uint64_t key = w.keyed[i].first;
      if (key != last_key) {
        last_key = key;
        const uint64_t cx = key >> 42, cy = (key >> 21) & kMask, cz = key & kMask;
        int r = 0;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy, ++r) {
            const uint64_t base = ((cx + dx) << 42) | ((cy + dy) << 21);
            // Keys rise along the chunk, so each bound only moves forward.
            bound[r][0] = AdvanceToKey(w.cell_key, bound[r][0], base | (cz - 1));
            bound[r][1] = AdvanceToKey(w.cell_key, std::max(bound[r][0], bound[r][1]),
                                       (base | (cz + 1)) + 1);
            ranges[r][0] = w.cell_start[bound[r][0]];
            ranges[r][1] = w.cell_start[bound[r][1]];
          }
      }
      const double xi = s_.x[i], yi = s_.y[i], zi = s_.z[i];
      off[i - i0] = m;
      for (int r = 0; r < 9; ++r) {
        const int64_t j0 = ranges[r][0], len = ranges[r][1] - j0;
        if (int64_t(cand.size()) < m + len + 8) cand.resize(2 * (m + len + 8));
        m += RunNeighbours(len, xi, yi, zi, &s_.x[j0], &s_.y[j0], &s_.z[j0], h2,
                           static_cast<int32_t>(j0), i - j0, cand.data() + m);
      }
      w.nb.count[i] = static_cast<int32_t>(m - off[i - i0]);
    }
    off[i1 - i0] = m;
    // The lanes, longest rows first; a slice's first lane is its longest.
    SortedLanes(w.nb.count.data(), i0, i1, &w.nb.lane[i0]);
    ForSlices(i0, i1, [&](int64_t sl, int) {
      w.nb.first_slot[sl] = int64_t(kLanes) * w.nb.count[w.nb.lanes(sl)[0]];  // its slot count, for now
    });
  });
  // Slot counts -> first slots.
  const int64_t slices = (n + kLanes - 1) / kLanes;
  int64_t total = 0;
  for (int64_t sl = 0; sl < slices; ++sl) {
    const int64_t slots = w.nb.first_slot[sl];
    w.nb.first_slot[sl] = total;
    total += slots;
  }
  w.nb.first_slot[slices] = total;
  w.nb.nbr.resize(total);
  w.nb.grad.resize(3 * total);
  w.nb.w.resize(total);
  // Pass 2: slot order, then weight and gradient of every slot, straight into
  // place. A padding slot's offset is zero, so its gradient is too (+-0); its
  // weight (W(0)) is zeroed.
  For([&](int64_t i0, int64_t i1, int64_t c) {
    const std::vector<int32_t>& cand = w.chunk_cand[c];
    auto& pair_buf = w.chunk_pair[c];
    auto& slot = w.chunk_slot[c];
    const std::vector<int64_t>& off = w.chunk_off[c];
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      const int32_t* lanes = w.nb.lanes(sl);
      int32_t count[kLanes] = {};
      int64_t row_off[kLanes] = {};
      for (int r = 0; r < rows; ++r) {
        count[r] = w.nb.count[lanes[r]];
        row_off[r] = off[lanes[r] - i0];
        w.nb.slot_of[lanes[r]] = w.nb.first_slot[sl] + r;
      }
      const int32_t width = SlotIndices(cand.data(), row_off, count, rows, lanes, slot);
      // A slice whose particles have no neighbours has no slots: nothing to write, and
      // its first slot may be one past the end of empty lists (UBSan: a null memcpy).
      if (width == 0) return;
      const int64_t S = int64_t(kLanes) * width;
      if (int64_t(pair_buf.size()) < 7 * S) pair_buf.resize(7 * S);
      double* __restrict out_w = pair_buf.data();
      double* __restrict out_gx = out_w + S;
      double* __restrict out_gy = out_gx + S;
      double* __restrict out_gz = out_gy + S;
      double* __restrict cdx = out_gz + S;
      double* __restrict cdy = cdx + S;
      double* __restrict cdz = cdy + S;
      const int32_t* __restrict sj = slot.data();
      double xl[kLanes], yl[kLanes], zl[kLanes];
      for (int r = 0; r < kLanes; ++r) {
        const int64_t i = lanes[r];
        xl[r] = s_.x[i]; yl[r] = s_.y[i]; zl[r] = s_.z[i];
      }
      const double* __restrict px = s_.x.data();
      const double* __restrict py = s_.y.data();
      const double* __restrict pz = s_.z.data();
      for (int64_t k = 0; k < width; ++k)  // gather
#pragma omp simd
        for (int r = 0; r < kLanes; ++r) {
          const int64_t t = k * kLanes + r, j = sj[t];
          cdx[t] = xl[r] - px[j];
          cdy[t] = yl[r] - py[j];
          cdz[t] = zl[r] - pz[j];
        }
      PairKernels(S, cdx, cdy, cdz, kern, out_w, out_gx, out_gy, out_gz);
      if (!s_.mass_fraction.empty()) {  // a leaving neighbour j weighs m_j = m f_j
        const double* __restrict f = s_.mass_fraction.data();
        for (int64_t t = 0; t < S; ++t) {
          const double fj = f[sj[t]];
          out_w[t] *= fj; out_gx[t] *= fj; out_gy[t] *= fj; out_gz[t] *= fj;
        }
      }
      // Indices, weights, float gradients x[8] y[8] z[8] per slice row.
      const int64_t base = w.nb.first_slot[sl];
      std::memcpy(&w.nb.nbr[base], sj, S * sizeof(int32_t));
      double* __restrict o_w = &w.nb.w[base];
      float* __restrict o_g = &w.nb.grad[3 * base];
      for (int64_t k = 0; k < width; ++k) {
#pragma omp simd
        for (int r = 0; r < kLanes; ++r)
          o_w[k * kLanes + r] = k < count[r] ? out_w[k * kLanes + r] : 0.0;
#pragma omp simd
        for (int r = 0; r < kLanes; ++r) {
          o_g[3 * kLanes * k + r] = static_cast<float>(out_gx[k * kLanes + r]);
          o_g[3 * kLanes * k + kLanes + r] = static_cast<float>(out_gy[k * kLanes + r]);
          o_g[3 * kLanes * k + 2 * kLanes + r] = static_cast<float>(out_gz[k * kLanes + r]);
        }
      }
    });
  });
}

void Solver::Contacts(const Poses& poses) {
  Workspace& w = *w_;
  const int64_t n = N();
  w.n_contacts.assign(n, 0);
  w.contacts.resize(n * kMaxContacts);
  w.body_dist.resize(n);
  const int nb = m_.body_count();
  const bool have_lb = int64_t(w.body_lb.size()) == n;
  // A capsule adds a contact only for d + wall_shift < h.
  const CapsuleCull cull(poses.capsules, h_ - m_.wall_shift_);
  // Out of every body's reach by its carried bound: no body query.
  auto far = [&](int64_t i) { return have_lb && w.body_lb[i] + m_.wall_shift_ >= h_; };
  const bool cohesion = m_.wall_gamma_ > 0.0, friction = m_.wall_friction_rate_ > 0.0;
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      // The grid nodes of a particle kPrefetchAhead on, loading while this one runs.
      const int64_t ia = i + kPrefetchAhead;
      if (ia < i1 && !far(ia))
        for (int b = 0; b < nb; ++b)
          m_.bodies_[b]->Prefetch(poses.X_body_W[b] * Eigen::Vector3d(s_.x[ia], s_.y[ia], s_.z[ia]));
      const Eigen::Vector3d p(s_.x[i], s_.y[i], s_.z[i]);
      int nc = 0;
      double dmin = std::numeric_limits<double>::infinity();
      const bool far_i = far(i);
      if (far_i) dmin = w.body_lb[i];  // keep the bound
      // d: distance (wall cohesion, normal); dv, gv_W: volume distance and its gradient.
      auto add = [&](double d, const Eigen::Vector3d& n_W, const Eigen::Vector3d& v_b, int id,
                     double dv, const Eigen::Vector3d& gv_W) {
        if (std::min(d, dv) + m_.wall_shift_ >= h_ || nc >= kMaxContacts) return;
        Contact& c = w.contacts[i * kMaxContacts + nc++];
        const double ds = dv + m_.wall_shift_;
        c.psi = m_.WallVolumeAt(ds, gv_W, &c.grad_psi);
        c.v_b = v_b;
        c.n = n_W;
        if (cohesion) c.cohesion = Table(m_.wall_cohesion_table_, d);
        m_.AddWallBarrier(d, n_W, &c.psi, &c.grad_psi);
        // No nearer than the first lattice layer: a particle the clearance holds closer
        // still misses only that layer's share of its neighbourhood. With the raw
        // distance the wall ring was over-supported (hydrostatic slope 0.95 rho g and a
        // wall-driven circulation with 100x the settled kinetic energy).
        // At the shift-only fit's distance: B is the geometric half-space integral.
        const double dh = dv + m_.hydro_shift_;
        const double dl = std::max(dh, 0.5 * p_.particle_spacing_m + m_.hydro_shift_);
        c.hydro_t = m_.HydroTable(m_.wall_hydro_t_, dl);
        c.hydro_n = m_.HydroTable(m_.wall_hydro_n_, dl);
        if (friction) {  // the default slips: no lookups in this hot loop
          c.friction_t = m_.HydroTable(m_.wall_friction_t_, dl);
          c.friction_n = m_.HydroTable(m_.wall_friction_n_, dl);
        }
        c.id = id;
      };
      for (int b = 0; b < nb && !far_i; ++b) {
        Eigen::Vector3d n_B;
        const Eigen::Vector3d p_B = poses.X_body_W[b] * p;
        const double d = m_.BodyDistance(b, p_B, &n_B);
        dmin = std::min(dmin, d);
        if (d + m_.wall_shift_ >= h_) continue;
        Eigen::Vector3d gv_B;
        const double dv = m_.bodies_[b]->VolumeDistance(p_B, &gv_B);
        const Eigen::Vector3d r = p - poses.X_W_body[b].translation();
        const Eigen::Matrix3d& R = poses.X_W_body[b].linear();
        add(d, R * n_B, poses.v_W[b] + poses.w_W[b].cross(r), b, dv, R * gv_B);
      }
      if (cull.AnyNear(p))  // p stays put here: one test for the whole tube
        for (size_t k = 0; k < poses.capsules.size(); ++k) {
          if (!cull.Near(k, p)) continue;
          Eigen::Vector3d n_W;
          const double d = CapsuleDistance(poses.capsules[k], p, &n_W);
          add(d, n_W, poses.capsules[k].v_W, nb + static_cast<int>(k), d, n_W);
        }
      w.n_contacts[i] = nc;
      w.body_dist[i] = dmin;
    }
  });
  // The wall terms, slice by slice, lane by lane.
  const int64_t slices = (n + kLanes - 1) / kLanes;
  w.wall_first.resize(slices + 1);
  int64_t total = 0;
  for (int64_t sl = 0; sl < slices; ++sl) {
    w.wall_first[sl] = total;
    const int rows = static_cast<int>(std::min<int64_t>(kLanes, n - sl * kLanes));
    for (int r = 0; r < rows; ++r) total += w.n_contacts[w.nb.lanes(sl)[r]];
  }
  w.wall_first[slices] = total;
  w.wall.resize(total);
  w.wall_by_particle.resize(total);
  For([&](int64_t i0, int64_t i1, int64_t) {
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      int64_t t = w.wall_first[sl];
      for (int r = 0; r < rows; ++r) {
        const int64_t i = w.nb.lanes(sl)[r];
        for (int k = 0; k < w.n_contacts[i]; ++k) {
          const Contact& ct = w.contacts[i * kMaxContacts + k];
          w.wall[t++] = {ct.grad_psi, ct.v_b, i, r, ct.id};
        }
      }
    });
    int64_t t = w.wall_first[i0 / kLanes];  // the chunk's slices hold its particles
    for (int64_t i = i0; i < i1; ++i)
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        w.wall_by_particle[t++] = {ct.grad_psi, ct.v_b, i, -1, ct.id};
      }
  });
}

void Solver::DensityAndFactor() {
  Workspace& w = *w_;
  const int64_t n = N();
  w.rho.resize(n);
  w.cfac.resize(n);
  w.inv_diag.resize(n);
  const int64_t chunks = Chunks();
  w.partial.assign(2 * chunks, 0.0);
  const double w0 = k_.W(0.0);
  const NeighbourSlices& nb = w.nb;
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double sum_err = 0.0, max_err = 0.0;
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
    LaneD ws_l = LaneD{} + w0, sx_l{}, sy_l{}, sz_l{}, s2_l{};
    for (int64_t k = 0; k < nb.width(sl); ++k) {
      const float* __restrict g = nb.grad_row(sl, k);
      const LaneD gx = LoadLanes(g), gy = LoadLanes(g + kLanes), gz = LoadLanes(g + 2 * kLanes);
      ws_l += LoadLanes(nb.w_row(sl, k));
      sx_l += gx; sy_l += gy; sz_l += gz;
      s2_l += gx * gx + gy * gy + gz * gz;
    }
    for (int r = 0; r < rows; ++r) {
      const int64_t i = nb.lanes(sl)[r];
      double sx = sx_l[r], sy = sy_l[r], sz = sz_l[r], s2 = s2_l[r];
      double rho = mass_ * ws_l[r];
      if (!s_.mass_fraction.empty()) rho -= mass_ * (1.0 - s_.mass_fraction[i]) * w0;  // itself
      sx *= mass_; sy *= mass_; sz *= mass_;
      s2 *= mass_ * mass_;
      // Row i of J (density rate) has the wall once, row i of J_c (pressure
      // acceleration) wall_c_ times: the diagonal of J J_c^T is a . b + s2.
      double bx = sx, by = sy, bz = sz;
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        const Eigen::Vector3d gp = rho0_ * ct.grad_psi;
        sx += gp.x(); sy += gp.y(); sz += gp.z();
        bx += wall_c_ * gp.x(); by += wall_c_ * gp.y(); bz += wall_c_ * gp.z();
        rho += rho0_ * ct.psi;
      }
      w.rho[i] = rho;
      // Solver pressure times the gradient consistency (FluidModel constructor).
      w.cfac[i] = m_.pressure_scale_;
      const double den_sym = sx * sx + sy * sy + sz * sz + s2;
      double den = wall_c_ == 1.0 ? den_sym : sx * bx + sy * by + sz * bz + s2;
      // The unsymmetric diagonal can nearly cancel at a wall: the preconditioner
      // only has to be close, so fall back to the symmetric one there.
      if (den < 0.25 * den_sym) den = den_sym;
      w.inv_diag[i] = den > 1e-30 ? 1.0 / den : 0.0;
    }
    });
    for (int64_t i = i0; i < i1; ++i) {  // in particle order: the sum's order
      // A leaving particle is inside the sink, held by no constraint (PressureSolve).
      const double e = Leaving(i) ? 0.0 : std::max(w.rho[i] - rho0_, 0.0) / rho0_;
      sum_err += e;
      max_err = std::max(max_err, e);
    }
    w.partial[c] = sum_err;
    w.partial[chunks + c] = max_err;
  });
  s_.density_kg_per_m3 = w.rho;
  mean_err_ = n > 0 ? SumPartials(chunks) / n : 0.0;
  max_err_ = 0.0;
  for (int64_t c = 0; c < chunks; ++c) max_err_ = std::max(max_err_, w.partial[chunks + c]);
}

double Solver::FarthestParticleM(int b) const {
  const Eigen::Vector3d o = start_.X_W_body[b].translation();
  double r2 = 0.0;  // a maximum: the same in any order
  for (int64_t i = 0; i < N(); ++i)
    r2 = std::max(r2, (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - o).squaredNorm());
  return std::sqrt(r2);
}

double Solver::MaxSpeed(bool* finite) {
  const int64_t chunks = Chunks();
  w_->partial.assign(chunks, 0.0);
  For([&](int64_t i0, int64_t i1, int64_t c) {
    double v2 = 0.0;
    for (int64_t i = i0; i < i1; ++i) {
      const double s2 = s_.vx[i] * s_.vx[i] + s_.vy[i] * s_.vy[i] + s_.vz[i] * s_.vz[i];
      const double pos = s_.x[i] + s_.y[i] + s_.z[i];
      if (!std::isfinite(s2) || !std::isfinite(pos)) v2 = std::numeric_limits<double>::infinity();
      else v2 = std::max(v2, s2);
    }
    w_->partial[c] = v2;
  });
  const double v2 = MaxPartials(chunks);
  *finite = std::isfinite(v2);
  return std::sqrt(v2);
}

// Pressure solve for q = p / rho^2 as a preconditioned conjugate gradient on
// M q = b, M = J J^T with J the SPH velocity divergence (fluid and walls), so
// M is symmetric positive semi-definite and its diagonal is the DFSPH factor.
// Free-surface particles (no compression, no pressure) are held at q = 0 for the
// solve (active set fixed at its start); q >= 0 is enforced after it. CG removes
// long-wavelength errors (a tall column) that Jacobi leaves for hundreds of
// iterations; measured: see fluid/README.md.
// divergence: drive d(rho)/dt to zero; else drive predicted density to rho0.
// Converged: the residual it stopped at is within the tolerance (on whichever iteration).
Solver::SolveResult Solver::PressureSolve(bool divergence, double dt) {
  Workspace& w = *w_;
  const int64_t n = N();
  if (n == 0) return {};
  auto& q = divergence ? w.qdiv : w.q;
  const int64_t chunks = Chunks();
  const double tol = divergence ? p_.divergence_tolerance : p_.density_tolerance;
  w.ax.resize(n); w.ay.resize(n); w.az.resize(n);
  // a = J^T x (acceleration per unit pressure pattern x), gather.
  const NeighbourSlices& nb = w.nb;
  auto jt = [&](const std::vector<double>& xv) {
    For([&](int64_t i0, int64_t i1, int64_t) {
      ForSlices(i0, i1, [&](int64_t sl, int rows) {
        const double* __restrict xp = xv.data();
        const int32_t* lanes = nb.lanes(sl);
        const LaneD xl = GatherLanes(xp, lanes);
        LaneD ax_l{}, ay_l{}, az_l{};
        for (int64_t k = 0; k < nb.width(sl); ++k) {
          const float* __restrict g = nb.grad_row(sl, k);
          const LaneD f = xl + GatherLanes(xp, nb.nbr_row(sl, k));
          ax_l += f * LoadLanes(g);
          ay_l += f * LoadLanes(g + kLanes);
          az_l += f * LoadLanes(g + 2 * kLanes);
        }
        for (int r = 0; r < rows; ++r) {
          const int64_t i = lanes[r];
          w.ax[i] = mass_ * ax_l[r]; w.ay[i] = mass_ * ay_l[r]; w.az[i] = mass_ * az_l[r];
        }
        for (int64_t t = w.wall_first[sl]; t < w.wall_first[sl + 1]; ++t) {
          const WallTerm& wt = w.wall[t];
          const double xi = xl[wt.lane];
          if (xi == 0.0) continue;
          const double f = wall_c_ * rho0_ * xi;
          w.ax[wt.i] += f * wt.grad_psi.x(); w.ay[wt.i] += f * wt.grad_psi.y();
          w.az[wt.i] += f * wt.grad_psi.z();
        }
      });
    });
  };
  // Divergence of a per-particle vector field (fluid part, plus walls with velocity)
  // at the particles of slice sl, into out (per particle). Callers sum over it in
  // particle order afterwards: the lanes are in another order.
  auto div_of = [&](const std::vector<double>& vx, const std::vector<double>& vy,
                    const std::vector<double>& vz, bool with_wall_velocity, int64_t sl,
                    int rows, std::vector<double>& out) {
    double div[kLanes];
    const double* __restrict px = vx.data();
    const double* __restrict py = vy.data();
    const double* __restrict pz = vz.data();
    const int32_t* lanes = nb.lanes(sl);
    const LaneD xl = GatherLanes(px, lanes), yl = GatherLanes(py, lanes), zl = GatherLanes(pz, lanes);
    LaneD div_l{};
    for (int64_t k = 0; k < nb.width(sl); ++k) {
      const int32_t* __restrict nk = nb.nbr_row(sl, k);
      const float* __restrict g = nb.grad_row(sl, k);
      div_l += (xl - GatherLanes(px, nk)) * LoadLanes(g) +
               (yl - GatherLanes(py, nk)) * LoadLanes(g + kLanes) +
               (zl - GatherLanes(pz, nk)) * LoadLanes(g + 2 * kLanes);
    }
    for (int r = 0; r < rows; ++r) div[r] = mass_ * div_l[r];
    for (int64_t t = w.wall_first[sl]; t < w.wall_first[sl + 1]; ++t) {
      const WallTerm& wt = w.wall[t];
      const int r = wt.lane;
      Eigen::Vector3d v(xl[r], yl[r], zl[r]);
      if (with_wall_velocity) v -= wt.v_b;
      div[r] += rho0_ * v.dot(wt.grad_psi);
    }
    for (int r = 0; r < rows; ++r) out[lanes[r]] = div[r];
  };
  auto apply_velocity = [&](const std::vector<double>& xv) {  // v -= dt J^T x
    jt(xv);
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) {
        s_.vx[i] -= dt * w.ax[i]; s_.vy[i] -= dt * w.ay[i]; s_.vz[i] -= dt * w.az[i];
      }
    });
  };
  if (!divergence) {
    // Warm start from the last sub-step's pressure (physical, so no dt rescale).
    q.resize(n);
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) q[i] = s_.pressure_pa[i] / (w.cfac[i] * w.rho[i] * w.rho[i]);
    });
    apply_velocity(q);
  } else {
    q.assign(n, 0.0);
  }
  // Right-hand side b = (relative compression) / dt^2 on the active set; the same
  // pass starts the PCG (r = b, z = M^-1 r, p = z) and its first reductions. Each
  // reduction is summed per chunk in index order, then over chunks in order.
  std::vector<double>& b = w.err;
  std::vector<double>& r = w.r;
  std::vector<double>& z = w.z;
  std::vector<double>& pv = w.pv;
  std::vector<double>& Ap = w.Ap;
  std::vector<char>& active = w.active;
  b.resize(n); r.resize(n); z.resize(n); pv.resize(n); Ap.resize(n); active.resize(n);
  w.dq.resize(n);  // the increment being solved for
  w.partial.assign(2 * chunks, 0.0);  // [0, chunks): r.z; [chunks, 2 chunks): sum max(r, 0)
  For([&](int64_t i0, int64_t i1, int64_t ch) {
    double rz = 0.0, rpos = 0.0;
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
      div_of(s_.vx, s_.vy, s_.vz, true, sl, rows, Ap);  // Ap: scratch until the iterations
    });
    for (int64_t i = i0; i < i1; ++i) {
      const double div = Ap[i];
      double e;
      char act;
      if (divergence) {
        const int64_t nn = nb.count[i];
        e = (nn < kMinNeighboursDivergence && w.n_contacts[i] == 0) ? 0.0 : dt * div;
        act = e > 0.0;
      } else {
        e = w.rho[i] + dt * div - rho0_;
        act = e > 0.0 || q[i] > 0.0;
      }
      // A leaving particle holds no pressure (zeroed at capture, SinkRemove): it still
      // feels its neighbours' and adds its fading mass to their density, but as an
      // unknown its column is scaled by its mass fraction while its row is not, and the
      // solve gave it pressures 100x the bulk's, blowing up a coarse trial (README).
      if (w.inv_diag[i] == 0.0 || Leaving(i)) act = 0;
      active[i] = act;
      b[i] = act ? e / (dt * dt) : 0.0;
      r[i] = b[i];
      z[i] = r[i] * w.inv_diag[i];
      pv[i] = z[i];
      w.dq[i] = 0.0;
      rz += r[i] * z[i];
      rpos += std::max(r[i], 0.0);
    }
    w.partial[ch] = rz;
    w.partial[chunks + ch] = rpos;
  });
  auto sum_partials = [&](int64_t offset) {
    double acc = 0.0;
    for (int64_t c = 0; c < chunks; ++c) acc += w.partial[offset + c];
    return acc;
  };
  // Mean compression (positive residual) / rho0.
  auto mean_compression = [&](double sum_rpos) { return sum_rpos * dt * dt / (double(n) * rho0_); };
  double rz = sum_partials(0);
  double res = mean_compression(sum_partials(chunks));
  const bool debug = std::getenv("CTCR_FLUID_DEBUG") != nullptr;
  int it = 0;
  if (wall_c_ != 1.0) {
    // Restarted GMRES with a right Jacobi preconditioner on A = J J_c^T: the mirrored
    // wall pressure (wall_c_ != 1) is not the gradient of the wall volume, so A is
    // unsymmetric and CG does not apply. Classical Gram-Schmidt (a second pass only
    // where the new vector is nearly in the basis) keeps three passes per iteration;
    // every reduction is summed per chunk, then over chunks in order. The stop
    // test is the RMS residual (a bound on the mean positive one CG uses).
    const int m = std::min(kGmresRestart, std::max(p_.max_solver_iterations, 1));
    auto& V = w.krylov;
    V.resize(m + 1);
    for (auto& v : V) v.resize(n);
    std::vector<double> H(size_t(m + 1) * m, 0.0), cs(m), sn(m), g(m + 1), y(m), h1(m + 1), h2(m + 1);
    const double to_res = dt * dt / (rho0_ * std::sqrt(double(n)));
    w.partial.assign(size_t(m + 2) * chunks, 0.0);
    auto sum_slot = [&](int k) {  // slot k of every chunk, chunks in order
      double acc = 0.0;
      for (int64_t c = 0; c < chunks; ++c) acc += w.partial[size_t(c) * (m + 2) + k];
      return acc;
    };
    // r = b (dq = 0); its norm.
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      double s2 = 0.0;
      for (int64_t i = i0; i < i1; ++i) s2 += r[i] * r[i];
      w.partial[size_t(ch) * (m + 2)] = s2;
    });
    double beta = std::sqrt(sum_slot(0));
    res = beta * to_res;
    bool done = false;
    while (!done) {
      if ((res <= tol && it >= p_.min_solver_iterations) || it >= p_.max_solver_iterations ||
          !(beta > 0.0))
        break;
      // v0 = r / beta, z = P^-1 v0.
      For([&](int64_t i0, int64_t i1, int64_t) {
        for (int64_t i = i0; i < i1; ++i) {
          V[0][i] = r[i] / beta;
          z[i] = active[i] ? V[0][i] * w.inv_diag[i] : 0.0;
        }
      });
      std::fill(g.begin(), g.end(), 0.0);
      g[0] = beta;
      int j = 0;
      for (; j < m; ++j) {
        if (debug) std::fprintf(stderr, "%s gmres it %d res %.3e dt %.2e\n", divergence ? "div" : "den", it, res, dt);
        if ((res <= tol && it >= p_.min_solver_iterations) || it >= p_.max_solver_iterations) {
          done = true;
          break;
        }
        ++it;
        jt(z);
        // w = A z into Ap, with h1 = V^T w and |w|^2.
        For([&](int64_t i0, int64_t i1, int64_t ch) {
          double* acc = &w.partial[size_t(ch) * (m + 2)];
          for (int k = 0; k <= j + 1; ++k) acc[k] = 0.0;
          ForSlices(i0, i1, [&](int64_t sl, int rows) {
            div_of(w.ax, w.ay, w.az, false, sl, rows, Ap);
          });
          for (int64_t i = i0; i < i1; ++i) {
            const double a = active[i] ? Ap[i] : 0.0;
            Ap[i] = a;
            for (int k = 0; k <= j; ++k) acc[k] += V[k][i] * a;
            acc[j + 1] += a * a;
          }
        });
        double w2 = sum_slot(j + 1);
        const double w2_full = w2;
        for (int k = 0; k <= j; ++k) {
          h1[k] = sum_slot(k);
          h2[k] = 0.0;
          w2 -= h1[k] * h1[k];
        }
        // One Gram-Schmidt pass, norm by Pythagoras, while w keeps >= 10% of its norm
        // outside the basis; else a second pass (CGS2) so the basis stays orthogonal.
        const bool reorth = !(w2 > 1e-2 * w2_full);
        if (reorth) {
          For([&](int64_t i0, int64_t i1, int64_t ch) {
            double* acc = &w.partial[size_t(ch) * (m + 2)];
            for (int k = 0; k <= j + 1; ++k) acc[k] = 0.0;
            for (int64_t i = i0; i < i1; ++i) {
              double a = Ap[i];
              for (int k = 0; k <= j; ++k) a -= h1[k] * V[k][i];
              Ap[i] = a;
              for (int k = 0; k <= j; ++k) acc[k] += V[k][i] * a;
              acc[j + 1] += a * a;
            }
          });
          w2 = sum_slot(j + 1);
          for (int k = 0; k <= j; ++k) {
            h2[k] = sum_slot(k);
            w2 -= h2[k] * h2[k];
          }
        }
        const double hn = std::sqrt(std::max(w2, 0.0));
        for (int k = 0; k <= j; ++k) H[size_t(k) * m + j] = h1[k] + h2[k];
        H[size_t(j + 1) * m + j] = hn;
        // v_{j+1} = (w - V h) / hn and the next z = P^-1 v_{j+1}.
        const std::vector<double>& hs = reorth ? h2 : h1;
        if (hn > 0.0)
          For([&](int64_t i0, int64_t i1, int64_t) {
            for (int64_t i = i0; i < i1; ++i) {
              double a = Ap[i];
              for (int k = 0; k <= j; ++k) a -= hs[k] * V[k][i];
              V[j + 1][i] = a / hn;
              z[i] = active[i] ? V[j + 1][i] * w.inv_diag[i] : 0.0;
            }
          });
        // Givens rotations keep H upper triangular; |g[j+1]| is the residual norm.
        for (int k = 0; k < j; ++k) {
          const double a = H[size_t(k) * m + j], c = H[size_t(k + 1) * m + j];
          H[size_t(k) * m + j] = cs[k] * a + sn[k] * c;
          H[size_t(k + 1) * m + j] = -sn[k] * a + cs[k] * c;
        }
        const double a = H[size_t(j) * m + j];
        const double den = std::hypot(a, hn);
        cs[j] = den > 0.0 ? a / den : 1.0;
        sn[j] = den > 0.0 ? hn / den : 0.0;
        H[size_t(j) * m + j] = den;
        H[size_t(j + 1) * m + j] = 0.0;
        g[j + 1] = -sn[j] * g[j];
        g[j] = cs[j] * g[j];
        res = std::abs(g[j + 1]) * to_res;
        if (!(hn > 0.0)) {  // exact solution in the space (or breakdown)
          ++j;
          done = true;
          break;
        }
      }
      // y = H^-1 g (j x j upper triangular), dq += P^-1 V y.
      for (int k = j - 1; k >= 0; --k) {
        double acc = g[k];
        for (int l = k + 1; l < j; ++l) acc -= H[size_t(k) * m + l] * y[l];
        const double d = H[size_t(k) * m + k];
        y[k] = d != 0.0 ? acc / d : 0.0;
      }
      For([&](int64_t i0, int64_t i1, int64_t) {
        for (int64_t i = i0; i < i1; ++i) {
          if (!active[i]) continue;
          double a = 0.0;
          for (int k = 0; k < j; ++k) a += y[k] * V[k][i];
          w.dq[i] += a * w.inv_diag[i];
        }
      });
      if (done || it >= p_.max_solver_iterations || res <= tol) break;
      // Restart from the true residual r = b - A dq.
      jt(w.dq);
      For([&](int64_t i0, int64_t i1, int64_t ch) {
        double s2 = 0.0;
        ForSlices(i0, i1, [&](int64_t sl, int rows) {
          div_of(w.ax, w.ay, w.az, false, sl, rows, r);
        });
        for (int64_t i = i0; i < i1; ++i) {
          r[i] = active[i] ? b[i] - r[i] : 0.0;
          s2 += r[i] * r[i];
        }
        w.partial[size_t(ch) * (m + 2)] = s2;
      });
      beta = std::sqrt(sum_slot(0));
      res = beta * to_res;
    }
  } else
  for (; it < p_.max_solver_iterations; ++it) {
    if (debug) std::fprintf(stderr, "%s it %d res %.3e dt %.2e\n", divergence ? "div" : "den", it, res, dt);
    if (res <= tol && it >= p_.min_solver_iterations) break;
    if (rz <= 0.0) break;
    // Ap = M p (J^T, then J on the active set), with p.Ap in the same pass.
    jt(pv);
    w.partial.assign(2 * chunks, 0.0);
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      double pap = 0.0;
      ForSlices(i0, i1, [&](int64_t sl, int rows) {
        div_of(w.ax, w.ay, w.az, false, sl, rows, Ap);
      });
      for (int64_t i = i0; i < i1; ++i) {
        Ap[i] = active[i] ? Ap[i] : 0.0;
        pap += pv[i] * Ap[i];
      }
      w.partial[ch] = pap;
    });
    const double pAp = sum_partials(0);
    if (!(pAp > 0.0)) break;
    const double alpha = rz / pAp;
    For([&](int64_t i0, int64_t i1, int64_t ch) {
      double rz_c = 0.0, rpos = 0.0;
      for (int64_t i = i0; i < i1; ++i) {
        w.dq[i] += alpha * pv[i];
        r[i] -= alpha * Ap[i];
        z[i] = r[i] * w.inv_diag[i];
        rz_c += r[i] * z[i];
        rpos += std::max(r[i], 0.0);
      }
      w.partial[ch] = rz_c;
      w.partial[chunks + ch] = rpos;
    });
    const double rz_new = sum_partials(0);
    res = mean_compression(sum_partials(chunks));
    const double beta = rz_new / rz;
    rz = rz_new;
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) pv[i] = z[i] + beta * pv[i];
    });
  }
  // Pressure stays non-negative (no tension): apply only the admissible increment.
  For([&](int64_t i0, int64_t i1, int64_t) {
    for (int64_t i = i0; i < i1; ++i) {
      const double qn = std::max(q[i] + w.dq[i], 0.0);
      w.dq[i] = qn - q[i];
      q[i] = qn;
    }
  });
  apply_velocity(w.dq);
  if (!divergence)
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) s_.pressure_pa[i] = w.cfac[i] * q[i] * w.rho[i] * w.rho[i];
    });
  AddLoads(q, dt, 1.0);
  return {it, res <= tol};
}

// Reaction of the wall pressure on the bodies: the liquid got -dt q rho0 grad_psi per unit mass.
void Solver::AddLoads(const std::vector<double>& qv, double dt, double scale) {
  Workspace& w = *w_;
  // Per chunk and body: impulse and its moment about the body origin (start pose),
  // summed over chunks in order (loads are bit-identical for any thread count).
  const int ids = m_.body_count() + 1;
  const int64_t chunks = Chunks();
  w.load_partial.assign(size_t(chunks) * ids, BodyLoad{});
  For([&](int64_t i0, int64_t i1, int64_t c) {
    BodyLoad* acc = &w.load_partial[size_t(c) * ids];
    const int64_t t1 = w.wall_first[(i1 + kLanes - 1) / kLanes];
    for (int64_t t = w.wall_first[i0 / kLanes]; t < t1; ++t) {  // particle order: the sums'
      const WallTerm& wt = w.wall_by_particle[t];
      const int64_t i = wt.i;
      if (qv[i] == 0.0) continue;
      const Eigen::Vector3d J = scale * wall_c_ * mass_ * dt * qv[i] * rho0_ * wt.grad_psi;
      const int id = std::min(wt.id, ids - 1);
      acc[id].force_W += J;
      if (id < ids - 1)
        acc[id].torque_W += (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) -
                             start_.X_W_body[id].translation()).cross(J);
    }
  });
  for (int64_t c = 0; c < chunks; ++c)
    for (int id = 0; id < ids; ++id) {
      impulses_[id].force_W += w.load_partial[size_t(c) * ids + id].force_W;
      impulses_[id].torque_W += w.load_partial[size_t(c) * ids + id].torque_W;
    }
}

void Solver::AddImpulse(int id, const Eigen::Vector3d& J, const Eigen::Vector3d& p_W) {
  const int nb = m_.body_count();
  if (id < nb) {
    impulses_[id].force_W += J;
    impulses_[id].torque_W += (p_W - start_.X_W_body[id].translation()).cross(J);
  } else {
    impulses_[nb].force_W += J;
  }
}

void Solver::NonPressure(double dt, const Poses& poses) {
  Workspace& w = *w_;
  const int64_t n = N();
  const double nu = p_.kinematic_viscosity();
  // The model's Akinci coefficients and wall friction rate (0: off).
  const double gamma = m_.cohesion_gamma_, wall_gamma = m_.wall_gamma_, friction = m_.wall_friction_rate_;
  const bool tension = gamma > 0.0;
  const double h2 = h_ * h_;
  const NeighbourSlices& nb = w.nb;
  if (tension) {  // Akinci normals n_i = h sum m / rho_j grad W_ij
    w.nx.resize(n); w.ny.resize(n); w.nz.resize(n);
    For([&](int64_t i0, int64_t i1, int64_t) {
      ForSlices(i0, i1, [&](int64_t sl, int rows) {
        LaneD ax{}, ay{}, az{};
        for (int64_t k = 0; k < nb.width(sl); ++k) {
          const float* __restrict g = nb.grad_row(sl, k);
          const LaneD f = 1.0 / GatherLanes(w.rho.data(), nb.nbr_row(sl, k));
          ax += f * LoadLanes(g); ay += f * LoadLanes(g + kLanes); az += f * LoadLanes(g + 2 * kLanes);
        }
        for (int r = 0; r < rows; ++r) {
          const int64_t i = nb.lanes(sl)[r];
          w.nx[i] = h_ * mass_ * ax[r]; w.ny[i] = h_ * mass_ * ay[r]; w.nz[i] = h_ * mass_ * az[r];
        }
      });
    });
  }
  w.ax.resize(n); w.ay.resize(n); w.az.resize(n);
  struct Hit { int id; Eigen::Vector3d J, p; };
  std::vector<std::vector<Hit>> hits(Chunks());
  For([&](int64_t i0, int64_t i1, int64_t c) {
    ForSlices(i0, i1, [&](int64_t sl, int rows) {
    // Viscosity (Morris 1997 Laplacian), lane by lane.
    const double* __restrict px = s_.x.data();
    const double* __restrict py = s_.y.data();
    const double* __restrict pz = s_.z.data();
    const double* __restrict pvx = s_.vx.data();
    const double* __restrict pvy = s_.vy.data();
    const double* __restrict pvz = s_.vz.data();
    const double* __restrict rho = w.rho.data();
    const int32_t* lanes = nb.lanes(sl);
    const LaneD xl = GatherLanes(px, lanes), yl = GatherLanes(py, lanes),
                zl = GatherLanes(pz, lanes), vxl = GatherLanes(pvx, lanes),
                vyl = GatherLanes(pvy, lanes), vzl = GatherLanes(pvz, lanes);
    LaneD ax_l{}, ay_l{}, az_l{};
    for (int64_t k = 0; k < nb.width(sl); ++k) {
      const int32_t* __restrict nk = nb.nbr_row(sl, k);
      const float* __restrict g = nb.grad_row(sl, k);
      const LaneD dx = xl - GatherLanes(px, nk), dy = yl - GatherLanes(py, nk),
                  dz = zl - GatherLanes(pz, nk);
      const LaneD r2 = dx * dx + dy * dy + dz * dz;
      const LaneD vdotx = (vxl - GatherLanes(pvx, nk)) * dx + (vyl - GatherLanes(pvy, nk)) * dy +
                          (vzl - GatherLanes(pvz, nk)) * dz;
      const LaneD f = vdotx / (GatherLanes(rho, nk) * (r2 + 0.01 * h2));
      ax_l += f * LoadLanes(g); ay_l += f * LoadLanes(g + kLanes); az_l += f * LoadLanes(g + 2 * kLanes);
    }
    for (int r = 0; r < rows; ++r) {
      const int64_t i = lanes[r];
      w.ax[i] = ax_l[r]; w.ay[i] = ay_l[r]; w.az[i] = az_l[r];
    }
    });
    // The rest in particle order (the wall reactions' order).
    for (int64_t i = i0; i < i1; ++i) {
      const double xi = s_.x[i], yi = s_.y[i], zi = s_.z[i];
      const double vxi = s_.vx[i], vyi = s_.vy[i], vzi = s_.vz[i];
      const double ax = w.ax[i], ay = w.ay[i], az = w.az[i];
      double tx = 0, ty = 0, tz = 0;  // surface tension force / m_i
      if (tension)
        for (int64_t k = 0; k < nb.count[i]; ++k) {
          const int32_t j = nb.nbr[nb.slot_of[i] + kLanes * k];
          const double dx = xi - s_.x[j], dy = yi - s_.y[j], dz = zi - s_.z[j];
          const double r2 = dx * dx + dy * dy + dz * dz;
          if (!(r2 > 0.0)) continue;
          const double rr = std::sqrt(r2);
          const double kij = 2.0 * rho0_ / (w.rho[i] + w.rho[j]);
          const double coh = mass_ * CohesionKernel(rr, h_) / rr;
          tx -= gamma * kij * (coh * dx + (w.nx[i] - w.nx[j]));
          ty -= gamma * kij * (coh * dy + (w.ny[i] - w.ny[j]));
          tz -= gamma * kij * (coh * dz + (w.nz[i] - w.nz[j]));
        }
      const double visc = 10.0 * nu * mass_;
      double vx = vxi + dt * (g_.x() + visc * ax + tx);
      double vy = vyi + dt * (g_.y() + visc * ay + ty);
      double vz = vzi + dt * (g_.z() + visc * az + tz);
      // Hydrostatic part of the wall pressure, -(rho0 / rho_i) B g (FluidModel).
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        const double gn = g_.dot(ct.n);
        const Eigen::Vector3d a =
            -(rho0_ / w.rho[i]) * (ct.hydro_t * (g_ - gn * ct.n) + ct.hydro_n * gn * ct.n);
        vx += dt * a.x(); vy += dt * a.y(); vz += dt * a.z();
        hits[c].push_back({ct.id, -mass_ * dt * a, Eigen::Vector3d(xi, yi, zi)});
      }
      // Wall friction: the Morris term against the wall's mirrored velocity 2 v_b - v_i
      // (Adami et al. 2012), times wall_friction; backward Euler per contact, so a thin
      // layer's large rate cannot overshoot the wall's velocity.
      if (friction > 0.0)
        for (int k = 0; k < w.n_contacts[i]; ++k) {
          const Contact& ct = w.contacts[i * kMaxContacts + k];
          const Eigen::Vector3d u = Eigen::Vector3d(vxi, vyi, vzi) - ct.v_b;
          const double un = u.dot(ct.n);
          const double kt = friction * ct.friction_t * dt, kn = friction * ct.friction_n * dt;
          const Eigen::Vector3d dv = -(kt / (1.0 + kt)) * (u - un * ct.n) - (kn / (1.0 + kn)) * un * ct.n;
          vx += dv.x(); vy += dv.y(); vz += dv.z();
          hits[c].push_back({ct.id, -mass_ * dv, Eigen::Vector3d(xi, yi, zi)});
        }
      w.ax[i] = vx; w.ay[i] = vy; w.az[i] = vz;
    }
  });
  for (auto& list : hits)
    for (const Hit& hit : list) AddImpulse(hit.id, hit.J, hit.p);
  // Adhesion: the wall pulls with the liquid's own cohesion kernel integrated over the
  // solid, times FluidParams::adhesion, and takes the reaction. Akinci's adhesion kernel
  // (h/2 < r < h) balanced too little of the cohesion a wall particle misses: the Bowl
  // read 6% density error and 0.2 m/s currents along its floor; this, 1.5% and 0.033 m/s.
  if (wall_gamma > 0.0) {
    for (int64_t i = 0; i < n; ++i)
      for (int k = 0; k < w.n_contacts[i]; ++k) {
        const Contact& ct = w.contacts[i * kMaxContacts + k];
        const Eigen::Vector3d a = -wall_gamma * rho0_ * ct.cohesion * ct.n;  // per unit mass
        w.ax[i] += dt * a.x(); w.ay[i] += dt * a.y(); w.az[i] += dt * a.z();
        AddImpulse(ct.id, -mass_ * dt * a, Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]));
      }
  }
  s_.vx.swap(w.ax); s_.vy.swap(w.ay); s_.vz.swap(w.az);
}

void Solver::SinkDraw() {
  for (const Sink& sk : in_.sinks) {
    if (!sk.enabled || sk.flow_cap_m3_per_s <= 0.0) continue;
    const double reach = 2.0 * sk.capture_radius_m;
    const double vmouth = sk.flow_cap_m3_per_s / (std::numbers::pi * sk.mouth_radius_m * sk.mouth_radius_m);
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) {
        const Eigen::Vector3d r = Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - sk.position_W;
        const double d = r.norm();
        if (d >= reach || d <= 0.0) continue;
        const double speed = std::min(sk.flow_cap_m3_per_s / (4 * std::numbers::pi * d * d), vmouth);
        const Eigen::Vector3d dir = -r / d;
        const double vin = s_.vx[i] * dir.x() + s_.vy[i] * dir.y() + s_.vz[i] * dir.z();
        if (vin >= speed) continue;
        s_.vx[i] += (speed - vin) * dir.x();
        s_.vy[i] += (speed - vin) * dir.y();
        s_.vz[i] += (speed - vin) * dir.z();
      }
    });
  }
}

int64_t Solver::Integrate(double dt, const Poses& end, double step_dt) {
  const int nb = m_.body_count();
  const double clear = p_.wall_clearance_factor * p_.particle_spacing_m;
  const int64_t chunks = Chunks();
  // Per-chunk projection impulses, summed in chunk order (determinism).
  struct Hit { int id; Eigen::Vector3d J, p; };
  std::vector<std::vector<Hit>> J(chunks);
  std::vector<int64_t> projected(chunks, 0);
  Workspace& w = *w_;
  w.body_lb.resize(N());
  const CapsuleCull cull(end.capsules, clear);  // a capsule projects only for d < clear
  For([&](int64_t i0, int64_t i1, int64_t c) {
    for (int64_t i = i0; i < i1; ++i) {
      const Eigen::Vector3d p0(s_.x[i], s_.y[i], s_.z[i]);
      Eigen::Vector3d p(s_.x[i] + dt * s_.vx[i], s_.y[i] + dt * s_.vy[i], s_.z[i] + dt * s_.vz[i]);
      Eigen::Vector3d v(s_.vx[i], s_.vy[i], s_.vz[i]);
      // A non-finite prediction (a NaN in the solve) queries nothing: BakedSdf::Cell
      // would cast NaN to int. It moves on as it is, and the sub-step's end reports it.
      const bool finite = p.allFinite();
      // Skip the body queries where the distance at the sub-step start, less the
      // body-frame motion times the baked distance's Lipschitz bound, clears the wall:
      // such a query could not project (results identical, a third of the queries).
      bool near_body = nb > 0 && finite;
      double move_i = 0.0;
      if (near_body) {
        for (int b = 0; b < nb; ++b)
          move_i = std::max(move_i, (end.X_body_W[b] * p - start_.X_body_W[b] * p0).norm());
        near_body = w.body_dist[i] - kBakedLipschitz * move_i < clear + kClearSlackM;
      }
      bool moved = false;
      // Two passes settle corners; after a first pass that moved nothing, a second
      // would query the same point and move nothing either.
      for (int pass = 0; finite && pass < 2 && (pass == 0 || moved); ++pass) {
        auto fix = [&](double d, const Eigen::Vector3d& n, const Eigen::Vector3d& vb, int id) {
          if (d >= clear) return;
          moved = true;
          p += (clear - d) * n;
          const double vn = (v - vb).dot(n);
          if (vn < 0.0) {
            v -= vn * n;
            J[c].push_back({id, mass_ * vn * n, p});  // impulse on the wall
          }
        };
        for (int b = 0; b < nb && (near_body || moved); ++b) {
          Eigen::Vector3d n_B;
          const double d = m_.BodyDistance(b, end.X_body_W[b] * p, &n_B);
          if (d >= clear) continue;
          const Eigen::Vector3d r = p - end.X_W_body[b].translation();
          fix(d, end.X_W_body[b].linear() * n_B, end.v_W[b] + end.w_W[b].cross(r), b);
        }
        for (size_t k = 0; k < end.capsules.size() && cull.AnyNear(p); ++k) {
          if (!cull.Near(k, p)) continue;
          Eigen::Vector3d n_W;
          const double d = CapsuleDistance(end.capsules[k], p, &n_W);
          fix(d, n_W, end.capsules[k].v_W, nb + static_cast<int>(k));
        }
      }
      projected[c] += moved;
      s_.x[i] = p.x(); s_.y[i] = p.y(); s_.z[i] = p.z();
      s_.vx[i] = v.x(); s_.vy[i] = v.y(); s_.vz[i] = v.z();
      if (nb > 0)
        w.body_lb[i] = (near_body || moved || !finite) ? -std::numeric_limits<double>::infinity()
                                                       : w.body_dist[i] - kBakedLipschitz * move_i;
    }
  });
  for (auto& list : J)
    for (const Hit& hit : list) AddImpulse(hit.id, hit.J, hit.p);
  (void)step_dt;
  int64_t total = 0;
  for (const int64_t k : projected) total += k;
  return total;
}

int64_t Solver::SinkRemove(double dt) {
  const int64_t n = N();
  const int fade = p_.sink_fade_substeps;
  std::vector<char> remove(n, 0);
  int64_t total = 0;
  // Leaving particles fade on; one at (nearly) zero mass is removed. The fraction
  // falls by repeated subtraction, so "zero" is below half a step.
  std::vector<double>& frac = s_.mass_fraction;
  int64_t leaving = 0;  // after this sub-step
  for (int64_t i = 0; i < int64_t(frac.size()); ++i) {
    if (!Leaving(i)) continue;
    frac[i] -= 1.0 / fade;
    if (frac[i] < 0.5 / fade) {
      remove[i] = 1;
      ++total;
    } else {
      ++leaving;
    }
  }
  s_.sink_budget.resize(in_.sinks.size(), 0.0);
  for (size_t k = 0; k < in_.sinks.size(); ++k) {
    const Sink& sk = in_.sinks[k];
    if (!sk.enabled) continue;
    std::vector<std::pair<double, int64_t>> cand;
    const double r2 = sk.capture_radius_m * sk.capture_radius_m;
    for (int64_t i = 0; i < n; ++i) {
      if (remove[i] || Leaving(i)) continue;  // captured already
      const double d2 = (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - sk.position_W).squaredNorm();
      if (d2 < r2) cand.push_back({d2, i});
    }
    if (cand.empty()) continue;  // in air: no removal, no budget
    double& budget = s_.sink_budget[k];
    budget += sk.flow_cap_m3_per_s * dt / m_.particle_volume_m3();
    const int64_t take = std::min<int64_t>(static_cast<int64_t>(std::floor(budget)), cand.size());
    std::sort(cand.begin(), cand.end());
    if (fade > 1 && take > 0 && frac.empty()) frac.assign(n, 1.0);
    for (int64_t c = 0; c < take; ++c) {
      const int64_t i = cand[c].second;
      if (fade > 1) {
        frac[i] = 1.0 - 1.0 / fade;  // leaves over this and the next fade - 1 sub-steps
        s_.pressure_pa[i] = 0.0;     // and holds none meanwhile (PressureSolve)
        ++leaving;
      } else {
        remove[i] = 1;
        ++total;
      }
    }
    budget -= double(take);
    budget = std::min(budget, 1.0);  // a starved mouth does not bank flow for later bursts
  }
  if (total == 0) return 0;
  // Every per-particle column, the carried wall bound too when it is known.
  std::vector<std::vector<double>*> cols = {&s_.x, &s_.y, &s_.z, &s_.vx, &s_.vy, &s_.vz,
                                            &s_.pressure_pa};
  if (!frac.empty()) cols.push_back(&frac);
  if (int64_t(s_.density_kg_per_m3.size()) == n) cols.push_back(&s_.density_kg_per_m3);
  if (int64_t(w_->body_lb.size()) == n) cols.push_back(&w_->body_lb);
  KeepUnflagged(cols, remove);
  // None leaving: back to whole particles everywhere (multiplying by 1 changes nothing).
  if (leaving == 0) frac.clear();
  s_.removed_count += total;
  return total;
}

int64_t Solver::Emit(double dt) {
  int64_t total = 0;
  const double sp = p_.particle_spacing_m;
  s_.source_budget.resize(in_.sources.size(), 0.0);
  s_.source_emitted.resize(in_.sources.size(), 0);
  for (size_t k = 0; k < in_.sources.size(); ++k) {
    const Source& src = in_.sources[k];
    if (!src.enabled || src.rate_m3_per_s <= 0.0) continue;
    const Eigen::Vector3d d = src.direction_W.normalized();
    const Eigen::Vector3d u = d.unitOrthogonal(), v = d.cross(u);
    std::vector<Eigen::Vector3d> pts;
    const int nr = static_cast<int>(src.radius_m / sp);
    for (int a = -nr; a <= nr; ++a)
      for (int b = -nr; b <= nr; ++b)
        if ((a * a + b * b) * sp * sp <= src.radius_m * src.radius_m + 1e-18)
          pts.push_back(src.position_W + sp * (a * u + b * v));
    double& budget = s_.source_budget[k];
    budget = std::min(budget + src.rate_m3_per_s * dt / m_.particle_volume_m3(), double(pts.size()));
    for (size_t t = 0; t < pts.size() && budget >= 1.0; ++t) {
      const Eigen::Vector3d& p = pts[(s_.source_emitted[k] + t) % pts.size()];
      bool free = true;
      const double lim2 = 0.81 * sp * sp;
      for (int64_t i = 0; i < N() && free; ++i)
        free = (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - p).squaredNorm() >= lim2;
      if (!free) continue;
      AppendParticle(s_, p, src.speed_m_per_s * d);
      budget -= 1.0;
      ++s_.source_emitted[k];
      ++total;
    }
  }
  s_.emitted_count += total;
  if (total > 0) w_->body_lb.clear();  // new particles: no bound yet
  return total;
}

// A particle past the lowest corner of every body's box along gravity, by spill_depth_m,
// has fallen off the phantom: nothing below could stop it or bring it back, and its free
// fall would set every later sub-step by CFL until it reads as a blow-up.
int64_t Solver::Spill() {
  const double g = g_.norm();
  const int nb = m_.body_count();
  if (nb == 0 || g == 0.0) return 0;
  const Eigen::Vector3d down = g_ / g;
  double floor_depth = -std::numeric_limits<double>::infinity();  // along `down`, m
  for (int b = 0; b < nb; ++b) {
    const Eigen::Isometry3d X = in_.bodies.empty() ? Eigen::Isometry3d::Identity() : in_.bodies[b].X_W_body;
    const BakedSdf& sdf = *m_.bodies_[b];
    double deepest = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner_B((c & 1) ? sdf.hi.x() : sdf.lo.x(), (c & 2) ? sdf.hi.y() : sdf.lo.y(),
                                     (c & 4) ? sdf.hi.z() : sdf.lo.z());
      deepest = std::max(deepest, down.dot(X * corner_B));
    }
    floor_depth = std::max(floor_depth, deepest);
  }
  const double limit = floor_depth + p_.spill_depth_m;
  std::vector<char> remove;
  int64_t count = 0;
  for (int64_t i = 0; i < N(); ++i) {
    if (down.x() * s_.x[i] + down.y() * s_.y[i] + down.z() * s_.z[i] <= limit) continue;
    if (remove.empty()) remove.assign(N(), 0);
    remove[i] = 1;
    ++count;
  }
  if (count == 0) return 0;
  ExchangeParticles(s_, remove, {});
  s_.spilled_count += count;
  return count;
}

StepResult Solver::Run() {
  StepResult res;
  const double T = in_.dt_s;
  const int nb = m_.body_count();
  impulses_.assign(nb + 1, BodyLoad{});
  // Distance bounds carry over only where this step starts at the last step's end pose.
  if (!s_.has_prev || int(s_.prev_bodies.size()) != nb) w_->body_lb.clear();
  double t = 0.0;
  double dt_sum = 0.0;
  res.min_dt_s = std::numeric_limits<double>::infinity();
  bool finite = true;
  double vmax = MaxSpeed(&finite);
  if (!finite) {
    res.status = FluidStatus::kNaN;
    res.message = "non-finite position or velocity at step start";
  }
  while (res.status == FluidStatus::kOk && t < T * (1.0 - 1e-12)) {
    const double remain = T - t;
    // CFL on the fastest particle or wall, the viscous and the capillary step; split the
    // rest of the world step evenly.
    double vwall = 0.0;
    SetPoses(t / T, &start_);
    // A turning body's wall moves at v + w x r where the liquid is: bounded by |w| times the
    // farthest particle from its origin (not measured when nothing turns).
    for (int b = 0; b < nb; ++b) {
      const double w = start_.w_W[b].norm();
      vwall = std::max(vwall, start_.v_W[b].norm() + (w > 0.0 ? w * FarthestParticleM(b) : 0.0));
    }
    for (const auto& c : start_.capsules) vwall = std::max(vwall, c.v_W.norm());
    const double vref = std::max({vmax, vwall, 1e-9});
    double dt = std::clamp(std::min({p_.cfl_number * p_.particle_spacing_m / vref, m_.dt_viscous_s_,
                                     m_.dt_capillary_s_}),
                           p_.dt_min_s, p_.dt_max_s);
    const double pieces = std::ceil(remain / dt - 1e-9);
    dt = remain / std::max(pieces, 1.0);
    SetPoses((t + dt) / T, &end_);

    res.particle_substeps += N();
    SortAndNeighbours();
    Contacts(start_);
    DensityAndFactor();
    const SolveResult div = PressureSolve(true, dt);
    NonPressure(dt, start_);
    SinkDraw();
    const SolveResult den = PressureSolve(false, dt);
    res.solver_iterations += div.iterations + den.iterations;
    res.divergence_iterations += div.iterations;
    const int unconverged = int(!div.converged) + int(!den.converged);
    res.max_solver_iterations_hit += unconverged;
    s_.warning_count += unconverged;
    res.wall_projections += Integrate(dt, end_, T);
    res.removed_this_step += SinkRemove(dt);
    res.emitted_this_step += Emit(dt);
    t += dt;
    s_.time_s += dt;
    s_.last_dt_s = dt;
    ++s_.substep_count;
    ++res.substeps;
    dt_sum += dt;
    res.min_dt_s = std::min(res.min_dt_s, dt);
    vmax = MaxSpeed(&finite);
    if (!finite) {
      res.status = FluidStatus::kNaN;
      res.message = "non-finite position or velocity at t = " + std::to_string(s_.time_s) + " s";
    } else if (vmax > p_.blowup_speed_m_per_s) {
      res.status = FluidStatus::kBlowup;
      res.message = "speed " + std::to_string(vmax) + " m/s exceeds blowup_speed_m_per_s " +
                    std::to_string(p_.blowup_speed_m_per_s) + " at t = " + std::to_string(s_.time_s) + " s";
    }
  }
  if (res.status == FluidStatus::kOk) res.spilled_this_step = Spill();
  EndWorldStep(nb, s_, in_);
  res.particles = N();
  res.removed_total = s_.removed_count;
  res.mean_dt_s = res.substeps ? dt_sum / res.substeps : 0.0;
  if (res.substeps == 0) res.min_dt_s = 0.0;
  res.mean_density_error = mean_err_;
  res.max_density_error = max_err_;
  res.max_speed_m_per_s = vmax;
  res.body_loads.resize(nb);
  for (int b = 0; b <= nb; ++b) {
    BodyLoad l{impulses_[b].force_W / T, impulses_[b].torque_W / T};
    if (b < nb) res.body_loads[b] = l;
    else res.capsule_load = l;
  }
  return res;
}

}  // namespace detail

void ExchangeParticles(FluidState& s, const std::vector<char>& remove,
                       const std::vector<Eigen::Vector3d>& add_W) {
  const int64_t n = s.size();
  if (!remove.empty() && int64_t(remove.size()) != n)
    throw std::invalid_argument("ExchangeParticles: remove has " + std::to_string(remove.size()) +
                                " flags for " + std::to_string(n) + " particles");
  std::vector<std::vector<double>*> cols = {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.pressure_pa};
  if (!s.mass_fraction.empty()) cols.push_back(&s.mass_fraction);
  if (!remove.empty()) KeepUnflagged(cols, remove);
  for (const Eigen::Vector3d& p : add_W) AppendParticle(s, p, Eigen::Vector3d::Zero());
  if (s.size() != n || !add_W.empty()) {
    s.asleep = false;  // the pool changed: it is stepped again, and stays awake
    s.stirred = true;
    s.density_kg_per_m3.clear();  // a diagnostic of the last sub-step; the next refills it
    if (s.work.ptr) s.work.ptr->body_lb.clear();  // moved particles: no distance bound yet
  }
}

namespace detail {
void ParallelFor(const FluidModel& model, FluidState& state, int64_t n,
                 const std::function<void(int64_t, int64_t)>& fn) {
  if (n <= 0) return;
  Workspace& w = WorkspaceWithPool(state, model.params().thread_count);
  w.pool->Run((n + kChunk - 1) / kChunk, [&](int64_t c) { fn(c * kChunk, std::min(n, (c + 1) * kChunk)); });
}
}  // namespace detail

void RelaxSeededState(const FluidModel& model, FluidState& state, int steps, double dt_s,
                      const std::vector<BoundaryPose>& bodies) {
  StepInputs in;
  in.dt_s = dt_s;
  in.bodies = bodies;
  in.gravity_scale = 0.0;
  for (int k = 0; k < steps; ++k) {
    const StepResult r = Step(model, state, in);
    if (r.status != FluidStatus::kOk)
      throw std::runtime_error("RelaxSeededState: step " + std::to_string(k) + " of " +
                               std::to_string(steps) + " ended " + ToString(r.status) + ": " +
                               r.message);
    std::fill(state.vx.begin(), state.vx.end(), 0.0);
    std::fill(state.vy.begin(), state.vy.end(), 0.0);
    std::fill(state.vz.begin(), state.vz.end(), 0.0);
  }
  std::fill(state.pressure_pa.begin(), state.pressure_pa.end(), 0.0);
  state.time_s = 0.0;
  state.step_count = state.substep_count = state.warning_count = 0;
  state.has_prev = false;
}

namespace {
// A sleeping pool wakes when a capsule or a sink's draw comes within this many support
// radii of its box: it is stepped again before anything touches it.
constexpr double kWakeSupports = 2.0;

// Whether anything but gravity could move the pool this step: a capsule or a sink's
// draw (2 capture radii) in reach of the particles' box, an emitting source, a body
// that moved or moves, particles fading out, or no step before this one to compare with.
bool Disturbed(const FluidModel& model, const FluidState& s, const StepInputs& in) {
  if (in.gravity_scale != 1.0 || !s.has_prev || !s.mass_fraction.empty()) return true;
  for (const Source& src : in.sources)
    if (src.enabled) return true;
  const int nb = model.body_count();
  if (!in.bodies.empty()) {
    if (int(s.prev_bodies.size()) != nb) return true;
    for (int b = 0; b < nb; ++b) {
      const BoundaryPose& now = in.bodies[b];
      if (!now.v_W.isZero(0.0) || !now.w_W.isZero(0.0) ||
          (now.X_W_body.matrix().array() != s.prev_bodies[b].X_W_body.matrix().array()).any())
        return true;
    }
  }
  if (s.size() == 0) return false;
  Eigen::Vector3d lo = s.position(0), hi = lo;
  for (int64_t i = 1; i < s.size(); ++i) {
    const Eigen::Vector3d q = s.position(i);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double reach = kWakeSupports * model.support_radius_m();
  // Whether the box [a, b] grown by r overlaps the particles' box.
  const auto near = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    return ((a.array() - r) <= hi.array()).all() && ((b.array() + r) >= lo.array()).all();
  };
  for (const Capsule& c : in.capsules) {
    const double r = c.radius_m + reach + c.v_W.norm() * in.dt_s;
    if (near(c.a_W.cwiseMin(c.b_W), c.a_W.cwiseMax(c.b_W), r)) return true;
  }
  for (const Sink& k : in.sinks) {
    const double r = 2.0 * k.capture_radius_m + reach;
    if (k.enabled && near(k.position_W, k.position_W, r)) return true;
  }
  return false;
}

// A sleeping step: time passes, the poses are remembered, nothing moves.
StepResult HoldStill(const FluidModel& model, FluidState& s, const StepInputs& in) {
  StepResult r;
  r.asleep = true;
  r.particles = s.size();
  r.removed_total = s.removed_count;
  r.body_loads = s.asleep_loads;  // one per body: the loads of a stepped step
  s.time_s += in.dt_s;
  EndWorldStep(model.body_count(), s, in);
  return r;
}

// After a stepped world step: an unstirred pool that stayed still long enough falls asleep.
void MaybeFallAsleep(const FluidParams& p, FluidState& s, const StepResult& r, bool disturbed,
                     double dt_s) {
  const bool still = !disturbed && r.status == FluidStatus::kOk &&
                     r.removed_this_step == 0 && r.emitted_this_step == 0 &&
                     r.max_speed_m_per_s < p.sleep_speed_m_per_s;
  s.quiet_s = still ? s.quiet_s + dt_s : 0.0;
  if (!still || s.quiet_s < p.sleep_after_s - 1e-12) return;
  s.asleep = true;
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.vz.begin(), s.vz.end(), 0.0);
  s.asleep_loads = r.body_loads;
}

// Throws std::invalid_argument naming the first enabled sink's or source's field outside
// its range (fluid.h, Step). Disabled ones are not read, so not checked.
void CheckSinksAndSources(const StepInputs& in) {
  char msg[300];
  const auto fail = [&](const char* what, size_t k, const char* field, const char* value,
                        const char* range) {
    std::snprintf(msg, sizeof msg, "StepInputs.%s[%zu].%s = %s must be %s", what, k, field,
                  value, range);
    throw std::invalid_argument(msg);
  };
  const auto vec = [](const Eigen::Vector3d& v) {
    char b[100];
    std::snprintf(b, sizeof b, "(%g, %g, %g)", v.x(), v.y(), v.z());
    return std::string(b);
  };
  const auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto direction = [](const Eigen::Vector3d& v) { return v.allFinite() && !v.isZero(0.0); };
  for (size_t k = 0; k < in.sinks.size(); ++k) {
    const Sink& sk = in.sinks[k];
    if (!sk.enabled) continue;
    if (!sk.position_W.allFinite())
      fail("sinks", k, "position_W", vec(sk.position_W).c_str(), "finite (m)");
    if (!direction(sk.axis_W))
      fail("sinks", k, "axis_W", vec(sk.axis_W).c_str(), "finite and non-zero");
    if (!positive(sk.mouth_radius_m))
      fail("sinks", k, "mouth_radius_m", num(sk.mouth_radius_m).c_str(), "finite and > 0 (m)");
    if (!positive(sk.capture_radius_m))
      fail("sinks", k, "capture_radius_m", num(sk.capture_radius_m).c_str(), "finite and > 0 (m)");
    if (!non_negative(sk.flow_cap_m3_per_s))
      fail("sinks", k, "flow_cap_m3_per_s", num(sk.flow_cap_m3_per_s).c_str(),
           "finite and >= 0 (m^3/s)");
  }
  for (size_t k = 0; k < in.sources.size(); ++k) {
    const Source& src = in.sources[k];
    if (!src.enabled) continue;
    if (!src.position_W.allFinite())
      fail("sources", k, "position_W", vec(src.position_W).c_str(), "finite (m)");
    if (!direction(src.direction_W))
      fail("sources", k, "direction_W", vec(src.direction_W).c_str(), "finite and non-zero");
    if (!positive(src.radius_m))
      fail("sources", k, "radius_m", num(src.radius_m).c_str(), "finite and > 0 (m)");
    if (!non_negative(src.rate_m3_per_s))
      fail("sources", k, "rate_m3_per_s", num(src.rate_m3_per_s).c_str(), "finite and >= 0 (m^3/s)");
    if (!non_negative(src.speed_m_per_s))
      fail("sources", k, "speed_m_per_s", num(src.speed_m_per_s).c_str(), "finite and >= 0 (m/s)");
  }
}
}  // namespace

StepResult Step(const FluidModel& model, FluidState& state, const StepInputs& inputs) {
  if (!(inputs.dt_s > 0.0))
    throw std::invalid_argument("StepInputs.dt_s must be > 0, got " + std::to_string(inputs.dt_s));
  if (!inputs.bodies.empty() && static_cast<int>(inputs.bodies.size()) != model.body_count())
    throw std::invalid_argument("StepInputs.bodies has " + std::to_string(inputs.bodies.size()) +
                                " poses, the model has " + std::to_string(model.body_count()) +
                                " bodies");
  CheckSinksAndSources(inputs);
  const FluidParams& p = model.params();
  // A stirred pool never sleeps again, so it skips the reach test (a pass over the particles).
  const bool sleeps = p.sleep_speed_m_per_s > 0.0 && !state.stirred;
  const bool disturbed = sleeps && Disturbed(model, state, inputs);  // before the step moves it
  // The first step and relaxation steps count as disturbed but stir nothing.
  if (disturbed && state.has_prev && inputs.gravity_scale == 1.0) state.stirred = true;
  if (sleeps && state.asleep && !disturbed) return HoldStill(model, state, inputs);
  state.asleep = false;
  detail::Solver solver(model, state, inputs);
  StepResult r = solver.Run();
  if (sleeps) MaybeFallAsleep(p, state, r, disturbed, inputs.dt_s);
  return r;
}

}  // namespace ctcr::fluid
