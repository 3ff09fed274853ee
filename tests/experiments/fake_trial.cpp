#include "tests/experiments/fake_trial.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace ctcr::experiments::testing {

TrialRecord FakeTrial(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress,
                      FakeTrialCounter* counter) {
  if (counter) ++counter->calls;
  std::seed_seq seq{static_cast<unsigned>(spec.seed), static_cast<unsigned>(spec.seed >> 32),
                    static_cast<unsigned>(spec.placement),
                    static_cast<unsigned>(spec.scenario.size())};
  std::mt19937_64 rng(seq);
  std::uniform_real_distribution<double> u(0.0, 1.0);

  TrialRecord r;
  r.spec = spec;
  r.liquid_particles = 10000 + static_cast<int>(5000 * u(rng));
  r.liquid_mL = r.liquid_particles * 1e-4;
  const double duration_s = std::min(20.0 + 30.0 * u(rng), config.sim_time_cap_s);
  // The names real records hold (controller::ToString(ControlState)).
  const char* states[] = {"homing", "move_to_liquid", "suction_liquid", "finish_suction"};
  constexpr double kDecisionDtS = 0.2;  // 5 Hz decisions
  constexpr double kWorldDtS = 0.004;   // the world step the step counts are of
  double removed = 0.0;
  for (double t = 0.0; t <= duration_s; t += kDecisionDtS) {
    TimelineSample s;
    s.t_s = t;
    s.step = std::llround(t / kWorldDtS);
    double phase = t / duration_s;
    s.state = states[std::min(3, static_cast<int>(phase * 3.999))];
    removed = std::min(0.999, removed + (phase > 0.3 ? 0.03 * u(rng) : 0.0));
    s.removed_fraction = removed;
    s.p_W_tip_m[0] = 0.01 * std::cos(phase * 6.0 + spec.placement);
    s.p_W_tip_m[1] = 0.01 * std::sin(phase * 6.0);
    s.p_W_tip_m[2] = 0.02 - 0.01 * phase;
    s.min_clearance_m = 0.004 * u(rng) - 0.0003;
    r.timeline.push_back(s);
    r.state_durations_s[s.state] += kDecisionDtS;
    StateWork& work = r.state_work[s.state];
    const int substeps = 200 + static_cast<int>(50 * u(rng));  // 0.8-1 ms sub-steps
    work.fluid_substeps += substeps;
    work.fluid_particle_substeps = work.fluid_particle_substeps.value_or(0) +
                                   std::int64_t(12000.0 * (1.0 - removed)) * substeps;
    work.solver_iterations += 1500;
    work.world_step_wall_s += kDecisionDtS * 5.0 * u(rng);
    work.world_steps = work.world_steps.value_or(0) + std::llround(kDecisionDtS / kWorldDtS);
    if (progress) progress({t, s.state, removed});
  }
  const char* tubes[] = {"inner", "middle", "outer"};
  int events = static_cast<int>(4 * u(rng));
  for (int i = 0; i < events; ++i) {
    CollisionEvent c;
    c.t_start_s = duration_s * u(rng);
    c.t_end_s = c.t_start_s + 0.5 * u(rng);
    c.duration_s = c.t_end_s - c.t_start_s + 0.004;  // one world step more, as the engine counts
    c.max_depth_m = 0.0005 * u(rng);
    c.tube = tubes[static_cast<int>(3 * u(rng)) % 3];
    c.controller_state = states[static_cast<int>(4 * u(rng)) % 4];
    r.collisions.push_back(c);
    r.max_penetration_m = std::max(r.max_penetration_m, c.max_depth_m);
  }
  r.removed_percent = 100.0 * removed;
  r.execution_time_s = r.timeline.back().t_s;
  r.world_steps = r.timeline.back().step;
  r.world_dt_s = kWorldDtS;
  r.actions = static_cast<int>(r.timeline.size()) / 2;
  r.homing_count = 1 + static_cast<int>(2 * u(rng));
  r.ik_table_fallbacks = static_cast<int>(3 * u(rng));
  r.controller_rate_hz = 4.0 + 3.0 * u(rng);
  r.status = duration_s >= config.sim_time_cap_s ? "timeout" : "finished";
  r.reason = r.status == "timeout" ? "sim-time cap" : "Finish Suction confirmed";
  return r;
}

}  // namespace ctcr::experiments::testing
