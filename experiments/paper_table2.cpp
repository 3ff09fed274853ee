#include "experiments/paper_table2.h"

namespace ctcr::experiments {

const std::vector<PaperRow>& PaperTable2() {
  static const std::vector<PaperRow> kRows = {
      {"bowl", "Bowl", 46166, 4698, 99.84, 27.7, 6.8},
      {"two_spheres", "Two Spheres", 12808, 21, 98.62, 40.5, 10.3},
      {"terrain_curved", "Terrain Curved", 240501, 1503, 99.63, 72.0, 12.9},
      {"terrain_flat", "Terrain Flat", 29853, 379, 99.54, 52.1, 18.0},
  };
  return kRows;
}

const char* PaperCitation() {
  return "Sun, Amm, Burgner-Kahrs, Kahrs, \"Vision-based Autonomous Blood Suction with a "
         "Concentric Tube Continuum Robot\", Table II (simulation, 8 trials each)";
}

}  // namespace ctcr::experiments
