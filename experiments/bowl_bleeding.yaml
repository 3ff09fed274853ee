# A dynamic scene: the Bowl (bowl.yaml) with a bleeding point on its wall, 0.9 mm above
# the pool, pouring 0.02 mL/s down the wall for the first 10 s (0.2 mL on top of the
# 1.5 mL fill). The controller sucks while it bleeds; removed % counts the emitted liquid.
#   ctcr-suction run experiments/bowl_bleeding.yaml --out out/bowl_bleeding --jobs 2
# Its trials keep bowl.yaml's name (bowl-p0-s1, ...; the records' plan is bowl).
include:
  - bowl.yaml
trial:
  world:
    bleeding:
      enabled: true
      position_mm: [8.5, 0.0, -1.0]   # phantom frame: 1.45 mm off the hemisphere's wall
      direction: [-0.3, 0.0, -1.0]    # down the wall, toward the middle
      radius_mm: 0.75
      speed_mm_per_s: 20
      rate_mL_per_s: 0.02
      start_s: 0
      stop_s: 10
