#pragma once
// Everything a plan says about how one trial runs: the world (robot, plant,
// fluid, camera, renderer), the controller, the lookup table and the limits.
// Loaded from a plan's `trial:` section.

#include <array>
#include <string>

#include "controller/controller_config.h"
#include "engine/world_config.h"
#include "experiments/fault_config.h"
#include "robot/lookup_table.h"

namespace ctcr::experiments {

struct TrialConfig {
  double sim_time_cap_s = 120.0;       ///< s; a trial ends as "timeout" here
  double controller_latency_s = 0.05;  ///< s of sim time between a frame and its command
  double placement_jitter_mm = 0.5;    ///< seeded random shift added to the placement, mm
  /// Added to the scenario's placement before the jitter: placements that no scenario
  /// file holds (the generalisation plans of experiments/generalisation/). 0: its own.
  double placement_yaw_deg = 0.0;                    ///< deg, about the vertical
  std::array<double, 2> placement_offset_mm{0.0, 0.0};  ///< mm, horizontal, world frame
  double progress_interval_s = 0.5;    ///< s of sim time between progress reports
  std::string table_cache_dir = ".cache/ctcr";  ///< lookup-table cache (relative to the cwd)
  bool save_frames = false;            ///< filled by `run --frames`
  std::string frames_dir;              ///< where saved frames go
  engine::WorldConfig world;
  controller::ControllerConfig controller;
  robot::LookupTableConfig table;
  FaultConfig faults;  ///< injected between the world's sensors and the controller; off

  template <class A>
  void Serialize(A& a) {
    a("sim_time_cap_s", sim_time_cap_s, 1.0, 3600.0, "Simulated-time limit of one trial");
    a("controller_latency_s", controller_latency_s, 0.0, 2.0,
      "Sim-time delay between a frame and the joint targets computed from it");
    a("placement_jitter_mm", placement_jitter_mm, 0.0, 2.0,
      "Seeded random horizontal shift of the phantom added to its placement");
    a("placement_yaw_deg", placement_yaw_deg, -360.0, 360.0,
      "Turn of the phantom added to its placement, about the vertical (deg; 0 = its own)");
    a("placement_offset_mm", placement_offset_mm, -5.0, 5.0,
      "Horizontal shift of the phantom added to its placement (mm; 0 = its own)");
    a("progress_interval_s", progress_interval_s, 0.01, 100.0, "Sim time between progress reports");
    a("table_cache_dir", table_cache_dir, "Directory of the lookup-table cache");
    a("save_frames", save_frames, "Save camera frames (run --frames sets it)");
    a("frames_dir", frames_dir, "Directory for saved frames");
    a("world", world, "The simulated world");
    a("controller", controller, "The vision controller");
    a("table", table, "The IK lookup table");
    a("faults", faults, "Faults injected between the sensors and the controller (off by default)");
  }
  /// Empty when consistent, else a message naming the keys. The sensor noise seed is no
  /// setting here: each trial replaces it with its own seed (experiments/trial_loop.cpp).
  std::string Check() const {
    if (world.render.sensor.seed != engine::render::SensorNoiseConfig{}.seed)
      return "world.render.sensor.seed (" + std::to_string(world.render.sensor.seed) +
             ") is replaced by each trial's seed; set the plan's seeds: or trials: instead";
    return "";
  }
};

}  // namespace ctcr::experiments
