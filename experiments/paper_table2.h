#pragma once
// Table II of the source paper (simulation, 8 trials per scenario), the
// numbers we measure ourselves against. Source: Sun, Amm, Burgner-Kahrs,
// Kahrs, "Vision-based Autonomous Blood Suction with a Concentric Tube
// Continuum Robot", Table II (copied in shared/reference/paper.md).

#include <string>
#include <vector>

namespace ctcr::experiments {

struct PaperRow {
  std::string scenario;  ///< our scenario name
  std::string label;     ///< the paper's row label
  double particles_mean = 0, particles_std = 0;
  double removed_percent = 0;  ///< the paper gives the mean only
  double time_mean_s = 0, time_std_s = 0;
};

/// Rows in the paper's order (Bowl, Two Spheres, Terrain Curved, Terrain Flat).
const std::vector<PaperRow>& PaperTable2();
/// Citation line for reports.
const char* PaperCitation();
/// The paper's controller update rate range (Hz), "4-7 Hz" (Set-up).
constexpr double kPaperControllerRateLoHz = 4.0;
constexpr double kPaperControllerRateHiHz = 7.0;

}  // namespace ctcr::experiments
