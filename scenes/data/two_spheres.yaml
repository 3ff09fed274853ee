# Two Spheres: two separate hemispherical cavities, two liquid regions.
name: two_spheres
description: Two 11 mm hemispheres 14 mm apart (3 mm wall between); 0.25 mL in each.
phantom:
  cube_size_mm: 30
  cavities:
    - {shape: sphere, center_mm: [-7, 0, 0], radius_mm: 5.5}
    - {shape: sphere, center_mm: [7, 0, 0], radius_mm: 5.5}
liquid_volume_mL: 0.5
placements:
  - {offset_mm: [0, 0, 0], yaw_deg: 0}
  - {offset_mm: [0, 0, 0], yaw_deg: 45}
  - {offset_mm: [0, 0, 0], yaw_deg: 90}
  - {offset_mm: [0, 0, 0], yaw_deg: 180}
trials_per_placement: 2
resolution: default
default_spacing_mm: 0.5
paper_spacing_mm: 0.32
