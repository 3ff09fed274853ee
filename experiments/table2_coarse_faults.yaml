# The coarse Table II with every fault of `trial: faults:` on together (fault_config.h,
# README "Faults in the loop"): 10% of the frames dropped, 10% delivered 1-3 periods late,
# 5% of each frame's depth lost and a disc of 20 px at the tip, a 1 s burst of sensor noise
# at 5 s, the joint readings frozen for 0.5 s at 8 s. Seeded by each trial's seed.
include:
  - table2_coarse.yaml
trial:
  faults:
    drop_fraction: 0.1
    late_fraction: 0.1
    max_late_periods: 3
    depth_hole_fraction: 0.05
    tip_hole_radius_px: 20
    burst_start_s: 5
    burst_duration_s: 1
    freeze_start_s: 8
    freeze_duration_s: 0.5
