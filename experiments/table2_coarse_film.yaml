# The coarse Table II (table2_coarse.yaml, 1 mm) with the wall film on (fluid/wall_film.h):
# the cavities' walls above the pools start 30 um wet, stranded droplets spread into the
# film, and film of 20 um and more is drawn, so the controller sees it.
#   ctcr-suction run experiments/table2_coarse_film.yaml --out out/table2_coarse_film --jobs 2
# The blood target is the centre of a region's lowest pool, as in table2_film.yaml.
# Measured 2026-12-18 (experiments/README.md): the terrains' trials chase film the tip cannot
# empty; Terrain Flat 99.36% with 5 of 8 at the cap, Terrain Curved 99.89% with 1.
include:
  - table2_coarse.yaml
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
      target_point: lowest   # a wet wall or floor is as red as the pool (controller/README.md)
