#pragma once
// `ctcr-suction merge OUT DIR...`: the run directories of an array job's shards (or one
// folder that they all wrote into) as one run directory, and the invocations of `run`
// that a run directory keeps (run.json).

#include <string>
#include <vector>

namespace ctcr::experiments {

/// Keys of a record that measure the wall clock, not the simulation: two runs of one
/// trial differ there and nowhere else (state_work's per state, the others at the top).
inline constexpr const char* kWallClockKeys[] = {"wall_s", "controller_rate_hz"};
inline constexpr const char* kStateWallClockKeys[] = {"world_step_wall_s"};

/// Keeps one invocation of `run` in `run_dir`: invocations/<started>-shard<K>of<N>-<host>-
/// <pid>.json (atomic, so the shards of an array job writing one folder keep each their
/// own), then run.json = `info_json` (an object) with "invocations": every file of
/// invocations/ by name (one that does not parse is left out; merge refuses it).
/// @throws std::invalid_argument if info_json is not a JSON object; std::runtime_error on I/O.
void RecordInvocation(const std::string& run_dir, const std::string& info_json);

struct MergeRequest {
  std::string out_dir;               ///< created; may be one of the sources
  std::vector<std::string> sources;  ///< run directories (shards), at least one
};

struct MergeResult {
  int records = 0;                 ///< trials in out_dir's tables
  int copied = 0;                  ///< records copied into out_dir
  int duplicates = 0;              ///< the same trial seen again with the same results
  std::vector<std::string> notes;  ///< what the caller should tell (duplicates kept once)
};

/// Copies every record (trials/<id>.json and its timeline, frames/<id>/ when there) of
/// the sources into out_dir and rebuilds trials.csv, summary.json, collisions.csv and
/// report.txt from them; run.json keeps every source's invocations (RecordInvocation).
/// Checks everything before it writes anything:
/// @throws std::invalid_argument when a source is no run directory or has an unreadable
///         record; when two records of one trial differ in anything but the wall-clock
///         keys (kWallClockKeys); when records of one plan name were made with different
///         trial: configs, or the sources ran different plan files (run.json "plans");
///         std::runtime_error on I/O.
MergeResult MergeRunDirs(const MergeRequest& request);

}  // namespace ctcr::experiments
