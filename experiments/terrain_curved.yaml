# Terrain Curved: initially filled, empties into two hemispheres; rotated 0, 90, 180, 270 deg
# (paper.md, "Trials"). 8 trials: every placement x 2 seeds, as in Table II.
# Placement k is the scenario's k-th placement as scenes/ defines it.
name: terrain_curved
scenario: terrain_curved
placements: [0, 1, 2, 3]
seeds: [1, 2]
trial:
  sim_time_cap_s: 180   # s; the paper's slowest trials stay well below this
