#pragma once
// Trial records on disk: trials/<trial_id>.json is the source of truth of a
// run directory; every table is regenerated from the records.

#include <string>
#include <vector>

#include "experiments/trial.h"
#include "experiments/trial_config.h"

namespace ctcr::experiments {

/// A record as stored, with what the runner adds around it.
struct StoredRecord {
  TrialRecord record;
  std::string config_json;  ///< the TrialConfig it ran with, as compact JSON
  double wall_s = 0.0;      ///< s of wall time the trial took (measurement, not a result)
  std::string path;         ///< file it was read from
};

/// TrialConfig as compact JSON (walks its Serialize list; keys as in YAML).
std::string ConfigToJson(const TrialConfig& config);

/// The record file's text (pretty JSON, SI keys, stable order).
std::string RecordToJson(const TrialRecord& record, const std::string& config_json, double wall_s);

/// @throws std::invalid_argument if `text` is not a record (names `source`).
StoredRecord RecordFromJson(const std::string& text, const std::string& source);

/// Writes `text` to `path` atomically: a unique temp file in the same folder
/// (TempFileName), flushed, then renamed over `path`, and the folder flushed so that the
/// rename lasts. A reader sees the old or the new file.
/// @throws std::runtime_error on an I/O error.
void WriteFileAtomic(const std::string& path, const std::string& text);

/// The temp file WriteFileAtomic writes before its rename:
/// `<path>.tmp.<host>.<pid>.<n>`. The host name keeps the tasks of an array job on a
/// shared file system apart, where pids of two nodes can be equal.
std::string TempFileName(const std::string& path, unsigned long n);

/// A temp file left behind by a writer that died: this host's, of a process that no
/// longer runs, or (any host's, or a name that is not TempFileName's) older than this.
/// Another task's fresh temp file is never stale: it may be renamed any moment.
inline constexpr double kStaleTempFileAgeS = 3600.0;

/// Removes the stale temp files (above) directly in `folder`; returns how many.
/// Leaves everything else alone, and a folder that does not exist.
int RemoveStaleTempFiles(const std::string& folder);

/// Reads a whole file. @throws std::runtime_error if it cannot.
std::string ReadFile(const std::string& path);

/// <dir>/trials/<trial_id>.json
std::string RecordPath(const std::string& run_dir, const std::string& trial_id);

/// Reads every trials/*.json of `run_dir`; files that do not parse are listed
/// in `unreadable` (when non-null) and skipped. Sorted by (plan, placement, seed).
std::vector<StoredRecord> LoadRecords(const std::string& run_dir,
                                      std::vector<std::string>* unreadable = nullptr);

}  // namespace ctcr::experiments
