#pragma once
// Plans: YAML files that name a scenario, its trials and the trial settings.
//
//   name: bowl                    # optional; defaults to the file stem
//   scenario: bowl                # bowl | two_spheres | terrain_flat | terrain_curved
//   placements: [0, 1, 2, 3]      # with seeds: every placement x every seed ...
//   seeds: [1, 2]
//   trials:                       # ... or an explicit list (both may be given)
//     - {placement: 0, seed: 7}
//   trial: {...}                  # TrialConfig (experiments/trial_config.h)
//
// A plan may instead include others (paths relative to the including file):
//
//   include: [bowl.yaml, two_spheres.yaml]
//   trial: {...}                  # overrides, applied over each included plan's
//
// It has no `name:` (refused): each included plan keeps its own name, so its trial ids
// and the `plan` field of its records are the same as when it runs alone.
//
// Every error throws std::invalid_argument naming the file, line, key, value
// and allowed range (the config layer's messages).

#include <string>
#include <vector>

#include "experiments/trial.h"
#include "experiments/trial_config.h"

namespace ctcr::experiments {

/// One leaf plan: one scenario, its trials, one trial configuration.
struct Plan {
  std::string name;      ///< unique within a run; prefix of every trial id
  std::string scenario;
  std::string file;      ///< the leaf plan file
  TrialConfig trial;     ///< after every including file's overrides
  std::vector<TrialSpec> trials;
};

/// A trial ready to run: what it is and how.
struct PlannedTrial {
  TrialSpec spec;
  TrialConfig config;
};

/// Loads one plan file and everything it includes, in file order.
/// @throws std::invalid_argument on a bad key or value, a missing file, an
///         include cycle, a duplicate trial or duplicate plan names.
std::vector<Plan> LoadPlanFile(const std::string& path);

/// LoadPlanFile over several files; plan names must stay unique.
std::vector<Plan> LoadPlans(const std::vector<std::string>& paths);

/// Every trial of every plan, in plan order.
std::vector<PlannedTrial> ExpandTrials(const std::vector<Plan>& plans);

/// "bowl-p0-s1"
std::string MakeTrialId(const std::string& plan_name, int placement, std::uint64_t seed);

}  // namespace ctcr::experiments
