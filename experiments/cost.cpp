#include "experiments/cost.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include "experiments/record_io.h"
#include "scenes/scenario.h"

namespace ctcr::experiments {

namespace {

constexpr double kM3PerML = 1e-6;
constexpr double kMPerMm = 1e-3;

// A scenario file is read once per process (each shard estimates every trial of a plan).
const scenes::ScenarioSpec& Scenario(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, scenes::ScenarioSpec> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, scenes::LoadScenario(name)).first;
  return it->second;
}

// The spacing engine::World picks (world.cpp, SpacingFor), m.
double SpacingM(const engine::WorldConfig& w, const scenes::ScenarioSpec& s) {
  if (w.resolution == "spacing") return w.particle_spacing_mm * kMPerMm;
  if (w.resolution == "default") return s.default_spacing_mm * kMPerMm;
  if (w.resolution == "paper") return s.paper_spacing_mm * kMPerMm;
  return s.ParticleSpacing();
}

}  // namespace

double EstimatedParticles(const PlannedTrial& t) {
  const scenes::ScenarioSpec& s = Scenario(t.spec.scenario);
  const double h = SpacingM(t.config.world, s);
  return s.liquid_volume_mL * kM3PerML / (h * h * h);
}

double EstimatedCost(const PlannedTrial& t) {
  return EstimatedParticles(t) * t.config.sim_time_cap_s;
}

std::map<std::string, double> MeasuredWallSeconds(const std::vector<std::string>& run_dirs) {
  std::map<std::string, double> out;
  for (const auto& dir : run_dirs)
    for (const StoredRecord& r : LoadRecords(dir))
      if (r.record.status != "failed" && std::isfinite(r.wall_s) && r.wall_s > 0.0)
        out[r.record.spec.trial_id] = r.wall_s;
  return out;
}

std::vector<double> TrialCosts(const std::vector<PlannedTrial>& trials,
                               const std::map<std::string, double>& measured) {
  std::vector<double> est(trials.size());
  for (std::size_t i = 0; i < trials.size(); ++i) est[i] = EstimatedCost(trials[i]);
  if (measured.empty()) return est;
  double wall = 0.0, estimated = 0.0;
  for (std::size_t i = 0; i < trials.size(); ++i)
    if (auto it = measured.find(trials[i].spec.trial_id); it != measured.end()) {
      wall += it->second;
      estimated += est[i];
    }
  const double scale = estimated > 0.0 ? wall / estimated : 1.0;
  std::vector<double> out(trials.size());
  for (std::size_t i = 0; i < trials.size(); ++i) {
    auto it = measured.find(trials[i].spec.trial_id);
    out[i] = it != measured.end() ? it->second : est[i] * scale;
  }
  return out;
}

std::vector<std::size_t> LongestFirst(const std::vector<double>& costs) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  return order;
}

}  // namespace ctcr::experiments
