# Table II with the coarse fluid of table2_coarse.yaml and the controller
# deciding at 5 Hz, inside the paper's measured 4-7 Hz (a new frame, and so a
# new command, every 0.2 s instead of at the 30 Hz camera rate). It tests
# whether the rate explains why our trials finish faster than the paper's.
#   ctcr-suction run experiments/table2_paper_rate.yaml --trials '*-p0-s1' --out out/paper_rate --jobs 2
include:
  - table2_coarse.yaml
trial:
  world:
    camera_rate_hz: 5          # Hz
