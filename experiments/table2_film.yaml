# Table II (table2.yaml, 0.5 mm) with the wall film on (fluid/wall_film.h), as bowl_film.yaml
# does for the Bowl: the cavities' walls above the pools start 30 um wet, stranded droplets
# spread into the film, film of 20 um and more is drawn for the camera, and the record's
# film_mL is what the walls still hold at the end (liquid_mL and removed % count the film).
#   ctcr-suction run experiments/table2_film.yaml --out out/table2_film --jobs 2
name: table2_film
include:
  - table2.yaml
trial:
  world:
    film:
      enabled: true
      initial_thickness_um: 30
