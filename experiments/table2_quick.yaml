# Table II at a cheaper setting, for `make run` on a small machine: the same
# scenarios with coarse fluid (1 mm particles, 8x fewer than the 0.5 mm
# default) and a shorter cap. Settings here override every included plan's
# `trial:` section.
name: table2_quick
include:
  - table2.yaml
trial:
  sim_time_cap_s: 30         # s
  world:
    resolution: spacing
    particle_spacing_mm: 1.0
    fluid:
      dt_max_s: 0.001        # s; stable at 1 mm spacing (0.5 ms is needed at 0.5 mm)
