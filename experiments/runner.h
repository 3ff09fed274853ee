#pragma once
// Runs a batch of trials into a run directory: parallel workers, atomic
// records, resume, and a failed trial that does not stop the batch.

#include <functional>
#include <string>
#include <vector>

#include "experiments/plan.h"
#include "experiments/progress_display.h"
#include "experiments/trial.h"
#include "experiments/trial_config.h"

namespace ctcr::experiments {

/// One closed-loop trial (RunTrial in the program, a fake in tests).
using TrialFn =
    std::function<TrialRecord(const TrialConfig&, const TrialSpec&, const ProgressFn&)>;

struct RunRequest {
  std::string out_dir;
  int jobs = 1;               ///< worker threads; records do not depend on it
  bool resume = false;        ///< skip trials whose record exists
  bool retry_failed = false;  ///< with resume: run again trials recorded as failed
  bool save_frames = false;   ///< --frames (see ApplyFrameOptions)
  /// Each trial in a forked child process, so that a crash (a segfault in the
  /// renderer's driver, the out-of-memory killer) is one failed trial, recorded
  /// with its signal, and the batch goes on. Records do not depend on it. The
  /// program sets it; tests whose fake trial counts its calls leave it off.
  bool process_per_trial = false;
};

struct RunResult {
  std::vector<std::string> ran_ids;      ///< in completion order
  std::vector<std::string> skipped_ids;  ///< had a record (resume)
  int failed = 0;                        ///< of those that ran
  double wall_s = 0.0;
  /// Records of the directory that the tables leave out, unreadable ("file: why").
  std::vector<std::string> unreadable;
};

/// Runs `trials` (in order, `jobs` at a time). Before anything runs it checks
/// the directory: without resume, an existing record of a selected trial is an
/// error (results are never overwritten); with resume, a record made with a
/// different TrialConfig or spec, or on a scenario file whose content hash differs
/// from the file's now (an edited scenes/data file), is an error. Each record keeps
/// that hash and the BuildIdentity(). After each trial its timeline
/// CSV and then its record are written atomically, and the tables regenerated.
/// An exception from `trial_fn` becomes a failed record with its message; with
/// process_per_trial, so does a trial process that dies.
/// @throws std::invalid_argument for the checks above; std::runtime_error on I/O.
RunResult RunTrials(const std::vector<PlannedTrial>& trials, const TrialFn& trial_fn,
                    const RunRequest& request, ProgressDisplay& display);

/// Passes `run --frames` through to a config that has `bool save_frames` and
/// `std::string frames_dir` (TrialConfig does): save_frames becomes true and
/// an empty frames_dir becomes `frames_dir`. Returns false for a config
/// without those fields.
template <class C>
bool ApplyFrameOptions(C& config, bool save_frames, const std::string& frames_dir) {
  if constexpr (requires {
                  config.save_frames = true;
                  config.frames_dir = std::string();
                }) {
    // The flag adds to what the plan says; a plan's own frames_dir wins.
    config.save_frames = config.save_frames || save_frames;
    if (config.save_frames && config.frames_dir.empty()) config.frames_dir = frames_dir;
    return true;
  } else {
    return false;
  }
}

/// The build that runs: "git <commit>[+dirty]" as configured (CMake reads it at every
/// configure, which `make` runs each time), or without git "exe fnv1a64:<hash of this
/// executable>", or "unknown", then "; " and CTCR_BUILD_ID (compiler, processor, native).
const std::string& BuildIdentity();

/// <out>/frames/<trial_id>
std::string FramesDir(const std::string& run_dir, const std::string& trial_id);

}  // namespace ctcr::experiments
