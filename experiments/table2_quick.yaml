# Table II at the cheapest setting, for `make run` on a small machine: the
# coarse fluid of table2_coarse.yaml (1 mm particles) and a 60 s sim-time cap.
# tools/main_job.sh runs one trial per scenario (placement 0, seed 1).
include:
  - table2_coarse.yaml
trial:
  sim_time_cap_s: 60         # s; the paper's slowest mean is 72 s, ours finish in 9-26 s
