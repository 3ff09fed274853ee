#pragma once
// One trial: the contract between the runner (experiments/runner*) and the
// closed-loop simulation (experiments/trial.cpp, which wires engine/ and
// controller/ together). The runner sees only these types.

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ctcr::experiments {

/// Which trial of a plan to run.
struct TrialSpec {
  std::string plan_name;     ///< plan file stem, e.g. "bowl"
  std::string scenario;      ///< "bowl", "two_spheres", "terrain_flat", "terrain_curved"
  int placement = 0;         ///< index into the scenario's placements
  std::uint64_t seed = 0;    ///< every random draw of the trial comes from this
  std::string trial_id;      ///< unique within a plan, e.g. "bowl-p0-s1"
};

/// One contact episode between the tube body and the phantom.
struct CollisionEvent {
  double t_start_s = 0.0;        ///< s, the first world step in contact
  double t_end_s = 0.0;          ///< s, the last world step in contact
  double max_depth_m = 0.0;
  std::string tube;              ///< "inner", "middle" or "outer"
  std::string controller_state;  ///< state when the contact started
  /// s, the steps in contact times the world step (engine::ContactEvent): a one-step touch
  /// lasts dt, not t_end - t_start = 0. Records before it: from their world dt_s.
  std::optional<double> duration_s = std::nullopt;
  /// N, the largest contact force on the tube in one step, and N s, its impulse over the
  /// episode (engine::ContactEvent). Empty in records before contact forces.
  std::optional<double> peak_force_N = std::nullopt;
  std::optional<double> impulse_N_s = std::nullopt;
  /// The first and last world steps in contact, as the steps taken when they ended
  /// (t_start_s = start_step x the world step). Empty in records before the count.
  std::optional<std::int64_t> start_step = std::nullopt, end_step = std::nullopt;
};

/// A contact's duration: duration_s, else (an event built without it) t_end - t_start.
inline double ContactSeconds(const CollisionEvent& c) {
  return c.duration_s.value_or(c.t_end_s - c.t_start_s);
}

/// A sample of the trial's course, at the controller's decision times.
struct TimelineSample {
  double t_s = 0.0;              ///< s, step x the world step (where step is recorded)
  std::int64_t step = -1;        ///< world steps before the frame; -1: not recorded
  std::string state;
  double removed_fraction = 0.0;
  double p_W_tip_m[3] = {0.0, 0.0, 0.0};
  double min_clearance_m = 0.0;  ///< tube-phantom clearance (<0 when penetrating)
  /// What the controller saw in the frame: the liquid's pixels (given-up places included)
  /// and those in the window around the tip. -1: not recorded (records before them).
  int liquid_px = -1;
  int liquid_px_around_tip = -1;
  std::string decision;          ///< the controller's reason for this frame's command
  /// N, the magnitudes of the contact forces on the tube summed; -1: not recorded.
  double contact_force_N = -1.0;
};

/// The outcome of one trial (DESIGN.md step 6).
/// The world's work while the controller was in one state: the fluid's sub-steps
/// and solver iterations set a trial's cost (fluid/README.md, "Benchmark").
struct StateWork {
  std::int64_t fluid_substeps = 0;
  /// Particles summed over sub-steps: the work. Empty in records written before the count.
  std::optional<std::int64_t> fluid_particle_substeps = 0;
  std::int64_t solver_iterations = 0;  ///< density + divergence, summed over sub-steps
  double fluid_asleep_s = 0.0;         ///< simulated s the fluid was held still (asleep)
  double world_step_wall_s = 0.0;      ///< wall-clock time in World::Step (not deterministic)
  /// World steps in the state: its simulated time in steps (state_durations_s is this
  /// times the world step). Empty in records written before the count.
  std::optional<std::int64_t> world_steps;

  /// Adds another's counts; a particle or step count adds only where `o` has one.
  StateWork& operator+=(const StateWork& o) {
    fluid_substeps += o.fluid_substeps;
    if (o.world_steps) world_steps = world_steps.value_or(0) + *o.world_steps;
    if (o.fluid_particle_substeps)
      fluid_particle_substeps = fluid_particle_substeps.value_or(0) + *o.fluid_particle_substeps;
    solver_iterations += o.solver_iterations;
    fluid_asleep_s += o.fluid_asleep_s;
    world_step_wall_s += o.world_step_wall_s;
    return *this;
  }
};

/// Numerical trouble a trial ran through, each 0 in a clean one: where what was simulated
/// or commanded rests on a fallback, not on a converged computation.
struct TrialWarnings {
  std::int64_t world_fk_failures = 0;  ///< world steps whose FK did not converge (the tube kept its last pose)
  std::int64_t fluid_unconverged_solves = 0;  ///< fluid pressure / divergence solves left above tolerance
  int controller_fk_failures = 0;      ///< controller cycles whose FK of the joint readings did not converge
  int ik_failures = 0;                 ///< IK solves that did not converge (the closest joints were commanded)

  bool any() const {
    return world_fk_failures > 0 || fluid_unconverged_solves > 0 || controller_fk_failures > 0 ||
           ik_failures > 0;
  }
  TrialWarnings& operator+=(const TrialWarnings& o) {
    world_fk_failures += o.world_fk_failures;
    fluid_unconverged_solves += o.fluid_unconverged_solves;
    controller_fk_failures += o.controller_fk_failures;
    ik_failures += o.ik_failures;
    return *this;
  }
};

struct TrialRecord {
  TrialSpec spec;
  std::string status = "failed";  ///< "finished", "timeout" or "failed"
  std::string reason;             ///< why it ended (or failed)
  int liquid_particles = 0;       ///< the fill plus what a bleeding point added
  double liquid_mL = 0.0;         ///< the same in mL, and the wall film's initial volume
  double removed_percent = 0.0;   ///< of liquid_mL (the film the sink drew counts)
  /// Liquid left as wall film at the end, mL (its share of liquid_mL); only with the film on.
  std::optional<double> film_mL;
  /// Liquid that splashed out of the phantom and fell off it, mL (fluid::FluidParams::
  /// spill_depth_m): not removed, and no longer in the phantom. Empty in records before it.
  std::optional<double> spilled_mL;
  double execution_time_s = 0.0;  ///< simulated time to Finish Suction (or the cap)
  /// The same as world steps: simulated time is counted in steps of world_dt_s, and
  /// execution_time_s = StepsToSeconds(world_steps, world_dt_s), not a sum of dt
  /// (15.135999999998777 s became 15.136 s). Both empty in records before the count.
  std::optional<std::int64_t> world_steps;
  std::optional<double> world_dt_s;
  int actions = 0;                ///< commands issued by the decision unit
  int homing_count = 0;
  int ik_table_fallbacks = 0;
  double max_penetration_m = 0.0;
  /// N, the largest contact force on the tube in any world step; empty in records
  /// before contact forces.
  std::optional<double> max_contact_force_N;
  /// World steps in which the actuators stalled against the phantom (engine::World).
  std::optional<std::int64_t> actuator_stalls;
  /// Liquid removed as the phantom mount's virtual load cell weighs it, g: its mean over a
  /// window closing a lead before the sink first removes a particle, less its mean over
  /// the trial's last window, over g (load_cell_scale.h). Empty in records before it.
  std::optional<double> load_cell_removed_g;
  /// The sink's count beside it: removed particles (and film) times the particle mass, g.
  std::optional<double> sink_removed_g;
  double controller_rate_hz = 0.0;  ///< measured wall-clock rate of one controller cycle
  std::map<std::string, double> state_durations_s;
  std::map<std::string, StateWork> state_work;  ///< per controller state, as state_durations_s
  std::optional<TrialWarnings> warnings;  ///< empty in records written before them
  /// The faults of `trial: faults:` the trial ran through, by kind (experiments/faults.h,
  /// FaultCounts), in camera frames; empty when none was on.
  std::map<std::string, std::int64_t> faults;
  /// What it ran on, set by the runner: the scenario file's content hash
  /// (scenes::ScenarioContentHash) and the build (BuildIdentity, runner.h). Empty in
  /// records written before them.
  std::string scene_hash;
  std::string build;
  std::vector<CollisionEvent> collisions;
  std::vector<TimelineSample> timeline;
};

/// Simulated seconds of `steps` world steps of `dt_s`: steps over the step rate where that
/// is a whole number of Hz (475 steps of 4 ms are 1.9 s, where 475 x 0.004 gives
/// 1.9000000000000001), else steps x dt_s.
inline double StepsToSeconds(std::int64_t steps, double dt_s) {
  const double rate_hz = 1.0 / dt_s;
  const double whole_hz = std::round(rate_hz);
  constexpr double kWholeRel = 1e-9;  // 1 / 0.004 is 250 to within rounding
  return std::abs(rate_hz - whole_hz) <= kWholeRel * rate_hz ? double(steps) / whole_hz
                                                             : double(steps) * dt_s;
}

/// Live progress for the runner's display.
struct Progress {
  double sim_time_s = 0.0;
  std::string state;
  double removed_fraction = 0.0;
};
using ProgressFn = std::function<void(const Progress&)>;

}  // namespace ctcr::experiments
