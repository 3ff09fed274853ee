#pragma once
// ctcr::fluid: a divergence-free SPH solver (DFSPH, Bender and Koschier 2017)
// for millimetre-scale liquid in moving rigid cavities, with a suction sink.
//
// Usage (engine, fixed world dt):
//   FluidModel model(params, {phantom_desc});          // bakes the SDF once
//   FluidState state = MakeState(model, seeded.positions_W);
//   StepInputs in; in.dt_s = 0.004; in.bodies = {pose}; in.capsules = tube; in.sinks = {sink};
//   StepResult r = Step(model, state, in);           // sub-steps with an adaptive CFL dt
//
// Volume convention: every particle holds spacing^3 of liquid, so
// volume_m3 = particles * model.particle_volume_m3(). Mass accounting is exact
// in particles: initial + emitted == present + removed + spilled.
// Particle order changes every sub-step (particles are sorted by grid cell).
// Results are bit-identical for any thread_count.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fluid/boundary.h"
#include "fluid/detail/table.h"
#include "fluid/fluid_params.h"
#include "fluid/sink.h"

namespace ctcr::fluid {

namespace detail {
struct BakedSdf;   // grid of distance and normal in a body frame
struct Workspace;  // scratch arrays and the worker pool
class Solver;      // one world step's sub-steps (detail/solver.h)
/// Copies as empty: a copied state builds its own scratch space lazily.
struct WorkspaceHandle {
  std::unique_ptr<Workspace> ptr;
  WorkspaceHandle();
  ~WorkspaceHandle();
  WorkspaceHandle(const WorkspaceHandle&);
  WorkspaceHandle& operator=(const WorkspaceHandle&);
  WorkspaceHandle(WorkspaceHandle&&) noexcept;
  WorkspaceHandle& operator=(WorkspaceHandle&&) noexcept;
};
}  // namespace detail

/// Fixed data: parameters, kernel constants, baked boundary SDFs.
class FluidModel {
 public:
  /// @throws std::invalid_argument on a bad parameter (names the key), an empty AABB, or a
  /// viscous (or, with surface tension on, capillary) step bound below dt_min_s, which the
  /// sub-step's clamp would override (names the keys and the bound).
  explicit FluidModel(const FluidParams& params, std::vector<RigidBoundaryDesc> bodies = {});
  ~FluidModel();
  FluidModel(FluidModel&&) noexcept;
  FluidModel& operator=(FluidModel&&) noexcept;

  const FluidParams& params() const { return params_; }
  int body_count() const { return static_cast<int>(bodies_.size()); }
  const std::string& body_name(int i) const;
  double particle_volume_m3() const { return params_.particle_volume_m3(); }
  double particle_mass_kg() const { return mass_kg_; }
  double support_radius_m() const { return h_; }

  /// Baked signed distance (m) of body i at a body-frame point, normal (unit, out of the solid).
  double BodyDistance(int i, const Eigen::Vector3d& p_B, Eigen::Vector3d* n_B = nullptr) const;

  /// psi(d), the kernel's integral over the half space beyond a plane at signed distance
  /// d (m) from the particle, unfitted, sampled at d0_m + k step_m: for tests and tools.
  struct VolumeFractionTable {
    const std::vector<double>& psi;
    double d0_m, step_m;
  };
  VolumeFractionTable wall_volume_table() const { return {wall_volume_table_, table_d0_, table_step_}; }

  /// The wall volume fraction psi of body i at a body-frame point (the wall adds rho0 psi
  /// to a particle's density there) and its gradient (1/m, body frame), as the solver's
  /// contacts take them: the fitted flat-wall table at the baked volume distance. Zero,
  /// and a zero gradient, out of the support's reach.
  double WallVolume(int i, const Eigen::Vector3d& p_B, Eigen::Vector3d* grad_B = nullptr) const;
  /// The flat-wall fit (FluidModel constructor): psi_eff(d) = scale psi(d + shift).
  double wall_shift_m() const { return wall_shift_; }
  double wall_scale() const { return wall_scale_; }

 private:
  friend class detail::Solver;
  // Implementation data (read by the solver).
  double h_ = 0.0;        // m, support radius
  double mass_kg_ = 0.0;  // kg per particle (rest density on the lattice)
  std::vector<double> wall_volume_table_;    // boundary volume fraction vs distance
  std::vector<double> wall_volume_slope_;    // its derivative (1/m)
  std::vector<double> wall_cohesion_table_;  // Akinci cohesion kernel over the solid vs distance
  double table_d0_ = 0.0, table_step_ = 0.0;
  // Wall volume psi_eff(d) = wall_scale_ * psi(d + wall_shift_), fitted so the first
  // two lattice layers beside a flat wall sit exactly at rest density.
  double wall_shift_ = 0.0, wall_scale_ = 1.0;
  double hydro_shift_ = 0.0;  // the value-only fit's shift (hydrostatic wall pressure)
  static constexpr int kHydroTableSize = 257;
  std::vector<double> wall_hydro_t_, wall_hydro_n_;  // hydrostatic wall pressure vs distance
  double hydro_step_ = 0.0;
  std::vector<double> wall_friction_t_, wall_friction_n_;  // wall viscosity vs distance (1/m^2)
  /// One of the wall_hydro_* or wall_friction_* tables at shifted distance ds.
  double HydroTable(const std::vector<double>& table, double ds) const {
    return detail::LerpTable(table, (ds + h_) / hydro_step_, detail::TableEnds::kLastInterval);
  }
  // Fixed by the parameters (model.cpp): Akinci coefficients (0 with surface tension off),
  // the wall friction rate per friction-table unit (m^2/s), and the sub-step's viscous and
  // capillary bounds (s).
  double cohesion_gamma_ = 0.0, wall_gamma_ = 0.0, wall_friction_rate_ = 0.0;
  double dt_viscous_s_ = std::numeric_limits<double>::infinity();
  double dt_capillary_s_ = std::numeric_limits<double>::infinity();
  double WallPsi(double d) const;
  /// A wall table (volume, slope or cohesion) at shifted distance ds, linear, its end
  /// values beyond its ends.
  double WallTable(const std::vector<double>& table, double ds) const {
    return detail::LerpTable(table, (ds - table_d0_) / table_step_, detail::TableEnds::kEndValues);
  }
  /// psi and its gradient at shifted volume distance ds, whose gradient is gv.
  double WallVolumeAt(double ds, const Eigen::Vector3d& gv, Eigen::Vector3d* grad) const {
    *grad = wall_scale_ * WallTable(wall_volume_slope_, ds) * gv;
    return wall_scale_ * WallTable(wall_volume_table_, ds);
  }
  /// Adds FluidParams::wall_barrier's volume and gradient at wall distance d, normal n.
  void AddWallBarrier(double d, const Eigen::Vector3d& n, double* psi, Eigen::Vector3d* grad) const;

  FluidParams params_;
  std::vector<std::unique_ptr<detail::BakedSdf>> bodies_;
};

enum class FluidStatus { kOk, kNaN, kBlowup };
const char* ToString(FluidStatus s);

/// Force and torque the liquid exerts on a rigid body, averaged over the world step.
struct BodyLoad {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();  // N m, about the body origin
};

/// Changing data. Positions and velocities are structure-of-arrays, world frame.
struct FluidState {
  std::vector<double> x, y, z;     // m
  std::vector<double> vx, vy, vz;  // m/s
  std::vector<double> pressure_pa; // Pa, last density solve (warm start)
  // Mass of each particle / the lattice mass: below 1 while a sink's capture fades it out
  // (FluidParams::sink_fade_substeps). Empty while no particle is leaving.
  std::vector<double> mass_fraction;
  // kg/m^3, at the start of the last sub-step, one per particle: compacted with the others
  // when a sink removes particles; NaN for one a source emitted in that sub-step. Empty
  // before the first sub-step and after ExchangeParticles changed the particles.
  std::vector<double> density_kg_per_m3;
  double time_s = 0.0;
  int64_t initial_count = 0;       // particles at MakeState
  int64_t emitted_count = 0;       // particles added by sources
  int64_t removed_count = 0;       // particles removed by sinks
  int64_t spilled_count = 0;       // particles that fell off every body (FluidParams::spill_depth_m)
  int64_t step_count = 0;          // world steps taken
  int64_t substep_count = 0;       // fluid sub-steps taken
  int64_t warning_count = 0;       // solves (divergence or density) that ended unconverged
  double last_dt_s = 0.0;          // s, last sub-step
  std::vector<double> sink_budget; // particles, fractional budget per sink
  std::vector<double> source_budget;
  std::vector<int64_t> source_emitted;
  // Poses at the end of the previous world step, for sub-step interpolation.
  std::vector<BoundaryPose> prev_bodies;
  std::vector<Capsule> prev_capsules;
  bool has_prev = false;
  // Sleep (FluidParams::sleep_speed_m_per_s): held still, and for how long it has been slow.
  // A pool that something has stirred since it was made (a body, capsule, sink, source or
  // an exchange of particles) stays awake: its remnants may creep slower than the
  // settled pool's noise, and freezing them changed where they gathered (README).
  bool asleep = false;
  bool stirred = false;
  double quiet_s = 0.0;                 // s
  std::vector<BodyLoad> asleep_loads;   // the loads of the step it fell asleep in
  detail::WorkspaceHandle work;

  int64_t size() const { return static_cast<int64_t>(x.size()); }
  Eigen::Vector3d position(int64_t i) const { return {x[i], y[i], z[i]}; }
  Eigen::Vector3d velocity(int64_t i) const { return {vx[i], vy[i], vz[i]}; }
};

/// A state at rest with these particles (world frame, m).
FluidState MakeState(const FluidModel& model, const std::vector<Eigen::Vector3d>& positions_W);

/// Liquid volume present, m^3 (particles * spacing^3).
double VolumeM3(const FluidModel& model, const FluidState& state);

struct StepInputs {
  double dt_s = 0.004;                 // s, world step to advance (sub-stepped inside)
  std::vector<BoundaryPose> bodies;    // one per model body (end of step); empty = identity, at rest
  std::vector<Capsule> capsules;       // end-of-step capsules, replaced every step
  std::vector<Sink> sinks;
  std::vector<Source> sources;
  double gravity_scale = 1.0;          // 0 while relaxing a seeded state
};

struct StepResult {
  FluidStatus status = FluidStatus::kOk;
  std::string message;
  int64_t particles = 0;
  int64_t removed_this_step = 0;
  int64_t removed_total = 0;
  int64_t spilled_this_step = 0;       // fell off every body (FluidParams::spill_depth_m)
  int64_t emitted_this_step = 0;
  int substeps = 0;
  int64_t particle_substeps = 0;       // particles summed over sub-steps (each at its start)
  double mean_dt_s = 0.0;              // s, over this step's sub-steps
  double min_dt_s = 0.0;               // s
  double mean_density_error = 0.0;     // mean max(rho - rho0, 0) / rho0, last sub-step (leaving: 0)
  double max_density_error = 0.0;      // max (rho - rho0) / rho0 over compressed, not leaving particles
  double max_speed_m_per_s = 0.0;
  int solver_iterations = 0;           // density + divergence, summed over sub-steps
  int divergence_iterations = 0;       // of those, the divergence solves'
  // Solves, divergence and density counted apart, that ended above their tolerance
  // (at the iteration cap, or on a breakdown); a solve that converges on its last
  // allowed iteration is not one.
  int max_solver_iterations_hit = 0;
  // Particle-sub-steps in which the wall clearance (FluidParams::wall_clearance_factor)
  // moved a particle: the liquid that rests on the projection rather than on the wall
  // pressure. The solve does not see that move, so its share bounds the sub-step
  // (fluid/README.md, Known defects).
  int64_t wall_projections = 0;
  std::vector<BodyLoad> body_loads;    // one per model body
  BodyLoad capsule_load;               // summed over all capsules
  bool asleep = false;  // held still, no sub-steps (FluidParams::sleep_speed_m_per_s)
};

/// Removes the particles flagged in `remove` (size() entries, or empty: none) and appends
/// particles at rest at add_W, keeping every per-particle column consistent. The
/// counters are the caller's (the wall film counts its own exchange).
void ExchangeParticles(FluidState& state, const std::vector<char>& remove,
                       const std::vector<Eigen::Vector3d>& add_W);

/// Relaxes a freshly seeded state without gravity: `steps` sub-steps of dt_s,
/// velocities zeroed after each, so corner over-density from the lattice is
/// removed before the trial starts. Time and counters are reset afterwards.
/// @throws std::runtime_error with the step's message if a step ends in NaN or a blow-up.
void RelaxSeededState(const FluidModel& model, FluidState& state, int steps = 20,
                      double dt_s = 5.0e-4, const std::vector<BoundaryPose>& bodies = {});

/// Advances the state by inputs.dt_s. Never throws on numerical trouble: a
/// NaN or a blow-up stops sub-stepping and is reported in the result. A sleeping
/// state (FluidParams::sleep_speed_m_per_s) only advances its time.
/// @throws std::invalid_argument if inputs.bodies has the wrong size, dt_s <= 0, or an
/// enabled sink or source has a field outside its range (the message names it and the
/// range): a sink's position_W not finite, axis_W zero or not finite, mouth_radius_m or
/// capture_radius_m not finite and > 0, flow_cap_m3_per_s not finite and >= 0; a source's
/// position_W not finite, direction_W zero or not finite, radius_m not finite and > 0,
/// rate_m3_per_s or speed_m_per_s not finite and >= 0. Disabled ones are not read.
StepResult Step(const FluidModel& model, FluidState& state, const StepInputs& inputs);

}  // namespace ctcr::fluid
