# Terrain Flat: one pool that drains into a larger hemisphere; rotated 0, 90, 180, 270 deg
# (paper.md, "Trials"). 8 trials: every placement x 2 seeds, as in Table II.
# Placement k is the scenario's k-th placement as scenes/ defines it.
name: terrain_flat
scenario: terrain_flat
placements: [0, 1, 2, 3]
seeds: [1, 2]
trial:
  sim_time_cap_s: 150   # s; the paper's slowest trials stay well below this
