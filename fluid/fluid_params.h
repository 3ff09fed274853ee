#pragma once
// Physical and numerical parameters of the particle fluid (ctcr::fluid).
// SI units everywhere. Serialize lists every field once for the YAML layer
// (tools/config/config.h); this header includes no YAML code.

#include <array>
#include <string>

namespace ctcr::fluid {

struct FluidParams {
  double rest_density_kg_per_m3 = 1060.0;   // kg/m^3 (blood)
  double dynamic_viscosity_pa_s = 3.5e-3;   // Pa s (blood); nu = mu / rho
  double particle_spacing_m = 5.0e-4;       // m; particle volume = spacing^3 (see fluid.h)
  double support_factor = 2.0;              // kernel support radius h = factor * spacing
  double surface_tension_n_per_m = 0.056;   // N/m (blood); Akinci 2013 cohesion + curvature
  // The wall's pull on the liquid as a fraction of the liquid's own cohesion (the Akinci
  // cohesion kernel integrated over the solid). A free drop on a floor settles at a contact
  // angle of about 178, 130, 110 and 83 deg for 0.25, 0.5, 0.75 and 1, and spreads into a film
  // at 1.5 (drop_probe --mode sessile, README). Acts only with surface tension on.
  double adhesion = 1.0;
  // Off by default. The Akinci forces are mapped from sigma (Kirkwood-Buff, calibrated on a
  // free drop's Rayleigh frequency: 0.84-1.20x sigma over R 3-5 mm at 0.5 mm, README).
  // On, they bound the sub-step by the capillary step (0.5 ms for blood at 0.5 mm) and
  // cost about 4x the wall time. Also off because every reference record is without it.
  bool surface_tension_enabled = false;
  double cfl_number = 0.4;                  // dt <= cfl * spacing / max speed
  double dt_min_s = 1.0e-5;                 // s, lower bound of the adaptive step
  double dt_max_s = 1.0e-3;                 // s, upper bound (2 ms leaves 22% density errors in the Bowl, README)
  double density_tolerance = 1.0e-4;        // mean relative compression the pressure solve accepts
  double divergence_tolerance = 1.0e-3;     // mean relative compression rate * dt accepted
  int max_solver_iterations = 50;           // per pressure / divergence solve
  int min_solver_iterations = 1;            // 2 ran 11% more iterations for the same density errors (README)
  int thread_count = 2;                     // worker threads (results do not depend on it)
  // A sub-step over fewer particles runs on the calling thread alone: there, handing each
  // of its ~70 loops to the workers costs more than their share of the work. A 1 mm Bowl
  // trial (1,500 particles) spent 15% longer in its world steps on 2 threads than on 1;
  // a 0.5 mm Two Spheres trial (4,000) 30% less (README). 0: always thread_count.
  int min_particles_for_threads = 2048;
  // Sleep, as Bullet deactivates a body: a pool whose fastest particle has stayed under
  // this speed for sleep_after_s, with no capsule, sink or source in reach and its bodies
  // at rest, is held still (velocities zero, no sub-steps) until one of them comes within
  // two support radii of its box. A settled Bowl pool jitters at 3-9 mm/s (README). Once
  // woken it stays awake: the seeded pool sleeps until the tube first comes near.
  // 0 = never (this library's default; a world's fluid sleeps, engine/world_config.h).
  double sleep_speed_m_per_s = 0.0;
  double sleep_after_s = 0.1;
  std::array<double, 3> gravity_m_per_s2 = {0.0, 0.0, -9.81};  // m/s^2, world frame
  double blowup_speed_m_per_s = 50.0;       // m/s; a faster particle flags status blowup
  // A particle this far past the lowest corner of every body's box (along gravity) has
  // fallen off the phantom and leaves as spilled (FluidState::spilled_count): a splash
  // that leaves the cavity falls to the table. Simulated on, its free fall would bound
  // every later sub-step by CFL and end as a blow-up (README).
  double spill_depth_m = 0.01;
  // Particles are kept >= factor * spacing off walls. 0.15 (was 0.25): the projection held
  // the first layer where the wall pressure should; Bowl at 1 ms 1.9% -> 0.38% max error (README).
  double wall_clearance_factor = 0.15;
  // Wall pressure q_i rho0 grad psi times this: 1 = Akinci 2012 (symmetric, CG), 2 = mirrored
  // (p_b = p_i). 1.5: Bowl at 1 ms 1.9% max density error (1: 6.5%); >= 1.7 feeds a wall
  // circulation in a narrow column (README). Not 1: solved by GMRES.
  double wall_pressure_factor = 1.5;
  // Walls' viscous grip: the Morris viscosity against the wall's mirrored velocity
  // (Adami 2012) times this. 0 = free slip (the reference tables' walls), 1 = no slip.
  // Not 1 by default: at 0.5 mm no-slip terrains drain too slowly for the controller
  // (Terrain Flat trials time out or give up with 11-14% left; README).
  double wall_friction = 0.0;
  // Wall volume slope at the first lattice layer / its missing density gradient;
  // 0 = value-only fit (README).
  double wall_slope_ratio = 0.0;
  // A soft barrier in the wall volume: psi += wall_barrier u^2 with u = (r - d) / r below
  // r = 1.5 clearances of the wall distance d, so that the density solve, not the
  // clearance projection, holds the wall layer off the wall. 0 = off (the reference
  // tables'). 0.03 passes every fluid physics test and cuts the wall projections 3-11x;
  // 0.05 and up leave a pool at rest bouncing on it (fluid/MEASUREMENTS.md, 2026-12-22 07:15).
  double wall_barrier = 0.0;
  // Sub-steps over which a particle the sink captures leaves: its mass falls by 1 / this
  // per sub-step, so the liquid closes over the mouth gradually. Removing it whole leaves
  // a hole the head fills with a jolt (README: the suction probe needs 14.4 density +
  // divergence iterations per sub-step whole, 11.1 over 4, and its worst density error
  // falls from 10% to 3.8%). 1 = whole, at once. Over 4, particles that hold no pressure
  // that long crowd their neighbours (8: 5.0%), and the capture zone starves by 12.
  int sink_fade_substeps = 4;

  double kinematic_viscosity() const { return dynamic_viscosity_pa_s / rest_density_kg_per_m3; }
  double support_radius() const { return support_factor * particle_spacing_m; }
  double particle_volume_m3() const {
    return particle_spacing_m * particle_spacing_m * particle_spacing_m;
  }

  template <class A>
  void Serialize(A& a) {
    a("rest_density_kg_per_m3", rest_density_kg_per_m3, 1.0, 2.0e4, "Rest density of the liquid");
    a("dynamic_viscosity_pa_s", dynamic_viscosity_pa_s, 0.0, 10.0, "Dynamic viscosity");
    a("particle_spacing_m", particle_spacing_m, 1.0e-5, 1.0, "Lattice spacing; particle volume = spacing^3");
    a("support_factor", support_factor, 1.5, 4.0, "Kernel support radius / spacing");
    a("surface_tension_n_per_m", surface_tension_n_per_m, 0.0, 1.0, "Surface tension (Akinci 2013 cohesion)");
    a("adhesion", adhesion, 0.0, 10.0, "Wall pull / the liquid's own cohesion (1: contact angle ~83 deg; 1.5: a film)");
    a("surface_tension_enabled", surface_tension_enabled, "Apply cohesion, curvature and adhesion (bounds the sub-step by the capillary step)");
    a("cfl_number", cfl_number, 0.01, 1.0, "CFL number of the adaptive time step");
    a("dt_min_s", dt_min_s, 1.0e-8, 1.0, "Smallest fluid sub-step");
    a("dt_max_s", dt_max_s, 1.0e-7, 1.0, "Largest fluid sub-step");
    a("density_tolerance", density_tolerance, 1.0e-6, 0.1, "Mean relative compression accepted by the pressure solve");
    a("divergence_tolerance", divergence_tolerance, 1.0e-6, 0.1, "Mean relative compression per step accepted by the divergence solve");
    a("max_solver_iterations", max_solver_iterations, 1, 10000, "Iteration cap of each solve");
    a("min_solver_iterations", min_solver_iterations, 1, 100, "Iterations each solve runs at least");
    a("thread_count", thread_count, 1, 256, "Worker threads; results are bit-identical for any count");
    a("min_particles_for_threads", min_particles_for_threads, 0, 1000000000,
      "Sub-steps over fewer particles run on one thread (0 = always thread_count)");
    a("sleep_speed_m_per_s", sleep_speed_m_per_s, 0.0, 1.0,
      "A pool slower than this, with nothing in reach, is held still (0 = never)");
    a("sleep_after_s", sleep_after_s, 0.0, 100.0,
      "How long a pool stays that slow before it sleeps");
    a("gravity_m_per_s2", gravity_m_per_s2, -1.0e3, 1.0e3, "Gravity in the world frame");
    a("blowup_speed_m_per_s", blowup_speed_m_per_s, 1.0e-3, 1.0e6, "Speed that flags a blow-up");
    a("spill_depth_m", spill_depth_m, 0.0, 10.0,
      "How far below every body's box a falling particle leaves as spilled");
    a("wall_clearance_factor", wall_clearance_factor, 0.0, 1.0, "Minimum wall distance / spacing");
    a("wall_slope_ratio", wall_slope_ratio, 0.0, 4.0, "Wall volume slope at the first layer / its missing density gradient (0 = off)");
    a("wall_barrier", wall_barrier, 0.0, 1.0, "Wall volume a barrier adds at the wall, fading out at 1.5 clearances (0 = off)");
    a("wall_friction", wall_friction, 0.0, 1.0, "Wall viscosity / no slip (0 = free slip, 1 = no slip)");
    a("wall_pressure_factor", wall_pressure_factor, 0.0, 4.0, "Wall pressure / Akinci 2012 (2 = mirrored)");
    a("sink_fade_substeps", sink_fade_substeps, 1, 1000,
      "Sub-steps over which a captured particle's mass fades out (1 = removed at once)");
  }

  /// Empty when consistent, else a message naming the keys.
  std::string Check() const {
    if (dt_min_s > dt_max_s) return "dt_min_s must not exceed dt_max_s";
    if (min_solver_iterations > max_solver_iterations)
      return "min_solver_iterations must not exceed max_solver_iterations";
    return "";
  }
};

/// Blood: 1060 kg/m^3, 3.5 mPa s, 0.056 N/m.
inline FluidParams BloodParams() { return FluidParams{}; }

/// Water at 20 C: 998 kg/m^3, 1.0 mPa s, 0.072 N/m.
inline FluidParams WaterParams() {
  FluidParams p;
  p.rest_density_kg_per_m3 = 998.0;
  p.dynamic_viscosity_pa_s = 1.0e-3;
  p.surface_tension_n_per_m = 0.072;
  return p;
}

}  // namespace ctcr::fluid
