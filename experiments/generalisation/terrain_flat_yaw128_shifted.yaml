# Generalisation (issue 39): terrain_flat turned 128 deg and shifted by (2, -1.5) mm from its
# placement 0: an angle and an offset that no plan of the paper's has.
name: terrain_flat_yaw128_shifted
scenario: terrain_flat
placements: [0]
seeds: [1, 2]
trial:
  placement_yaw_deg: 128
  placement_offset_mm: [2, -1.5]
