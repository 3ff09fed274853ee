#pragma once
// What a trial costs, for sharding an array job (selection.h, ApplyShard) and for the
// order in which `--jobs` workers take trials (longest first).
//
// Estimated: particles times the sim-time cap, the fluid's work if the trial ran to its
// cap (particles from the scenario's liquid volume over the plan's particle spacing
// cubed). Measured: a previous run's wall time per trial (`--costs-from DIR`), with the
// trials it lacks estimated and scaled to its wall seconds.

#include <map>
#include <string>
#include <vector>

#include "experiments/plan.h"

namespace ctcr::experiments {

/// The fluid particles a trial starts with: the scenario's liquid volume over its
/// particle spacing (the plan's `world.resolution`, as engine::World picks it) cubed.
/// @throws std::invalid_argument for a scenario that scenes/ does not know.
double EstimatedParticles(const PlannedTrial& trial);

/// Particle-seconds: EstimatedParticles times the sim-time cap.
/// @throws std::invalid_argument as EstimatedParticles.
double EstimatedCost(const PlannedTrial& trial);

/// Wall seconds per trial id from the records of earlier run directories (the later
/// directory's record wins); failed trials and records without a wall time are left out.
std::map<std::string, double> MeasuredWallSeconds(const std::vector<std::string>& run_dirs);

/// One cost per trial, in their order. With `measured` empty: EstimatedCost. Else the
/// measured wall seconds where a trial has them, and for the others EstimatedCost scaled
/// by the measured trials' wall seconds per estimated particle-second (summed over the
/// trials that have both; 1 when none has).
std::vector<double> TrialCosts(const std::vector<PlannedTrial>& trials,
                               const std::map<std::string, double>& measured = {});

/// Indices into `costs`, longest first (stable: equal costs keep their order).
std::vector<std::size_t> LongestFirst(const std::vector<double>& costs);

}  // namespace ctcr::experiments
