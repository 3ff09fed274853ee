# Table II with coarse fluid (table2_coarse.yaml) and walls that grip the liquid
# (FluidParams::wall_friction 1, no slip) instead of letting it slide freely:
#   ctcr-suction run experiments/table2_coarse_no_slip.yaml --out out/table2_coarse_no_slip --jobs 2
# Its records are experiments/reference/table2_coarse_1mm/trials_no_slip.csv.
include:
  - table2_coarse.yaml
trial:
  world:
    fluid:
      wall_friction: 1.0
      sleep_speed_m_per_s: 0   # awake throughout: its records predate the sleeping fluid
