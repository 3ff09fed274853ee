#pragma once
// `ctcr-suction report DIR`: Table II beside the paper's numbers and a
// collision analysis, from a run directory's records.

#include <string>
#include <vector>

#include "experiments/record_io.h"

namespace ctcr::experiments {

/// Clearance bins of the collision analysis, mm (upper edges; last is open).
constexpr double kClearanceBinEdgesMm[] = {0.0, 0.5, 1.0, 2.0, 5.0};

/// The whole report as text.
std::string FormatReport(const std::vector<StoredRecord>& records);

/// Only the Table II part (also printed at the end of `run`).
std::string FormatTable2(const std::vector<StoredRecord>& records);

/// Only the collision analysis.
std::string FormatCollisionAnalysis(const std::vector<StoredRecord>& records);

}  // namespace ctcr::experiments
