# Bowl: one hemispherical cavity, liquid in one region (paper, Table II/III).
name: bowl
description: One 20 mm hemisphere; 1.5 mL fills it to about 1.9 mm below the rim.
phantom:
  cube_size_mm: 30
  cavities:
    - {shape: sphere, center_mm: [0, 0, 0], radius_mm: 10}
liquid_volume_mL: 1.5
# Four positions relative to robot and camera (the paper's "4 positions").
placements:
  - {offset_mm: [3, 3, 0], yaw_deg: 0}
  - {offset_mm: [3, -3, 0], yaw_deg: 0}
  - {offset_mm: [-3, 3, 0], yaw_deg: 0}
  - {offset_mm: [-3, -3, 0], yaw_deg: 0}
trials_per_placement: 2
resolution: default
default_spacing_mm: 0.5
paper_spacing_mm: 0.32
