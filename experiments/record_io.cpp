#include "experiments/record_io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

namespace ctcr::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "ctcr-suction-trial-record/1";

// Walks a Serialize list into JSON (one overload per field kind of tools/config).
class JsonConfigWriter {
 public:
  explicit JsonConfigWriter(json* j) : j_(j) {}
  template <class T>
    requires(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>)
  void operator()(const char* key, T& v, double, double, const char*) {
    (*j_)[key] = v;
  }
  void operator()(const char* key, bool& v, const char*) { (*j_)[key] = v; }
  void operator()(const char* key, std::string& v, const char*) { (*j_)[key] = v; }
  void Choice(const char* key, std::string& v, std::initializer_list<const char*>, const char*) {
    (*j_)[key] = v;
  }
  template <class S>
    requires requires(S& s, JsonConfigWriter& w) { s.Serialize(w); }
  void operator()(const char* key, S& s, const char*) {
    json sub = json::object();
    JsonConfigWriter w(&sub);
    s.Serialize(w);
    (*j_)[key] = sub;
  }
  template <class S>
    requires requires(S& s, JsonConfigWriter& w) { s.Serialize(w); }
  void operator()(const char* key, std::vector<S>& v, const char*) {
    json arr = json::array();
    for (auto& s : v) {
      json sub = json::object();
      JsonConfigWriter w(&sub);
      s.Serialize(w);
      arr.push_back(sub);
    }
    (*j_)[key] = arr;
  }
  template <class C>
    requires requires(C c) { c.begin(); c.size(); typename C::value_type; } &&
             std::is_arithmetic_v<typename C::value_type>
  void operator()(const char* key, C& v, double, double, const char*) {
    json arr = json::array();
    for (auto x : v) arr.push_back(x);
    (*j_)[key] = arr;
  }

 private:
  json* j_;
};

// JSON has no NaN/inf: nlohmann writes null, we read null back as NaN.
double Num(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}

// An integer of type T, exactly: nlohmann's get<int>() converted a float such as 1e30
// with a static_cast (undefined behaviour) and wrapped a seed of -7 to 2^64 - 7 (both
// found by fuzz_record). A float, or an integer outside T's range, is refused.
template <class T>
T IntValue(const json& v, const std::string& key) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (std::in_range<T>(u)) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (std::in_range<T>(i)) return static_cast<T>(i);
  }
  throw std::invalid_argument("key '" + key + "': expected an integer in [" +
                              std::to_string(std::numeric_limits<T>::min()) + ", " +
                              std::to_string(std::numeric_limits<T>::max()) + "], got " +
                              v.dump());
}
template <class T>
T Int(const json& j, const char* key) {
  return IntValue<T>(j.at(key), key);
}
// The same where a key may be absent (records written before it): `fallback` then.
template <class T>
T IntOr(const json& j, const char* key, T fallback) {
  return j.contains(key) ? Int<T>(j, key) : fallback;
}

}  // namespace

std::string ConfigToJson(const TrialConfig& config) {
  json j = json::object();
  TrialConfig copy = config;
  JsonConfigWriter w(&j);
  copy.Serialize(w);
  return j.dump();
}

std::string RecordToJson(const TrialRecord& r, const std::string& config_json, double wall_s) {
  json j;
  j["format"] = kFormat;
  j["spec"] = {{"plan_name", r.spec.plan_name},
               {"scenario", r.spec.scenario},
               {"placement", r.spec.placement},
               {"seed", r.spec.seed},
               {"trial_id", r.spec.trial_id}};
  j["config"] = config_json.empty() ? json::object() : json::parse(config_json);
  j["status"] = r.status;
  j["reason"] = r.reason;
  j["liquid_particles"] = r.liquid_particles;
  j["liquid_mL"] = r.liquid_mL;
  j["removed_percent"] = r.removed_percent;
  if (r.film_mL) j["film_mL"] = *r.film_mL;
  if (r.spilled_mL) j["spilled_mL"] = *r.spilled_mL;
  j["execution_time_s"] = r.execution_time_s;
  if (r.world_steps) j["world_steps"] = *r.world_steps;
  if (r.world_dt_s) j["world_dt_s"] = *r.world_dt_s;
  j["actions"] = r.actions;
  j["homing_count"] = r.homing_count;
  j["ik_table_fallbacks"] = r.ik_table_fallbacks;
  j["max_penetration_m"] = r.max_penetration_m;
  if (r.max_contact_force_N) j["max_contact_force_N"] = *r.max_contact_force_N;
  if (r.actuator_stalls) j["actuator_stalls"] = *r.actuator_stalls;
  if (r.load_cell_removed_g) j["load_cell_removed_g"] = *r.load_cell_removed_g;
  if (r.sink_removed_g) j["sink_removed_g"] = *r.sink_removed_g;
  j["controller_rate_hz"] = r.controller_rate_hz;
  j["state_durations_s"] = json::object();
  for (const auto& [k, v] : r.state_durations_s) j["state_durations_s"][k] = v;
  j["state_work"] = json::object();
  for (const auto& [k, v] : r.state_work) {
    json& w = j["state_work"][k];
    w = {{"fluid_substeps", v.fluid_substeps},
         {"solver_iterations", v.solver_iterations},
         {"world_step_wall_s", v.world_step_wall_s}};
    if (v.fluid_particle_substeps) w["fluid_particle_substeps"] = *v.fluid_particle_substeps;
    if (v.world_steps) w["world_steps"] = *v.world_steps;
    if (v.fluid_asleep_s > 0.0) w["fluid_asleep_s"] = v.fluid_asleep_s;  // only where it slept
  }
  if (r.warnings)
    j["warnings"] = {{"world_fk_failures", r.warnings->world_fk_failures},
                     {"fluid_unconverged_solves", r.warnings->fluid_unconverged_solves},
                     {"controller_fk_failures", r.warnings->controller_fk_failures},
                     {"ik_failures", r.warnings->ik_failures}};
  if (!r.faults.empty()) j["faults"] = r.faults;  // only where faults were injected
  if (!r.scene_hash.empty()) j["scene_hash"] = r.scene_hash;
  if (!r.build.empty()) j["build"] = r.build;
  json col = json::array();
  for (const auto& c : r.collisions) {
    col.push_back({{"t_start_s", c.t_start_s},
                   {"t_end_s", c.t_end_s},
                   {"max_depth_m", c.max_depth_m},
                   {"tube", c.tube},
                   {"controller_state", c.controller_state}});
    if (c.duration_s) col.back()["duration_s"] = *c.duration_s;
    if (c.peak_force_N) col.back()["peak_force_N"] = *c.peak_force_N;
    if (c.impulse_N_s) col.back()["impulse_N_s"] = *c.impulse_N_s;
    if (c.start_step) col.back()["start_step"] = *c.start_step;
    if (c.end_step) col.back()["end_step"] = *c.end_step;
  }
  j["collisions"] = col;
  json tl = json::array();
  for (const auto& s : r.timeline) {
    json e = {{"t_s", s.t_s},
              {"state", s.state},
              {"removed_fraction", s.removed_fraction},
              {"p_W_tip_m", {s.p_W_tip_m[0], s.p_W_tip_m[1], s.p_W_tip_m[2]}},
              {"min_clearance_m", s.min_clearance_m},
              {"decision", s.decision}};
    if (s.step >= 0) e["step"] = s.step;                // not recorded: left out, as read
    if (s.liquid_px >= 0) e["liquid_px"] = s.liquid_px;
    if (s.liquid_px_around_tip >= 0) e["liquid_px_around_tip"] = s.liquid_px_around_tip;
    if (s.contact_force_N >= 0) e["contact_force_N"] = s.contact_force_N;
    tl.push_back(std::move(e));
  }
  j["timeline"] = tl;
  j["wall_s"] = wall_s;
  return j.dump(1) + "\n";
}

StoredRecord RecordFromJson(const std::string& text, const std::string& source) {
  StoredRecord out;
  out.path = source;
  try {
    json j = json::parse(text);
    if (j.value("format", "") != kFormat)
      throw std::invalid_argument("not a " + std::string(kFormat) + " file");
    TrialRecord& r = out.record;
    const json& s = j.at("spec");
    r.spec.plan_name = s.at("plan_name").get<std::string>();
    r.spec.scenario = s.at("scenario").get<std::string>();
    r.spec.placement = Int<int>(s, "placement");
    r.spec.seed = Int<std::uint64_t>(s, "seed");
    r.spec.trial_id = s.at("trial_id").get<std::string>();
    out.config_json = j.at("config").dump();
    r.status = j.at("status").get<std::string>();
    r.reason = j.at("reason").get<std::string>();
    r.liquid_particles = Int<int>(j, "liquid_particles");
    r.liquid_mL = Num(j, "liquid_mL");
    r.removed_percent = Num(j, "removed_percent");
    if (j.contains("film_mL")) r.film_mL = Num(j, "film_mL");
    if (j.contains("spilled_mL")) r.spilled_mL = Num(j, "spilled_mL");
    r.execution_time_s = Num(j, "execution_time_s");
    if (j.contains("world_steps")) r.world_steps = Int<std::int64_t>(j, "world_steps");
    if (j.contains("world_dt_s")) r.world_dt_s = Num(j, "world_dt_s");
    r.actions = Int<int>(j, "actions");
    r.homing_count = Int<int>(j, "homing_count");
    r.ik_table_fallbacks = Int<int>(j, "ik_table_fallbacks");
    r.max_penetration_m = Num(j, "max_penetration_m");
    if (j.contains("max_contact_force_N")) r.max_contact_force_N = Num(j, "max_contact_force_N");
    if (j.contains("actuator_stalls")) r.actuator_stalls = Int<std::int64_t>(j, "actuator_stalls");
    if (j.contains("load_cell_removed_g")) r.load_cell_removed_g = Num(j, "load_cell_removed_g");
    if (j.contains("sink_removed_g")) r.sink_removed_g = Num(j, "sink_removed_g");
    r.controller_rate_hz = Num(j, "controller_rate_hz");
    for (const auto& [k, v] : j.at("state_durations_s").items())
      r.state_durations_s[k] = v.is_null() ? std::numeric_limits<double>::quiet_NaN()
                                           : v.get<double>();
    if (j.contains("state_work"))  // records before it have none
      for (const auto& [k, v] : j.at("state_work").items()) {
        StateWork& w = r.state_work[k];
        w.fluid_substeps = Int<std::int64_t>(v, "fluid_substeps");
        w.solver_iterations = Int<std::int64_t>(v, "solver_iterations");
        w.fluid_particle_substeps =  // records before it have none
            v.contains("fluid_particle_substeps")
                ? std::optional(Int<std::int64_t>(v, "fluid_particle_substeps"))
                : std::nullopt;
        w.world_step_wall_s = Num(v, "world_step_wall_s");
        w.world_steps = v.contains("world_steps")  // records before it have none
                            ? std::optional(Int<std::int64_t>(v, "world_steps"))
                            : std::nullopt;
        if (v.contains("fluid_asleep_s")) w.fluid_asleep_s = Num(v, "fluid_asleep_s");
      }
    if (j.contains("warnings")) {  // records before them have none
      const json& v = j.at("warnings");
      TrialWarnings w;
      w.world_fk_failures = Int<std::int64_t>(v, "world_fk_failures");
      w.fluid_unconverged_solves = Int<std::int64_t>(v, "fluid_unconverged_solves");
      w.controller_fk_failures = Int<int>(v, "controller_fk_failures");
      w.ik_failures = Int<int>(v, "ik_failures");
      r.warnings = w;
    }
    if (j.contains("faults"))
      for (const auto& [k, v] : j.at("faults").items())
        r.faults[k] = IntValue<std::int64_t>(v, "faults." + k);
    if (j.contains("scene_hash")) r.scene_hash = j.at("scene_hash").get<std::string>();
    if (j.contains("build")) r.build = j.at("build").get<std::string>();
    // Records written before the contact duration get it from their world step (0: none
    // in the config).
    const json& cfg = j.at("config");
    const double world_dt_s = cfg.contains("world") && cfg.at("world").contains("dt_s")
                                  ? cfg.at("world").at("dt_s").get<double>()
                                  : 0.0;
    for (const auto& c : j.at("collisions")) {
      CollisionEvent e;
      e.t_start_s = Num(c, "t_start_s");
      e.t_end_s = Num(c, "t_end_s");
      e.max_depth_m = Num(c, "max_depth_m");
      e.tube = c.at("tube").get<std::string>();
      e.controller_state = c.at("controller_state").get<std::string>();
      if (c.contains("duration_s")) {
        e.duration_s = Num(c, "duration_s");
      } else if (world_dt_s > 0.0) {
        // The steps in contact from the step times, as the engine counts them
        // (ContactEventLog), times the world step.
        // In double: an int overflowed for a span of 2^31 steps (a record edited by hand
        // or cut short), and llround of a non-finite span is unspecified. The same value
        // as the integer count for every span a trial records.
        const double steps = std::round((e.t_end_s - e.t_start_s) / world_dt_s) + 1.0;
        if (std::isfinite(steps)) e.duration_s = steps * world_dt_s;
      }
      if (c.contains("peak_force_N")) e.peak_force_N = Num(c, "peak_force_N");
      if (c.contains("impulse_N_s")) e.impulse_N_s = Num(c, "impulse_N_s");
      if (c.contains("start_step")) e.start_step = Int<std::int64_t>(c, "start_step");
      if (c.contains("end_step")) e.end_step = Int<std::int64_t>(c, "end_step");
      r.collisions.push_back(e);
    }
    for (const auto& t : j.at("timeline")) {
      TimelineSample s2;
      s2.t_s = Num(t, "t_s");
      s2.state = t.at("state").get<std::string>();
      s2.removed_fraction = Num(t, "removed_fraction");
      const json& p = t.at("p_W_tip_m");
      for (int k = 0; k < 3; ++k)
        s2.p_W_tip_m[k] = p.at(k).is_null() ? std::numeric_limits<double>::quiet_NaN()
                                            : p.at(k).get<double>();
      s2.min_clearance_m = Num(t, "min_clearance_m");
      s2.decision = t.value("decision", std::string());  // records before it have none
      s2.step = IntOr<std::int64_t>(t, "step", -1);     // nor this
      s2.liquid_px = IntOr(t, "liquid_px", -1);          // nor these
      s2.liquid_px_around_tip = IntOr(t, "liquid_px_around_tip", -1);
      s2.contact_force_N = t.contains("contact_force_N") ? Num(t, "contact_force_N") : -1.0;
      r.timeline.push_back(s2);
    }
    out.wall_s = Num(j, "wall_s");
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": not a trial record: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return out;
}

namespace {

std::string ErrnoText() { return std::strerror(errno); }

// fsync of the folder that holds a renamed file, so that the new name survives a crash
// too. Filesystems without it for folders (EINVAL, ENOTSUP) are left as they are.
void SyncFolder(const fs::path& folder) {
  const std::string dir = folder.empty() ? "." : folder.string();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open folder " + dir + ": " + ErrnoText());
  const bool ok = ::fsync(fd) == 0 || errno == EINVAL || errno == ENOTSUP;
  const std::string why = ok ? "" : ErrnoText();
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot sync folder " + dir + ": " + why);
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& text) {
  static std::atomic<unsigned long> counter{0};
  fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = TempFileName(path, counter++);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp + ": " + ErrnoText());
  std::size_t done = 0;
  while (done < text.size()) {
    ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;  // a signal before anything was written
    if (n < 0) {
      const std::string why = ErrnoText();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("write failed: " + tmp + ": " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  // fsync so that a rename after a crash never points at an empty file.
  const bool synced = ::fsync(fd) == 0;
  std::string flush_error = synced ? "" : ErrnoText();
  if (::close(fd) != 0 && synced) flush_error = ErrnoText();  // closed either way
  if (!flush_error.empty()) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("flush failed: " + tmp + ": " + flush_error);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = ErrnoText();
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + why);
  }
  SyncFolder(target.parent_path());
}

namespace {

std::string HostName() {
  char buf[256] = "";
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown-host";
  std::string h = buf;
  for (char& c : h)  // a file name, whatever the host calls itself
    if (c == '/' || c == '\\' || std::isspace(static_cast<unsigned char>(c))) c = '_';
  return h;
}

const std::string& ThisHost() {
  static const std::string host = HostName();
  return host;
}

bool ProcessRuns(long pid) {
  return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

// Splits "<x>.tmp.<host>.<pid>.<n>" (the host may hold dots); false for other names.
bool ParseTempName(const std::string& name, std::string& host, long& pid) {
  const auto at = name.find(".tmp.");
  if (at == std::string::npos) return false;
  const std::string rest = name.substr(at + 5);
  const auto last = rest.rfind('.');
  if (last == std::string::npos || last == 0) return false;
  const auto mid = rest.rfind('.', last - 1);
  if (mid == std::string::npos || mid == 0) return false;
  const std::string pid_text = rest.substr(mid + 1, last - mid - 1);
  const std::string n_text = rest.substr(last + 1);
  const auto digits = [](const std::string& t) {
    return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(pid_text) || !digits(n_text) || pid_text.size() > 18) return false;
  host = rest.substr(0, mid);
  pid = std::stol(pid_text);
  return true;
}

}  // namespace

std::string TempFileName(const std::string& path, unsigned long n) {
  return path + ".tmp." + ThisHost() + "." + std::to_string(::getpid()) + "." + std::to_string(n);
}

int RemoveStaleTempFiles(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  int removed = 0;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") == std::string::npos || !e.is_regular_file(ec)) continue;
    const auto mtime = fs::last_write_time(e.path(), ec);
    if (ec) continue;  // gone meanwhile: renamed by its writer
    const double age_s = std::chrono::duration<double>(now - mtime).count();
    std::string host;
    long pid = 0;
    const bool ours = ParseTempName(name, host, pid) && host == ThisHost();
    const bool stale = ours ? !ProcessRuns(pid) : age_s > kStaleTempFileAgeS;
    if (stale && fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string RecordPath(const std::string& run_dir, const std::string& trial_id) {
  return (fs::path(run_dir) / "trials" / (trial_id + ".json")).string();
}

std::vector<StoredRecord> LoadRecords(const std::string& run_dir,
                                      std::vector<std::string>* unreadable) {
  std::vector<StoredRecord> out;
  fs::path dir = fs::path(run_dir) / "trials";
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".json") continue;
    try {
      out.push_back(RecordFromJson(ReadFile(e.path().string()), e.path().string()));
    } catch (const std::exception& ex) {
      if (unreadable) unreadable->push_back(ex.what());
    }
  }
  std::sort(out.begin(), out.end(), [](const StoredRecord& a, const StoredRecord& b) {
    const TrialSpec& x = a.record.spec;
    const TrialSpec& y = b.record.spec;
    if (x.plan_name != y.plan_name) return x.plan_name < y.plan_name;
    if (x.placement != y.placement) return x.placement < y.placement;
    return x.seed < y.seed;
  });
  return out;
}

}  // namespace ctcr::experiments
