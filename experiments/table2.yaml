# Table II of the paper: all four scenarios, 32 trials.
#   ctcr-suction run experiments/table2.yaml --out out/table2 --jobs 2
# A `trial:` section here would override each included plan's settings.
include:
  - bowl.yaml
  - two_spheres.yaml
  - terrain_curved.yaml
  - terrain_flat.yaml
