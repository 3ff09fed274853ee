# Table II at a cheaper setting, for `make run` on a small machine: the same
# 32 trials with a shorter cap. Settings here override every included plan's
# `trial:` section; add the coarse-fluid key of TrialConfig here once it is
# settled (see `ctcr-suction describe`).
name: table2_quick
include:
  - table2.yaml
trial:
  sim_time_cap_s: 90         # s
