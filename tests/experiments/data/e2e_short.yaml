# Two short closed-loop trials (2 s of sim time) for the determinism test.
name: e2e_short
scenario: two_spheres
placements: [0, 1]
seeds: [3]
trial:
  sim_time_cap_s: 2
  world:
    resolution: spacing
    particle_spacing_mm: 1.0
    fluid:
      dt_max_s: 0.001
