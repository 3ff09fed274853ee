# Table II (table2.yaml, 0.5 mm) with the wall film on (fluid/wall_film.h), as bowl_film.yaml
# does for the Bowl: the cavities' walls above the pools start 30 um wet, stranded droplets
# spread into the film, film of 20 um and more is drawn for the camera, and the record's
# film_mL is what the walls still hold at the end (liquid_mL and removed % count the film).
#   ctcr-suction run experiments/table2_film.yaml --out out/table2_film --jobs 2
# Measured 2026-12-18 (experiments/reference/table2_0p5mm/trials_film.csv): Two Spheres
# 99.84% in 22.0 s; Terrain Flat only 87.7% in 100.5 s, a wet floor fools the stall rule.
name: table2_film
include:
  - table2.yaml
trial:
  world:
    film:
      enabled: true
      initial_thickness_um: 30
