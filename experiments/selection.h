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

/// Trials i with i % count == index (round robin, so shards stay balanced
/// across scenarios).
std::vector<PlannedTrial> ApplyShard(const std::vector<PlannedTrial>& trials, const Shard& shard);

}  // namespace ctcr::experiments
