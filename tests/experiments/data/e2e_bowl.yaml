# The default suite's closed-loop trial: Bowl, coarse fluid (1 mm particles,
# 1500 of them), one placement and seed. Must finish with at least 99.9% removed
# (test_closed_loop.py: it removes all and finishes at 10.2 s).
name: e2e_bowl
scenario: bowl
placements: [0]
seeds: [1]
trial:
  sim_time_cap_s: 25
  world:
    resolution: spacing
    particle_spacing_mm: 1.0
    fluid:
      dt_max_s: 0.001
