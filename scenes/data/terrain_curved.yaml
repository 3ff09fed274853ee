# Terrain Curved: a deep curved basin, initially filled; as it empties the rest
# pools in two hemispheres of different depths.
name: terrain_curved
description: 26 x 26 mm basin with 7 mm curved walls and two hemispheres of different depth.
phantom:
  cube_size_mm: 30
  cavities:
    - {shape: rounded_box, center_mm: [0, 0, 0], half_extents_mm: [13, 13, 9], rounding_mm: 7}
    - {shape: sphere, center_mm: [-4.5, 0, -9], radius_mm: 5}
    - {shape: sphere, center_mm: [5, 0, -9], radius_mm: 3.5}
liquid_volume_mL: 4.6
placements:
  - {offset_mm: [0, 0, 0], yaw_deg: 0}
  - {offset_mm: [0, 0, 0], yaw_deg: 90}
  - {offset_mm: [0, 0, 0], yaw_deg: 180}
  - {offset_mm: [0, 0, 0], yaw_deg: 270}
trials_per_placement: 2
resolution: default
default_spacing_mm: 0.5
paper_spacing_mm: 0.32
