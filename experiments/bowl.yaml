# Bowl: one hemispherical cavity, liquid in one region; 4 positions relative to robot and camera
# (paper.md, "Trials"). 8 trials: every placement x 2 seeds, as in Table II.
# Placement k is the scenario's k-th placement as scenes/ defines it.
name: bowl
scenario: bowl
placements: [0, 1, 2, 3]
seeds: [1, 2]
trial:
  sim_time_cap_s: 120   # s; the paper's slowest trials stay well below this
