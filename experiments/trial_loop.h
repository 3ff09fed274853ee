#pragma once
// The closed loop of one trial (DESIGN.md), behind RunTrial and WriteDataset:
// the world steps at a fixed dt; at the camera rate it renders a frame that
// the controller turns, after a configured sim-time latency, into joint
// targets. The controller sees only frames, the calibration and the joint
// readings. The frame is rendered and decided on a thread of its own while
// the world steps on.

#include <functional>

#include "engine/render/renderer.h"
#include "engine/world.h"
#include "experiments/run_trial.h"

namespace ctcr::experiments {

/// One closed-loop run; `on_frame` sees every rendered frame (for datasets).
struct LoopHooks {
  bool labels = false;
  std::function<void(const engine::render::RenderOutput&, const engine::World&)> on_frame;
};

TrialRecord RunLoop(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress,
                    const LoopHooks& hooks);

}  // namespace ctcr::experiments
