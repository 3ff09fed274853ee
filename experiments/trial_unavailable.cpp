// Stand-ins for the closed-loop hooks while experiments/trial.cpp does not
// exist yet: every trial fails with a reason and the batch goes on, so the
// runner, results and report work end to end today.
#include "experiments/run_trial.h"

namespace ctcr::experiments {

namespace {
constexpr const char* kReason = "closed-loop trial not built yet";
}

TrialRecord RunTrial(const TrialConfig& /*config*/, const TrialSpec& spec,
                     const ProgressFn& /*progress*/) {
  TrialRecord r;
  r.spec = spec;
  r.status = "failed";
  r.reason = kReason;
  return r;
}

DatasetResult WriteDataset(const TrialConfig& /*config*/, const TrialSpec& /*spec*/,
                           const DatasetRequest& /*request*/, const ProgressFn& /*progress*/) {
  DatasetResult r;
  r.status = "failed";
  r.reason = kReason;
  return r;
}

}  // namespace ctcr::experiments
