# The default suite's generalisation trial (issue 39): Terrain Flat, the scenario of the
# issue's loop, turned 37 deg from its placement 0 (no plan of the paper's has that
# angle), coarse fluid (1 mm particles). Must finish with >= 99.9% removed.
name: e2e_generalisation
scenario: terrain_flat
placements: [0]
seeds: [1]
trial:
  sim_time_cap_s: 150
  placement_yaw_deg: 37
  world:
    resolution: spacing
    particle_spacing_mm: 1.0
