#pragma once
// The fault injector of `trial: faults:` (fault_config.h): it stands between the simulated
// camera and joint sensors and the controller. One Tick per camera frame, in frame order;
// every draw comes from one RNG seeded by the trial's seed, so the faults are the same on
// every run, at any thread count.
//
// A late tick hands over, instead of the frame just captured, the one captured k camera
// periods before (k uniform in 1..max_late_periods): the controller decides on old
// pixels, and where it had that frame already, it gets a stale one (stamp not newer).

#include <cstdint>
#include <deque>
#include <optional>
#include <random>

#include <Eigen/Core>

#include "controller/frame.h"
#include "experiments/fault_config.h"
#include "robot/ctcr_model.h"

namespace ctcr::experiments {

/// The faults a trial ran through (the record's `faults`), in camera frames.
struct FaultCounts {
  int dropped_frames = 0;       ///< never delivered
  int late_frames = 0;          ///< ticks that delivered a frame 1 to max_late_periods periods old
  int depth_hole_frames = 0;    ///< frames with random pixels' depth lost
  int tip_hole_frames = 0;      ///< frames with the disc of lost depth at the tip
  int noisy_frames = 0;         ///< frames in the noise burst
  int frozen_joint_frames = 0;  ///< frames whose joint readings were frozen
};

/// What the controller receives at one camera tick.
struct FaultDelivery {
  std::optional<controller::Frame> frame;  ///< none: dropped
  robot::Joints q_measured;
};

class FaultInjector {
 public:
  FaultInjector(const FaultConfig& config, std::uint64_t trial_seed);

  /// One camera tick: `frame` as rendered (stamped with its time), the tip's pixel in it
  /// (nullopt: not in view; only the tip hole uses it) and the joint readings now.
  FaultDelivery Tick(controller::Frame frame, const std::optional<Eigen::Vector2d>& tip_px,
                     const robot::Joints& q_measured);

  const FaultCounts& counts() const { return counts_; }

 private:
  void Corrupt(controller::Frame& frame, const std::optional<Eigen::Vector2d>& tip_px);

  FaultConfig config_;
  std::mt19937_64 rng_;
  /// The last max_late_periods frames as captured (corrupted), newest last; only with
  /// late_fraction > 0.
  std::deque<controller::Frame> recent_;
  std::optional<robot::Joints> frozen_q_;
  FaultCounts counts_;
};

}  // namespace ctcr::experiments
