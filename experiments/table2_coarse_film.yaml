# The coarse Table II (table2_coarse.yaml, 1 mm) with the wall film on (fluid/wall_film.h):
# the cavities' walls above the pools start 30 um wet, stranded droplets spread into the
# film, and film of 20 um and more is drawn, so the controller sees it.
#   ctcr-suction run experiments/table2_coarse_film.yaml --out out/table2_coarse_film --jobs 2
# Measured 2026-12-18 (1,029 s wall; 971 s with the controller's newer failed-visit rules): the terrains' trials chase film
# the tip cannot empty, and half of them run into the cap (experiments/README.md).
name: table2_coarse_film
include:
  - table2_coarse.yaml
trial:
  world:
    film:
      enabled: true
      initial_thickness_um: 30
