#pragma once
// A deterministic stand-in for the closed-loop trial: every number is drawn
// from the trial's seed, placement and config, never from time or threads.

#include <atomic>
#include <string>

#include "experiments/trial.h"
#include "experiments/trial_config.h"

namespace ctcr::experiments::testing {

/// Counts calls (thread-safe) so tests can prove what ran.
struct FakeTrialCounter {
  std::atomic<int> calls{0};
};

/// A plausible record: a timeline at 5 Hz through the four controller states,
/// removal rising to ~99 %, a tip path, clearances and a few contact events.
/// `counter` (optional) is incremented per call.
TrialRecord FakeTrial(const TrialConfig& config, const TrialSpec& spec, const ProgressFn& progress,
                      FakeTrialCounter* counter = nullptr);

}  // namespace ctcr::experiments::testing
