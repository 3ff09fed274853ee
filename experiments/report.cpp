#include "experiments/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "experiments/paper_table2.h"
#include "experiments/results.h"

namespace ctcr::experiments {

namespace {

constexpr double kMmPerM = 1000.0;
constexpr double kMsPerS = 1000.0;
constexpr double kUsPerS = 1.0e6;

std::string F(const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
}

std::string Pm(const Stat& s, const char* fmt) {
  if (s.n == 0) return "-";
  return F(fmt, s.mean) + " +- " + F(fmt, s.std);
}

std::string Pad(const std::string& s, std::size_t w) {
  return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

const PaperRow* FindPaper(const std::string& scenario) {
  for (const auto& p : PaperTable2())
    if (p.scenario == scenario) return &p;
  return nullptr;
}

std::string Label(const std::string& scenario) {
  const PaperRow* p = FindPaper(scenario);
  return p ? p->label : scenario;
}

double Quantile(std::vector<double> v, double q);

struct Agg {
  int events = 0;
  double contact_s = 0.0;
  double worst_mm = 0.0;
  std::vector<double> peak_force_N;  // per episode, where the record has it
  double impulse_N_s = 0.0;
  void Add(const CollisionEvent& c) {
    ++events;
    contact_s += ContactSeconds(c);
    worst_mm = std::max(worst_mm, c.max_depth_m * kMmPerM);
    if (c.peak_force_N) peak_force_N.push_back(*c.peak_force_N);
    impulse_N_s += c.impulse_N_s.value_or(0.0);
  }
};

// Per group: episodes, contact time, worst depth, and the episodes' peak
// contact forces as percentiles (p50, p95, max) with their summed impulse.
std::string AggTable(const std::string& title, const std::map<std::string, Agg>& m) {
  std::ostringstream o;
  o << title << "\n  " << Pad("", 18) << Pad("events", 8) << Pad("contact s", 11)
    << Pad("worst depth mm", 16) << Pad("peak N p50", 12) << Pad("p95", 9) << Pad("max", 9)
    << "impulse N s\n";
  if (m.empty()) o << "  (no contact events)\n";
  for (const auto& [k, a] : m) {
    o << "  " << Pad(k, 18) << Pad(std::to_string(a.events), 8) << Pad(F("%.3f", a.contact_s), 11)
      << Pad(F("%.3f", a.worst_mm), 16);
    if (a.peak_force_N.empty())
      o << Pad("-", 12) << Pad("-", 9) << Pad("-", 9) << "-\n";
    else
      o << Pad(F("%.3f", Quantile(a.peak_force_N, 0.5)), 12) << Pad(F("%.3f", Quantile(a.peak_force_N, 0.95)), 9)
        << Pad(F("%.3f", Quantile(a.peak_force_N, 1.0)), 9) << F("%.4f", a.impulse_N_s) << "\n";
  }
  return o.str();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  double pos = q * (v.size() - 1);
  std::size_t i = static_cast<std::size_t>(pos);
  double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

// The record's fluid particle-steps over all its states; NaN (which sums stay) where it
// lacks the count.
double ParticleSteps(const TrialRecord& r) {
  double n = r.state_work.empty() ? std::nan("") : 0.0;
  for (const auto& [state, w] : r.state_work)
    n += w.fluid_particle_substeps ? double(*w.fluid_particle_substeps) : std::nan("");
  return n;
}

std::string FormatTable2(const std::vector<StoredRecord>& records) {
  std::ostringstream o;
  o << "Table II (simulation): ours vs the paper\n"
    << "  paper: " << PaperCitation() << "\n"
    << "  ours: mean +- sample std over trials that ended (finished or timeout); "
       "failed trials are counted only\n\n";
  const std::size_t w0 = 16, w1 = 8, w2 = 20, w3 = 8, w4 = 16, w5 = 14;
  o << Pad("scenario", w0) << Pad("ended", w1) << Pad("liquid particles", w2 * 2)
    << Pad("removed %", w3 * 2) << Pad("time (s)", w4 * 2) << "ctrl rate (Hz)\n";
  o << Pad("", w0) << Pad("/all", w1) << Pad("ours", w2) << Pad("paper", w2) << Pad("ours", w3)
    << Pad("paper", w3) << Pad("ours", w4) << Pad("paper", w4) << Pad("ours", w5) << "paper\n";
  for (const auto& s : Summarize(records)) {
    const PaperRow* p = FindPaper(s.scenario);
    o << Pad(Label(s.scenario), w0)
      << Pad(std::to_string(s.finished + s.timeouts) + "/" + std::to_string(s.trials), w1)
      << Pad(Pm(s.liquid_particles, "%.0f"), w2)
      << Pad(p ? F("%.0f", p->particles_mean) + " +- " + F("%.0f", p->particles_std) : "-", w2)
      << Pad(s.removed_percent.n ? F("%.2f", s.removed_percent.mean) : "-", w3)
      << Pad(p ? F("%.2f", p->removed_percent) : "-", w3)
      << Pad(Pm(s.execution_time_s, "%.1f"), w4)
      << Pad(p ? F("%.1f", p->time_mean_s) + " +- " + F("%.1f", p->time_std_s) : "-", w4)
      << Pad(Pm(s.controller_rate_hz, "%.1f"), w5)
      << F("%.0f", kPaperControllerRateLoHz) << "-" << F("%.0f", kPaperControllerRateHiHz) << "\n";
  }
  o << "\nFurther measures (ours)\n"
    << Pad("scenario", w0) << Pad("liquid mL", 18) << Pad("actions", 16) << Pad("homing", 14)
    << Pad("IK fallbacks", 14) << Pad("collisions", 14) << Pad("max pen. mm", 16)
    << "timeouts/failed\n";
  for (const auto& s : Summarize(records))
    o << Pad(Label(s.scenario), w0) << Pad(Pm(s.liquid_mL, "%.3f"), 18)
      << Pad(Pm(s.actions, "%.1f"), 16) << Pad(Pm(s.homing_count, "%.1f"), 14)
      << Pad(Pm(s.ik_table_fallbacks, "%.1f"), 14) << Pad(Pm(s.collision_events, "%.1f"), 14)
      << Pad(Pm(s.max_penetration_mm, "%.3f"), 16) << s.timeouts << "/" << s.failed << "\n";

  // What the results cost: a researcher planning a rerun needs it, and a run resumed
  // over several sessions has no single wall time of its own. The fluid's particle-steps
  // are the work itself: deterministic, so two runs compare whatever the load.
  std::map<std::string, std::vector<double>> wall;
  std::map<std::string, double> particle_steps;
  double wall_sum = 0.0, particle_steps_sum = 0.0;
  for (const auto& r : records) {
    wall[r.record.spec.scenario].push_back(r.wall_s);
    wall_sum += r.wall_s;
    particle_steps[r.record.spec.scenario] += ParticleSteps(r.record);
    particle_steps_sum += ParticleSteps(r.record);
  }
  const auto millions = [](double n) { return std::isnan(n) ? "-" : F("%.1f", n / 1e6); };
  o << "\nCompute (wall clock per trial, as measured, load included; the fluid's particle-steps, "
       "deterministic)\n"
    << Pad("scenario", w0) << Pad("trials", w1) << Pad("wall s per trial", 20) << Pad("sum s", 12)
    << "particle-steps (million)\n";
  for (const auto& s : Summarize(records)) {
    const std::vector<double>& v = wall[s.scenario];
    double sum = 0.0;
    for (double x : v) sum += x;
    o << Pad(Label(s.scenario), w0) << Pad(std::to_string(v.size()), w1)
      << Pad(Pm(ComputeStat(v), "%.1f"), 20) << Pad(F("%.1f", sum), 12)
      << millions(particle_steps[s.scenario]) << "\n";
  }
  o << Pad("all", w0) << Pad(std::to_string(records.size()), w1) << Pad("", 20)
    << Pad(F("%.1f", wall_sum), 12) << millions(particle_steps_sum)
    << "  (with --jobs J, about sum s / J of elapsed time)\n";

  // Where the simulated time goes: the fluid's sub-steps per controller state (records
  // written before this count have none).
  struct StateSum {
    double sim_s = 0.0;
    StateWork work;  // its particle-steps only from the records that count them
    double counted_wall_s = 0.0;  // the wall of those records
  };
  std::map<std::string, StateSum> by_state;
  int without_work = 0, uncounted = 0;  // records without these counts, without the particle's
  for (const auto& r : records) {
    if (r.record.state_work.empty()) ++without_work;
    bool counted = true;
    for (const auto& [state, work] : r.record.state_work) {
      StateSum& sum = by_state[state];
      const auto d = r.record.state_durations_s.find(state);
      if (d != r.record.state_durations_s.end() && std::isfinite(d->second)) sum.sim_s += d->second;
      sum.work += work;
      if (work.fluid_particle_substeps)
        sum.counted_wall_s += work.world_step_wall_s;
      else
        counted = false;
    }
    if (!counted) ++uncounted;
  }
  if (!by_state.empty()) {
    o << "\nWorld steps per controller state, all trials (wall clock as measured)\n"
      << Pad("state", w0) << Pad("simulated s", 14) << Pad("mean sub-step ms", 18)
      << Pad("iterations per sub-step", 25) << Pad("world-step wall s per simulated s", 35)
      << "world-step wall us per particle-step\n";
    std::string asleep;  // where the fluid slept (FluidParams::sleep_speed_m_per_s)
    for (const auto& [state, sum] : by_state) {
      const double steps = double(sum.work.fluid_substeps);
      const double particle_steps = double(sum.work.fluid_particle_substeps.value_or(0));
      const double stepped_s = sum.sim_s - sum.work.fluid_asleep_s;
      if (sum.work.fluid_asleep_s > 0.0 && sum.sim_s > 0.0)
        asleep += (asleep.empty() ? "" : ", ") + state + " " +
                  F("%.0f%%", 100.0 * sum.work.fluid_asleep_s / sum.sim_s);
      o << Pad(state, w0) << Pad(F("%.1f", sum.sim_s), 14)
        << Pad(steps > 0 ? F("%.3f", kMsPerS * stepped_s / steps) : "-", 18)
        << Pad(steps > 0 ? F("%.2f", sum.work.solver_iterations / steps) : "-", 25)
        << Pad(sum.sim_s > 0 ? F("%.2f", sum.work.world_step_wall_s / sum.sim_s) : "-", 35)
        << (particle_steps > 0 ? F("%.3f", kUsPerS * sum.counted_wall_s / particle_steps) : "-")
        << "\n";
    }
    if (!asleep.empty())
      o << "  the fluid was asleep (held still, no sub-steps) for " << asleep
        << " of the simulated time; the mean sub-step is over the rest\n";
    if (without_work > 0)
      o << "  (" << without_work << " of " << records.size()
        << " records, written before these counts, are left out)\n";
    if (uncounted > 0)
      o << "  (us per particle-step: " << uncounted << " of " << records.size()
        << " records, written before the count, are left out of it)\n";
  }

  // Numerical trouble the trials ran through (TrialWarnings), summed.
  TrialWarnings warned;
  int with_warnings = 0, unwarned_records = 0;
  for (const auto& r : records) {
    if (!r.record.warnings) {
      ++unwarned_records;
      continue;
    }
    with_warnings += r.record.warnings->any();
    warned += *r.record.warnings;
  }
  if (unwarned_records < int(records.size())) {
    o << "\nWarnings: " << with_warnings << " of " << records.size() - unwarned_records
      << " trials ran through numerical trouble; summed: world FK unconverged "
      << warned.world_fk_failures << " steps, fluid solves unconverged "
      << warned.fluid_unconverged_solves << ", controller FK unconverged "
      << warned.controller_fk_failures << " cycles, IK unconverged " << warned.ik_failures
      << " solves\n";
    if (unwarned_records > 0)
      o << "  (" << unwarned_records << " records, written before these counts, are left out)\n";
  }

  std::map<std::string, int> reasons;
  for (const auto& r : records)
    if (r.record.status == "failed") ++reasons[r.record.reason];
  if (!reasons.empty()) {
    o << "\nFailed trials by reason\n";
    for (const auto& [reason, n] : reasons) o << "  " << n << " x " << reason << "\n";
  }
  return o.str();
}

std::string FormatCollisionAnalysis(const std::vector<StoredRecord>& records) {
  std::ostringstream o;
  std::map<std::string, Agg> by_scenario, by_state, by_tube;
  std::map<std::string, std::vector<double>> clearance_mm;
  for (const auto& sr : records) {
    const std::string label = Label(sr.record.spec.scenario);
    by_scenario[label];  // a scenario without contacts still shows a row
    for (const auto& c : sr.record.collisions) {
      by_scenario[label].Add(c);
      by_state[c.controller_state].Add(c);
      by_tube[c.tube].Add(c);
    }
    for (const auto& s : sr.record.timeline)
      if (!std::isnan(s.min_clearance_m)) clearance_mm[label].push_back(s.min_clearance_m * kMmPerM);
  }
  o << "Collision analysis (tube body vs phantom; every contact episode of every trial)\n";
  o << AggTable("per scenario", by_scenario) << AggTable("per controller state", by_state)
    << AggTable("per tube", by_tube);

  o << "clearance distribution (timeline samples at decision times, mm)\n  "
    << Pad("", 18) << Pad("samples", 9) << Pad("min", 9) << Pad("p5", 9) << Pad("p50", 9)
    << Pad("p95", 9);
  constexpr std::size_t kBins = std::size(kClearanceBinEdgesMm);
  std::vector<std::string> bin_names;
  bin_names.push_back("<" + F("%g", kClearanceBinEdgesMm[0]));
  for (std::size_t b = 1; b < kBins; ++b)
    bin_names.push_back(F("%g", kClearanceBinEdgesMm[b - 1]) + "-" + F("%g", kClearanceBinEdgesMm[b]));
  bin_names.push_back(">=" + F("%g", kClearanceBinEdgesMm[kBins - 1]));
  for (const auto& n : bin_names) o << Pad(n, 9);
  o << "(fraction of samples per bin)\n";
  if (clearance_mm.empty()) o << "  (no timeline samples)\n";
  for (const auto& [label, v] : clearance_mm) {
    std::vector<int> counts(kBins + 1, 0);
    for (double c : v) {
      std::size_t b = 0;
      while (b < kBins && c >= kClearanceBinEdgesMm[b]) ++b;
      ++counts[b];
    }
    o << "  " << Pad(label, 18) << Pad(std::to_string(v.size()), 9)
      << Pad(F("%.2f", Quantile(v, 0.0)), 9) << Pad(F("%.2f", Quantile(v, 0.05)), 9)
      << Pad(F("%.2f", Quantile(v, 0.5)), 9) << Pad(F("%.2f", Quantile(v, 0.95)), 9);
    for (int c : counts) o << Pad(F("%.3f", v.empty() ? 0.0 : double(c) / v.size()), 9);
    o << "\n";
  }
  return o.str();
}

std::string FormatReport(const std::vector<StoredRecord>& records) {
  std::ostringstream o;
  o << FormatTable2(records) << "\n" << FormatCollisionAnalysis(records);
  return o.str();
}

}  // namespace ctcr::experiments
