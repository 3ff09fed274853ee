# Table II, all 32 trials, with coarse fluid: 1 mm particles (8x fewer than the
# 0.5 mm default), which a 2-core machine runs in well under an hour:
#   ctcr-suction run experiments/table2_coarse.yaml --out out/table2_coarse --jobs 2
# Each scenario keeps its own sim-time cap. Settings here override every
# included plan's `trial:` section.
include:
  - table2.yaml
trial:
  world:
    resolution: spacing
    particle_spacing_mm: 1.0
