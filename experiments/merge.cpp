#include "experiments/merge.h"

#include <algorithm>
#include <cctype>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "experiments/record_io.h"
#include "experiments/report.h"
#include "experiments/results.h"

namespace ctcr::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kInvocationsDir = "invocations";

// A file name from free text: letters, digits, '.', '-' and '_' stay, the rest is '_'.
std::string FileSafe(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '_';
  return out;
}

std::string InvocationName(const json& info) {
  const std::string shard = info.value("shard", std::string("0/1"));
  const auto slash = shard.find('/');
  const std::string k = slash == std::string::npos ? shard : shard.substr(0, slash);
  const std::string n = slash == std::string::npos ? "1" : shard.substr(slash + 1);
  return FileSafe(info.value("started_utc", std::string("unknown")) + "-shard" + k + "of" + n +
                  "-" + info.value("host", std::string("unknown")) + "-" +
                  std::to_string(info.value("pid", 0))) +
         ".json";
}

json ParseObject(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(source + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(source + ": expected a JSON object");
  return j;
}

// Every invocation a run directory keeps, by file name: invocations/*.json, or for a
// directory from before them its run.json as one invocation. A file that is no JSON
// object is skipped when `skipped` is given (listed there), else refused.
std::map<std::string, json> Invocations(const fs::path& dir,
                                        std::vector<std::string>* skipped = nullptr) {
  std::map<std::string, json> out;
  const fs::path inv = dir / kInvocationsDir;
  if (fs::is_directory(inv)) {
    for (const auto& e : fs::directory_iterator(inv))
      if (e.is_regular_file() && e.path().extension() == ".json" &&
          e.path().filename().string().find(".tmp.") == std::string::npos) {
        try {
          out[e.path().filename().string()] =
              ParseObject(ReadFile(e.path().string()), e.path().string());
        } catch (const std::invalid_argument& ex) {
          if (!skipped) throw;
          skipped->push_back(ex.what());
        }
      }
  } else if (fs::exists(dir / "run.json")) {
    json j = ParseObject(ReadFile((dir / "run.json").string()), (dir / "run.json").string());
    j.erase("invocations");
    out[InvocationName(j)] = j;
  }
  return out;
}

// The record without what the wall clock measured: what two runs of a trial share.
json Simulated(json j) {
  for (const char* k : kWallClockKeys) j.erase(k);
  if (j.contains("state_work"))
    for (auto& [state, work] : j["state_work"].items())
      for (const char* k : kStateWallClockKeys) work.erase(k);
  return j;
}

// The first key (top level, in the record's order) where two records differ.
std::string FirstDifference(const json& a, const json& b) {
  for (const auto& [k, v] : a.items())
    if (!b.contains(k) || b.at(k) != v) return k;
  for (const auto& [k, v] : b.items())
    if (!a.contains(k)) return k;
  return "";
}

std::set<std::string> PlanFileNames(const std::map<std::string, json>& invocations) {
  std::set<std::string> out;
  for (const auto& [name, info] : invocations)
    if (info.contains("plans") && info.at("plans").is_array())
      for (const auto& p : info.at("plans"))
        if (p.is_string()) out.insert(fs::path(p.get<std::string>()).filename().string());
  return out;
}

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
  return "[" + out + "]";
}

std::string UtcNow() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

bool SameFolder(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, ec);
}

}  // namespace

void RecordInvocation(const std::string& run_dir, const std::string& info_json) {
  const json info = ParseObject(info_json, "RecordInvocation");
  const fs::path dir(run_dir);
  WriteFileAtomic((dir / kInvocationsDir / InvocationName(info)).string(), info.dump(1) + "\n");
  json run = info;
  run["invocations"] = json::object();
  // A broken file of another invocation costs this run's run.json nothing.
  std::vector<std::string> skipped;
  for (const auto& [name, j] : Invocations(dir, &skipped)) run["invocations"][name] = j;
  WriteFileAtomic((dir / "run.json").string(), run.dump(1) + "\n");
}

MergeResult MergeRunDirs(const MergeRequest& request) {
  if (request.out_dir.empty()) throw std::invalid_argument("merge: OUT is required");
  if (request.sources.empty()) throw std::invalid_argument("merge: give at least one DIR");
  MergeResult result;

  struct Source {
    fs::path dir;
    std::string text;  // the record file as it is
    json simulated;
    std::string config;
  };
  std::map<std::string, Source> by_trial;               // trial id -> its first record
  std::map<std::string, std::pair<std::string, fs::path>> config_of;  // plan name -> config, where
  std::map<std::string, json> invocations;
  std::set<std::string> plan_files;
  std::string plan_files_from;

  // Check everything first: a refused merge writes nothing.
  for (const auto& src : request.sources) {
    const fs::path dir(src);
    if (!fs::is_directory(dir / "trials"))
      throw std::invalid_argument("merge: " + src + " is no run directory (it has no trials/)");
    std::vector<std::string> unreadable;
    const std::vector<StoredRecord> records = LoadRecords(src, &unreadable);
    if (!unreadable.empty())
      throw std::invalid_argument("merge: " + src + " has an unreadable record: " +
                                  unreadable.front());
    for (const StoredRecord& r : records) {
      const std::string& id = r.record.spec.trial_id;
      const std::string& plan = r.record.spec.plan_name;
      auto [cfg, fresh_plan] = config_of.emplace(plan, std::make_pair(r.config_json, fs::path(r.path)));
      if (!fresh_plan && cfg->second.first != r.config_json)
        throw std::invalid_argument("merge: records of plan '" + plan +
                                    "' were made with different trial: configs: " +
                                    cfg->second.second.string() + " and " + r.path +
                                    " (records from different plans)");
      Source s{dir, ReadFile(r.path), {}, r.config_json};
      s.simulated = Simulated(json::parse(s.text));
      auto [it, fresh] = by_trial.emplace(id, s);
      if (fresh) continue;
      const std::string where = FirstDifference(it->second.simulated, s.simulated);
      if (!where.empty())
        throw std::invalid_argument("merge: two different records of trial " + id + ": " +
                                    RecordPath(it->second.dir.string(), id) + " and " + r.path +
                                    " differ in '" + where + "'");
      if (!SameFolder(it->second.dir, dir)) {
        ++result.duplicates;
        result.notes.push_back("trial " + id + " is in " + it->second.dir.string() + " and " +
                               src + " with the same results; kept the first");
      }
    }
    const std::map<std::string, json> mine = Invocations(dir);
    const std::set<std::string> files = PlanFileNames(mine);
    if (!files.empty()) {
      if (!plan_files_from.empty() && files != plan_files)
        throw std::invalid_argument("merge: " + plan_files_from + " ran the plans " +
                                    Join(plan_files) + ", " + src + " ran " + Join(files) +
                                    " (records from different plans)");
      plan_files = files;
      plan_files_from = src;
    }
    for (const auto& [name, info] : mine) invocations.emplace(name, info);
  }

  const fs::path out(request.out_dir);
  fs::create_directories(out / "trials");
  for (const auto& [id, s] : by_trial) {
    if (SameFolder(s.dir, out)) continue;  // already there
    // The timeline is regenerated from the record where a source lacks it.
    if (const std::string tl = TimelinePath(s.dir.string(), id); fs::exists(tl))
      WriteFileAtomic(TimelinePath(out.string(), id), ReadFile(tl));
    WriteFileAtomic(RecordPath(out.string(), id), s.text);
    ++result.copied;
    const fs::path frames = s.dir / "frames" / id;
    if (fs::is_directory(frames) && !fs::exists(out / "frames" / id)) {
      fs::create_directories(out / "frames");
      fs::copy(frames, out / "frames" / id, fs::copy_options::recursive);
    }
  }
  for (const auto& [name, info] : invocations)
    if (!fs::exists(out / kInvocationsDir / name))
      WriteFileAtomic((out / kInvocationsDir / name).string(), info.dump(1) + "\n");

  std::vector<std::string> unreadable;
  result.records = RegenerateTables(out.string(), &unreadable);
  if (!unreadable.empty())
    throw std::runtime_error("merge: " + request.out_dir + " holds an unreadable record: " +
                             unreadable.front());
  WriteFileAtomic((out / "report.txt").string(), FormatReport(LoadRecords(out.string())));
  json run = json::object();
  run["merged_utc"] = UtcNow();
  run["merged_from"] = request.sources;
  run["plans"] = json::array();
  for (const auto& p : plan_files) run["plans"].push_back(p);
  run["trials"] = result.records;
  run["invocations"] = json::object();
  for (const auto& [name, info] : Invocations(out)) run["invocations"][name] = info;
  WriteFileAtomic((out / "run.json").string(), run.dump(1) + "\n");
  return result;
}

}  // namespace ctcr::experiments
