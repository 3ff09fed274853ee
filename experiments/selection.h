#pragma once
// Which trials of a run to execute: `--trials SEL` and `--shard K/N`.

#include <string>
#include <vector>

#include "experiments/plan.h"

namespace ctcr::experiments {

/// Keeps the trials named by `selection`, a comma-separated list of
/// 0-based indices into `trials` ("3"), index ranges ("0-5", inclusive),
/// trial ids ("bowl-p0-s1") or id patterns with * and ? ("bowl-*").
/// Order stays that of `trials`. Empty selection = all.
/// @throws std::invalid_argument for an index out of range or a name that
///         matches nothing.
std::vector<PlannedTrial> SelectTrials(const std::vector<PlannedTrial>& trials,
                                       const std::string& selection);

/// A cluster array job's share: shard `index` of `count` (0 <= index < count).
struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses "K/N" with 0 <= K < N. @throws std::invalid_argument otherwise.
Shard ParseShard(const std::string& text);

/// The trials of shard `shard.index` when `trials` are split into `shard.count` shards by
/// cost (cost.h, one per trial): longest first, each to the shard with the least cost so
/// far (the lowest index among equals). Every task of an array job computes the same
/// split from the same plans and costs. Order stays that of `trials`.
/// @throws std::invalid_argument when costs and trials differ in size.
std::vector<PlannedTrial> ApplyShard(const std::vector<PlannedTrial>& trials, const Shard& shard,
                                     const std::vector<double>& costs);

/// The shard of every trial (ApplyShard's split), in the order of `trials`.
/// @throws std::invalid_argument when costs and trials differ in size.
std::vector<int> AssignShards(const std::vector<double>& costs, int shard_count);

}  // namespace ctcr::experiments
