#pragma once
// Tables regenerated from a run directory's records: trials.csv,
// collisions.csv, summary.json and trials/<id>.timeline.csv. CSV columns that
// are not SI say their unit (mm); JSON keeps the record's SI keys.

#include <map>
#include <string>
#include <vector>

#include "experiments/record_io.h"

namespace ctcr::experiments {

/// Mean and sample standard deviation (n - 1; 0 when n < 2).
struct Stat {
  double mean = 0.0;
  double std = 0.0;
  int n = 0;
};
Stat ComputeStat(const std::vector<double>& values);

/// One Table II row of ours. Statistics cover trials that ran to an end
/// (status finished or timeout); failed trials are only counted.
struct ScenarioSummary {
  std::string scenario;
  int trials = 0, finished = 0, timeouts = 0, failed = 0;
  Stat liquid_particles, liquid_mL, removed_percent, execution_time_s, actions, homing_count,
      ik_table_fallbacks, collision_events, max_penetration_mm, max_contact_force_N,
      controller_rate_hz;
};

/// Per scenario, in the paper's row order first, then any other scenario.
std::vector<ScenarioSummary> Summarize(const std::vector<StoredRecord>& records);

/// Text of each table (exposed for tests).
std::string TrialsCsv(const std::vector<StoredRecord>& records);
std::string CollisionsCsv(const std::vector<StoredRecord>& records);
std::string TimelineCsv(const TrialRecord& record);
std::string SummaryJson(const std::vector<StoredRecord>& records);

/// trials/<trial_id>.timeline.csv
std::string TimelinePath(const std::string& run_dir, const std::string& trial_id);

/// Rewrites trials.csv, collisions.csv, summary.json (and any missing
/// timeline CSV) from every readable record in `run_dir`, each file atomically.
/// Records that cannot be read are left out of the tables and, when `unreadable`
/// is non-null, listed there (file and why, as LoadRecords gives them) for the
/// caller to warn about. Returns the number of records it used.
int RegenerateTables(const std::string& run_dir, std::vector<std::string>* unreadable = nullptr);

}  // namespace ctcr::experiments
