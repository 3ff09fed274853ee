# Table II (table2.yaml, 0.5 mm) with the fluid's sleep on (FluidParams::sleep_speed_m_per_s,
# fluid/README.md): a pool whose fastest particle stays under 20 mm/s for 0.1 s, with the
# tube, the sink's draw and any source out of reach, is held still until one comes near.
# A settled pool jitters at 3-9 mm/s. It is off in table2.yaml because every reference
# record is without it.
#   ctcr-suction run experiments/table2_sleep.yaml --out out/table2_sleep --jobs 2
name: table2_sleep
include:
  - table2.yaml
trial:
  world:
    fluid:
      sleep_speed_m_per_s: 0.02
