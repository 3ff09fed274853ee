# Placements that no other plan has (issue 39): each scenario turned by 37 deg, and turned
# by 128 deg and shifted (2, -1.5) mm, seeds 1 and 2, at the default 0.5 mm; 16 trials.
# Every trial must finish with >= 99.9% removed (the `slow` test test_generalisation; its
# coarse Terrain Flat case is in the default suite, tests/experiments/data/).
include:
  - generalisation/bowl_yaw37.yaml
  - generalisation/bowl_yaw128_shifted.yaml
  - generalisation/two_spheres_yaw37.yaml
  - generalisation/two_spheres_yaw128_shifted.yaml
  - generalisation/terrain_flat_yaw37.yaml
  - generalisation/terrain_flat_yaw128_shifted.yaml
  - generalisation/terrain_curved_yaw37.yaml
  - generalisation/terrain_curved_yaw128_shifted.yaml
trial:
  sim_time_cap_s: 150
