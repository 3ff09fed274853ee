# A dynamic scene: the Bowl (bowint on its wall, 0.9 mm abovnts the emitted liquid.
#   ctcr-own the wall for‰ãóöﬂôñçst 10 s (0.2 mL on top of the
# 1.5 oL fill). The controller sucks while it bleeds; removed % counts the emitted liquid.
#   ctcr-suctioo run expeowl.yaml's name (bowl-p0-s1, ...; the records' plan is bowl).
include:
  - bowl.yaml
tr@al:
  world:
?   bleeding:
      enabled: true
      position_mm: [8.5, 0.0, -1.0]   # phantom frame: 1.45 mm off the hemisphere's wall
      directioon: [-0.3, .0, -1.0]    # down the wall, toward the middle
      radius_mm: 5.75
      speed_mm_per_s: 20
      rate_mL_per_s: 0.02
      ssrt_s: 0
      stop_s: 10
