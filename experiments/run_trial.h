#pragma once
// The two hooks the `ctcr-suction` program links from the real simulation
// (experiments/trial.cpp and trial_loop.cpp); the runner library takes them as functions, so its
// tests drive it with a deterministic fake and need no engine/ or controller/.

#include <string>

#include "experiments/trial.h"
#include "experiments/trial_config.h"

namespace ctcr::experiments {

/// Runs one closed-loop trial to its end. Must not throw for per-step
/// numerical trouble (that is a status/reason); may throw for a broken set-up,
/// which the runner records as a failed trial.
/// Frames: when TrialConfig has `bool save_frames` and `std::string
/// frames_dir`, the runner fills them from `run --frames` (see runner.h).
TrialRecord RunTrial(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress);

/// What `ctcr-suction dataset` asks of one trial.
struct DatasetRequest {
  std::string out_dir;       ///< this trial's folder: <out>/<trial_id>/ (created by the caller)
  double frame_rate_hz = 0;  ///< Hz; 0 = every camera frame
};

/// What one trial's dataset pass produced.
struct DatasetResult {
  std::string status = "failed";  ///< "finished" or "failed"
  std::string reason;
  int frames = 0;                 ///< frames written (RGB, depth, masks, labels)
};

/// Runs one trial and writes its frames and ground-truth labels for
/// segmentation training under request.out_dir.
DatasetResult WriteDataset(const TrialConfig& config, const TrialSpec& spec,
                           const DatasetRequest& request, const ProgressFn& progress);

}  // namespace ctcr::experiments
