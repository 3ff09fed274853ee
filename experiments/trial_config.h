#pragma once
// Everything a plan says about how one trial runs (world, robot, camera,
// controller, limits). Owned by the lead; it grows as engine/ and
// controller/ land. Loaded from a plan's `trial:` section.

namespace ctcr::experiments {

struct TrialConfig {
  double sim_time_cap_s = 120.0;   ///< s; a trial ends as "timeout" here
  double particle_spacing_mm = 0.5;

  template <class A>
  void Serialize(A& a) {
    a("sim_time_cap_s", sim_time_cap_s, 1.0, 3600.0, "Simulated-time limit of one trial");
    a("particle_spacing_mm", particle_spacing_mm, 0.1, 2.0, "Fluid particle spacing");
  }
};

}  // namespace ctcr::experiments
