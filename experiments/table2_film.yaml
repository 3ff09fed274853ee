# Table II (table2.yaml, 0.5 mm) with the wall film on (fluid/wall_film.h), as bowl_film.yaml
# does for the Bowl: the cavities' walls above the pools start 30 um wet, stranded droplets
# spread into the film, film of 20 um and more is drawn for the camera, and the record's
# film_mL is what the walls still hold at the end (liquid_mL and removed % count the film).
# The controller is set for wet floors (controller/README.md, "Wet floors"): the target is
# the centre of a region's lowest pool, not of the region (a drained floor stays red and
# joins pools into one region whose centre lies on the floor).
#   ctcr-suction run experiments/table2_film.yaml --out out/table2_film --jobs 2
# Stalled holds that drained nothing are lifted (the tip was buried in the floor), and
# three visits in a row that leave the liquid seen from home no smaller end the suction
# (film patches the tip cannot empty).
# Measured 2026-12-18 and -22 (experiments/reference/table2_0p5mm/trials_film.csv, README there):
# Two Spheres 99.82% in 25.5 s; Terrain Flat 97.2% in 107.7 s (94.2% in 119.6 s with
# `lowest` alone, 87.7% with the centroid); Terrain Curved 98.9% in 114.3 s.
include:
  - table2.yaml
trial:
  world:
    # Awake throughout: these records predate the world's sleeping fluid (engine's
    # SleepsWhenStill), and the film with sleep was tried on one trial only.
    fluid:
      sleep_speed_m_per_s: 0
    film:
      enabled: true
      initial_thickness_um: 30
  controller:
    blood:
      target_point: lowest
    decision:
      stall_lifts: 5                  # a stalled hold lifts 0.5 mm (up to 5 times) and stays there
      max_visits_without_progress: 3  # film patches the tip cannot empty end the suction
