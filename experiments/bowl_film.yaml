# The Bowl (bowl.yaml) with the wall film on (fluid/wall_film.h): its walls above the pool
# start wet, 30 um of blood (the phantom wetted as it was filled), and drain into the pool
# as Jeffreys' film; droplets stranded on the walls spread into the film. Film 20 um and
# thicker is drawn, so the camera sees a wet wall. liquid_mL and removed % count the film
# (the initial film comes on top of the 1.5 mL fill); the record's film_mL is what the
# walls still hold at the end.
#   ctcr-suction run experiments/bowl_film.yaml --out out/bowl_film --jobs 2
# Its trials keep bowl.yaml's name (bowl-p0-s1, ...; the records' plan is bowl).
include:
  - bowl.yaml
trial:
  world:
    # Awake throughout: these records predate the world's sleeping fluid (engine's
    # SleepsWhenStill), and the film with sleep was tried on one trial only.
    fluid:
      sleep_speed_m_per_s: 0
    film:
      enabled: true
      initial_thickness_um: 30
