# Terrain Flat: one continuous shallow pool that drains into the larger of its
# two hemispheres as it is sucked.
name: terrain_flat
description: 24 x 16 x 2.5 mm pool with a 13 mm and an 8 mm hemisphere in its floor.
phantom:
  cube_size_mm: 30
  cavities:
    - {shape: rounded_box, center_mm: [0, 0, 0], half_extents_mm: [12, 8, 2.5], rounding_mm: 1.5}
    - {shape: sphere, center_mm: [-5, 0, -2.5], radius_mm: 6.5}
    - {shape: sphere, center_mm: [6.5, 0, -2.5], radius_mm: 4}
liquid_volume_mL: 1.3
placements:
  - {offset_mm: [0, 0, 0], yaw_deg: 0}
  - {offset_mm: [0, 0, 0], yaw_deg: 90}
  - {offset_mm: [0, 0, 0], yaw_deg: 180}
  - {offset_mm: [0, 0, 0], yaw_deg: 270}
trials_per_placement: 2
resolution: default
default_spacing_mm: 0.5
paper_spacing_mm: 0.32
