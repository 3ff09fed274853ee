#include "experiments/results.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "experiments/paper_table2.h"

namespace ctcr::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kMmPerM = 1000.0;

// Shortest text that reads back to the same double (CSV stays diffable).
std::string Fmt(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream ss;
  ss.precision(17);
  ss << v;
  std::string s = ss.str();
  for (int p = 6; p < 17; ++p) {
    std::ostringstream t;
    t.precision(p);
    t << v;
    if (std::stod(t.str()) == v) return t.str();
  }
  return s;
}

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

bool Ran(const TrialRecord& r) { return r.status == "finished" || r.status == "timeout"; }

json StatJson(const Stat& s) { return {{"mean", s.mean}, {"std", s.std}, {"n", s.n}}; }

}  // namespace

Stat ComputeStat(const std::vector<double>& values) {
  Stat s;
  std::vector<double> v;
  for (double x : values)
    if (!std::isnan(x)) v.push_back(x);
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

std::vector<ScenarioSummary> Summarize(const std::vector<StoredRecord>& records) {
  std::vector<std::string> order;
  for (const auto& p : PaperTable2()) order.push_back(p.scenario);
  std::set<std::string> extra;
  for (const auto& r : records)
    if (std::find(order.begin(), order.end(), r.record.spec.scenario) == order.end())
      extra.insert(r.record.spec.scenario);
  order.insert(order.end(), extra.begin(), extra.end());

  std::vector<ScenarioSummary> out;
  for (const auto& scenario : order) {
    ScenarioSummary s;
    s.scenario = scenario;
    std::map<std::string, std::vector<double>> v;
    for (const auto& sr : records) {
      const TrialRecord& r = sr.record;
      if (r.spec.scenario != scenario) continue;
      ++s.trials;
      if (r.status == "finished") ++s.finished;
      if (r.status == "timeout") ++s.timeouts;
      if (!Ran(r)) {
        ++s.failed;
        continue;
      }
      v["particles"].push_back(r.liquid_particles);
      v["mL"].push_back(r.liquid_mL);
      v["removed"].push_back(r.removed_percent);
      v["time"].push_back(r.execution_time_s);
      v["actions"].push_back(r.actions);
      v["homing"].push_back(r.homing_count);
      v["ik"].push_back(r.ik_table_fallbacks);
      v["col"].push_back(static_cast<double>(r.collisions.size()));
      v["pen"].push_back(r.max_penetration_m * kMmPerM);
      if (r.max_contact_force_N) v["force"].push_back(*r.max_contact_force_N);
      v["rate"].push_back(r.controller_rate_hz);
    }
    if (s.trials == 0) continue;
    s.liquid_particles = ComputeStat(v["particles"]);
    s.liquid_mL = ComputeStat(v["mL"]);
    s.removed_percent = ComputeStat(v["removed"]);
    s.execution_time_s = ComputeStat(v["time"]);
    s.actions = ComputeStat(v["actions"]);
    s.homing_count = ComputeStat(v["homing"]);
    s.ik_table_fallbacks = ComputeStat(v["ik"]);
    s.collision_events = ComputeStat(v["col"]);
    s.max_penetration_mm = ComputeStat(v["pen"]);
    s.max_contact_force_N = ComputeStat(v["force"]);
    s.controller_rate_hz = ComputeStat(v["rate"]);
    out.push_back(s);
  }
  return out;
}

std::string TrialsCsv(const std::vector<StoredRecord>& records) {
  std::ostringstream o;
  o << "trial_id,plan,scenario,placement,seed,liquid_particles,liquid_mL,removed_percent,"
       "execution_time_s,world_steps,actions,homing_count,ik_table_fallbacks,collision_events,"
       "max_penetration_mm,max_contact_force_N,load_cell_removed_g,controller_rate_hz,status,reason\n";
  for (const auto& sr : records) {
    const TrialRecord& r = sr.record;
    o << Csv(r.spec.trial_id) << ',' << Csv(r.spec.plan_name) << ',' << Csv(r.spec.scenario) << ','
      << r.spec.placement << ',' << r.spec.seed << ',' << r.liquid_particles << ','
      << Fmt(r.liquid_mL) << ',' << Fmt(r.removed_percent) << ',' << Fmt(r.execution_time_s)
      << ',' << (r.world_steps ? std::to_string(*r.world_steps) : std::string()) << ','
      << r.actions << ',' << r.homing_count << ',' << r.ik_table_fallbacks << ','
      << r.collisions.size() << ',' << Fmt(r.max_penetration_m * kMmPerM) << ','
      << (r.max_contact_force_N ? Fmt(*r.max_contact_force_N) : std::string()) << ','
      << (r.load_cell_removed_g ? Fmt(*r.load_cell_removed_g) : std::string()) << ','
      << Fmt(r.controller_rate_hz) << ',' << Csv(r.status) << ',' << Csv(r.reason) << '\n';
  }
  return o.str();
}

std::string CollisionsCsv(const std::vector<StoredRecord>& records) {
  std::ostringstream o;
  o << "trial_id,scenario,t_start_s,t_end_s,duration_s,max_depth_mm,tube,controller_state,"
       "peak_force_N,impulse_N_s\n";
  const auto opt = [](const std::optional<double>& v) { return v ? Fmt(*v) : std::string(); };  // empty: not recorded
  for (const auto& sr : records)
    for (const auto& c : sr.record.collisions)
      o << Csv(sr.record.spec.trial_id) << ',' << Csv(sr.record.spec.scenario) << ','
        << Fmt(c.t_start_s) << ',' << Fmt(c.t_end_s) << ',' << Fmt(ContactSeconds(c)) << ','
        << Fmt(c.max_depth_m * kMmPerM) << ',' << Csv(c.tube) << ',' << Csv(c.controller_state)
        << ',' << opt(c.peak_force_N) << ',' << opt(c.impulse_N_s) << '\n';
  return o.str();
}

std::string TimelineCsv(const TrialRecord& r) {
  std::ostringstream o;
  o << "t_s,state,removed_percent,tip_x_mm,tip_y_mm,tip_z_mm,min_clearance_mm,liquid_px,"
       "liquid_px_around_tip,decision,contact_force_N,step\n";
  const auto count = [](int px) { return px >= 0 ? std::to_string(px) : std::string(); };  // empty: not recorded
  for (const auto& s : r.timeline)
    o << Fmt(s.t_s) << ',' << Csv(s.state) << ',' << Fmt(s.removed_fraction * 100.0) << ','
      << Fmt(s.p_W_tip_m[0] * kMmPerM) << ',' << Fmt(s.p_W_tip_m[1] * kMmPerM) << ','
      << Fmt(s.p_W_tip_m[2] * kMmPerM) << ',' << Fmt(s.min_clearance_m * kMmPerM) << ','
      << count(s.liquid_px) << ',' << count(s.liquid_px_around_tip) << ',' << Csv(s.decision) << ','
      << (s.contact_force_N >= 0 ? Fmt(s.contact_force_N) : std::string()) << ','
      << (s.step >= 0 ? std::to_string(s.step) : std::string()) << '\n';
  return o.str();
}

std::string SummaryJson(const std::vector<StoredRecord>& records) {
  json j;
  j["statistics"] = "mean and sample standard deviation (n-1) over trials that finished or "
                    "timed out; failed trials are counted only";
  json rows = json::array();
  for (const auto& s : Summarize(records)) {
    json r = {{"scenario", s.scenario},
              {"trials", s.trials},
              {"finished", s.finished},
              {"timeouts", s.timeouts},
              {"failed", s.failed},
              {"liquid_particles", StatJson(s.liquid_particles)},
              {"liquid_mL", StatJson(s.liquid_mL)},
              {"removed_percent", StatJson(s.removed_percent)},
              {"execution_time_s", StatJson(s.execution_time_s)},
              {"actions", StatJson(s.actions)},
              {"homing_count", StatJson(s.homing_count)},
              {"ik_table_fallbacks", StatJson(s.ik_table_fallbacks)},
              {"collision_events", StatJson(s.collision_events)},
              {"max_penetration_mm", StatJson(s.max_penetration_mm)},
              {"max_contact_force_N", StatJson(s.max_contact_force_N)},
              {"controller_rate_hz", StatJson(s.controller_rate_hz)}};
    rows.push_back(r);
  }
  j["scenarios"] = rows;
  json paper = json::array();
  for (const auto& p : PaperTable2())
    paper.push_back({{"scenario", p.scenario},
                     {"label", p.label},
                     {"liquid_particles", {{"mean", p.particles_mean}, {"std", p.particles_std}}},
                     {"removed_percent", {{"mean", p.removed_percent}}},
                     {"execution_time_s", {{"mean", p.time_mean_s}, {"std", p.time_std_s}}}});
  j["paper"] = {{"citation", PaperCitation()},
                {"controller_rate_hz", {kPaperControllerRateLoHz, kPaperControllerRateHiHz}},
                {"rows", paper}};
  return j.dump(1) + "\n";
}

std::string TimelinePath(const std::string& run_dir, const std::string& trial_id) {
  return (fs::path(run_dir) / "trials" / (trial_id + ".timeline.csv")).string();
}

int RegenerateTables(const std::string& run_dir, std::vector<std::string>* unreadable) {
  std::vector<StoredRecord> records = LoadRecords(run_dir, unreadable);
  for (const auto& sr : records) {
    std::string p = TimelinePath(run_dir, sr.record.spec.trial_id);
    if (!fs::exists(p)) WriteFileAtomic(p, TimelineCsv(sr.record));
  }
  fs::path d(run_dir);
  WriteFileAtomic((d / "trials.csv").string(), TrialsCsv(records));
  WriteFileAtomic((d / "collisions.csv").string(), CollisionsCsv(records));
  WriteFileAtomic((d / "summary.json").string(), SummaryJson(records));
  return static_cast<int>(records.size());
}

}  // namespace ctcr::experiments
