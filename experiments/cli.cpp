#include "experiments/cli.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>
#include <unordered_set>

#include "experiments/child_process.h"
#include "experiments/cost.h"
#include "experiments/merge.h"
#include "experiments/plan.h"
#include "experiments/record_io.h"
#include "experiments/report.h"
#include "experiments/results.h"
#include "experiments/selection.h"
#include "tools/config/config.h"

extern char** environ;

namespace ctcr::experiments {

namespace fs = std::filesystem;

namespace {

struct Selection {
  std::vector<std::string> plans;
  std::string trials;
  std::string shard = "0/1";
  std::vector<std::string> costs_from;  ///< earlier run directories (measured wall times)
};

// --costs-from must not name the directory being written: the shards of one array job
// would then read different costs as records appear, and split the trials differently.
void CheckCostsFrom(const Selection& s, const std::string& out_dir) {
  for (const auto& d : s.costs_from)
    if (!out_dir.empty() && fs::exists(out_dir) && fs::equivalent(d, out_dir))
      throw std::invalid_argument("--costs-from " + d + " is the --out directory itself; name a "
                                  "finished earlier run (the shards must all see the same costs)");
}

struct Selected {
  std::vector<PlannedTrial> trials;     ///< this shard's, longest first
  std::map<std::string, double> costs;  ///< by trial id (cost.h)
};

// The selected trials of this shard, longest first (cost.h): the order the workers take them.
Selected Select(const Selection& s) {
  const auto selected = SelectTrials(ExpandTrials(LoadPlans(s.plans)), s.trials);
  const auto costs = TrialCosts(selected, MeasuredWallSeconds(s.costs_from));
  const Shard shard = ParseShard(s.shard);
  const std::vector<int> shard_of = AssignShards(costs, shard.count);
  Selected out;
  for (std::size_t i : LongestFirst(costs))
    if (shard_of[i] == shard.index) {
      out.trials.push_back(selected[i]);
      out.costs[selected[i].spec.trial_id] = costs[i];
    }
  return out;
}

void AddCostsFrom(CLI::App* app, Selection& s) {
  app->add_option("--costs-from", s.costs_from,
                  "Earlier run directories whose records' wall times set the trials' costs for "
                  "--shard and the order of --jobs (default: particles x sim-time cap)")
      ->check(CLI::ExistingDirectory);
}

ProgressStyle StyleFromName(const std::string& name) {
  if (name == "bars") return ProgressStyle::kBars;
  if (name == "lines") return ProgressStyle::kLines;
  if (name == "quiet") return ProgressStyle::kQuiet;
  return DetectProgressStyle(STDERR_FILENO);
}

std::string UtcNow() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The processor's name, from /proc/cpuinfo ("" elsewhere): with the build it says
// which machine a run's wall times and records come from.
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto start = line.find_first_not_of(" \t", line.find(':') + 1);
      return start == std::string::npos ? "" : line.substr(start);
    }
  return "";
}

std::string HostName() {
  char buf[256] = "";
  return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string();
}

int Spawn(const std::vector<std::string>& args, std::ostream& err) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    err << "error: cannot start " << args[0] << "\n";
    return 1;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

int Notebook(const CliHooks& hooks, const std::string& dir, bool execute, std::ostream& err) {
  std::string script = hooks.notebook_script;
  if (const char* env = std::getenv("CTCR_NOTEBOOK_SCRIPT")) script = env;
  if (script.empty() || !fs::exists(script)) {
    err << "error: notebook exporter not found: '" << script << "'\n";
    return 1;
  }
  std::vector<std::string> args = {hooks.python, script, dir};
  if (!execute) args.push_back("--no-execute");
  return Spawn(args, err);
}

DatasetResult RunDataset(const DatasetFn& fn, const PlannedTrial& t, const DatasetRequest& r,
                         const ProgressFn& progress) {
  try {
    return fn(t.config, t.spec, r, progress);
  } catch (const std::exception& e) {
    DatasetResult res;
    res.status = "failed";
    res.reason = std::string("exception: ") + e.what();
    return res;
  }
}

// RunDataset in a child process (child_process.h); the child sends its progress
// (ProgressLine) and then "R <frames> <status> <reason>".
DatasetResult DatasetInChild(const DatasetFn& fn, const PlannedTrial& t, const DatasetRequest& r,
                             const ProgressFn& progress, ChildProcesses::Worker& forker) {
  DatasetResult res;
  bool reported = false;
  const ChildEnd end = forker.Run(
      [&](const SendLine& send) {
        const DatasetResult mine =
            RunDataset(fn, t, r, [&](const Progress& p) { send(ProgressLine(p)); });
        send("R " + std::to_string(mine.frames) + " " + mine.status + " " + mine.reason);
        return 0;
      },
      [&](const std::string& line) {
        Progress p;
        char status[32] = "";
        int used = 0;
        if (ParseProgressLine(line, p)) {
          progress(p);
        } else if (std::sscanf(line.c_str(), "R %d %31s %n", &res.frames, status, &used) == 2) {
          res.status = status;
          res.reason = used > 0 ? line.substr(static_cast<std::size_t>(used)) : "";
          reported = true;
        }
      });
  if (!reported) {
    res.status = "failed";
    res.reason = "crashed: the trial's process " + end.Describe();
  }
  return res;
}

// Each subcommand: its options, the function that declares them, the one that does it.

struct RunOptions {
  Selection sel;
  RunRequest req;
  std::string progress = "auto";
  bool notebook = false;
};

CLI::App* AddRun(CLI::App& app, RunOptions& o) {
  auto* run = app.add_subcommand("run", "Run the trials of one or more plans into --out");
  run->add_option("plans", o.sel.plans, "Plan files (YAML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out", o.req.out_dir, "Run directory for records and tables")->required();
  run->add_option("--trials", o.sel.trials,
                  "Selection: indices (3), ranges (0-5), ids (bowl-p0-s1) or patterns (bowl-*), "
                  "comma-separated; indices count over all plans as `list` shows them");
  run->add_option("--jobs", o.req.jobs, "Trials in parallel (threads); results do not depend on it")
      ->check(CLI::Range(1, 256));
  run->add_option("--shard", o.sel.shard,
                  "K/N: shard K of N (0 <= K < N) of the selected trials, split by cost, for "
                  "array jobs");
  AddCostsFrom(run, o.sel);
  run->add_flag("--resume", o.req.resume, "Skip trials whose record exists in --out");
  run->add_flag("--retry-failed", o.req.retry_failed, "With --resume: run failed trials again");
  run->add_flag("--frames", o.req.save_frames, "Save camera frames under --out/frames/<trial_id>");
  run->add_option("--progress", o.progress, "auto | bars | lines | quiet")
      ->check(CLI::IsMember({"auto", "bars", "lines", "quiet"}));
  run->add_flag("--notebook", o.notebook, "Write and execute the notebook when done");
  return run;
}

// run.json's entry for one invocation: what ran, where and on what.
std::string InvocationJson(const RunOptions& o, const std::string& started, std::size_t selected,
                           const RunResult& res) {
  nlohmann::json info = {{"started_utc", started},
                         {"plans", o.sel.plans},
                         {"trials_selected", selected},
                         {"ran", res.ran_ids.size()},
                         {"skipped", res.skipped_ids.size()},
                         {"failed", res.failed},
                         {"jobs", o.req.jobs},
                         {"shard", o.sel.shard},
                         {"build", CTCR_BUILD_ID},
                         {"cpu", CpuModel()},
                         {"host", HostName()},
                         {"pid", static_cast<long>(::getpid())},
                         {"wall_s", res.wall_s}};
  if (!o.sel.costs_from.empty()) info["costs_from"] = o.sel.costs_from;
  return info.dump();
}

int DoRun(RunOptions o, const CliHooks& hooks, std::ostream& out, std::ostream& err) {
  CheckCostsFrom(o.sel, o.req.out_dir);
  const Selected sel = Select(o.sel);
  const auto& trials = sel.trials;
  const std::string started = UtcNow();
  RunResult res;
  {
    ProgressDisplay display(err, StyleFromName(o.progress), static_cast<int>(trials.size()));
    display.SetCosts(sel.costs);
    o.req.process_per_trial = hooks.process_per_trial;
    res = RunTrials(trials, hooks.trial, o.req, display);
  }
  for (const auto& u : res.unreadable) err << "warning: tables leave out " << u << "\n";
  auto records = LoadRecords(o.req.out_dir);
  RecordInvocation(o.req.out_dir, InvocationJson(o, started, trials.size(), res));
  WriteFileAtomic((fs::path(o.req.out_dir) / "report.txt").string(), FormatReport(records));
  out << FormatTable2(records);
  char buf[160];
  std::snprintf(buf, sizeof buf, "\nran %zu, skipped %zu, failed %d; wall %.1f s; results in ",
                res.ran_ids.size(), res.skipped_ids.size(), res.failed, res.wall_s);
  out << buf << o.req.out_dir << "\n";
  // A batch job sees only the exit status: failed trials (a killed child, an
  // unwritable cache) and an empty selection are not success.
  const int status = res.failed > 0 || trials.empty() ? 1 : 0;
  if (trials.empty()) err << "error: no trial selected\n";
  if (!o.notebook) return status;
  const int notebook_status = Notebook(hooks, o.req.out_dir, true, err);
  return status != 0 ? status : notebook_status;
}

struct ReportOptions {
  std::string dir;
  bool no_write = false;
};

CLI::App* AddReport(CLI::App& app, ReportOptions& o) {
  auto* report = app.add_subcommand("report", "Table II vs the paper and the collision analysis");
  report->add_option("dir", o.dir, "Run directory")->required()->check(CLI::ExistingDirectory);
  report->add_flag("--no-write", o.no_write,
                   "Do not regenerate the tables and report.txt (read-only directory)");
  return report;
}

int DoReport(const ReportOptions& o, std::ostream& out, std::ostream& err) {
  std::vector<std::string> unreadable;
  auto records = LoadRecords(o.dir, &unreadable);
  for (const auto& u : unreadable) err << "warning: skipped " << u << "\n";
  // Pointed at a folder of something else (the system's temporary folder), it wrote
  // tables into it.
  if (records.empty())
    throw std::invalid_argument(o.dir + " holds no trial records (" + o.dir +
                                "/trials/*.json): not a run directory; nothing written");
  std::string text = FormatReport(records);
  if (!o.no_write) {
    // Shards of one run directory each wrote tables of what they saw;
    // the records are the truth, so bring every table up to date.
    RegenerateTables(o.dir);
    WriteFileAtomic((fs::path(o.dir) / "report.txt").string(), text);
  }
  out << text;
  return 0;
}

struct DatasetOptions {
  Selection sel;
  std::string out;
  DatasetRequest req;
  int jobs = 1;
};

CLI::App* AddDataset(CLI::App& app, DatasetOptions& o) {
  auto* dataset = app.add_subcommand("dataset", "Frames and labels for segmentation training");
  dataset->add_option("plans", o.sel.plans, "Plan files (YAML)")->required()->check(CLI::ExistingFile);
  dataset->add_option("--out", o.out, "Dataset directory")->required();
  dataset->add_option("--trials", o.sel.trials, "Selection, as for run");
  dataset->add_option("--shard", o.sel.shard, "K/N, as for run");
  AddCostsFrom(dataset, o.sel);
  dataset->add_option("--jobs", o.jobs, "Trials in parallel (threads)")->check(CLI::Range(1, 256));
  dataset->add_option("--frame-rate-hz", o.req.frame_rate_hz, "Hz; 0 = every camera frame")
      ->check(CLI::Range(0.0, 1000.0));
  return dataset;
}

// One dataset trial, never throwing: an error of its own (a folder it cannot
// create, a child process that cannot start) fails it, and the others go on.
DatasetResult DatasetTrial(const DatasetOptions& o, const CliHooks& hooks, const PlannedTrial& t,
                           const ProgressFn& progress, ChildProcesses::Worker& forker) {
  DatasetRequest r = o.req;
  r.out_dir = (fs::path(o.out) / t.spec.trial_id).string();
  DatasetResult res;
  try {
    std::error_code ec;
    fs::create_directories(r.out_dir, ec);
    if (ec) throw std::runtime_error("cannot create " + r.out_dir + ": " + ec.message());
    return hooks.process_per_trial ? DatasetInChild(hooks.dataset, t, r, progress, forker)
                                   : RunDataset(hooks.dataset, t, r, progress);
  } catch (const std::exception& e) {
    res.reason = e.what();
  } catch (...) {
    res.reason = "unknown exception";
  }
  return res;
}

int DoDataset(const DatasetOptions& o, const CliHooks& hooks, std::ostream& err) {
  const Selected sel = Select(o.sel);
  const auto& trials = sel.trials;
  ProgressDisplay display(err, DetectProgressStyle(STDERR_FILENO), static_cast<int>(trials.size()));
  display.SetCosts(sel.costs);
  std::atomic<std::size_t> next{0};
  std::atomic<int> failed{0};
  ChildProcesses children;
  children.RunWorkers(o.jobs, [&](ChildProcesses::Worker& forker) {
    for (std::size_t i; (i = next++) < trials.size();) {
      const auto& t = trials[i];
      display.Start(t.spec.trial_id);
      const DatasetResult res = DatasetTrial(
          o, hooks, t, [&](const Progress& p) { display.Update(t.spec.trial_id, p); }, forker);
      if (res.status != "finished") ++failed;
      display.Finish(t.spec.trial_id, res.status + ", " + std::to_string(res.frames) + " frames" +
                                          (res.reason.empty() ? "" : ": " + res.reason));
    }
  });
  return failed ? 1 : 0;
}

struct NotebookOptions {
  std::string dir;
  bool no_execute = false;
};

CLI::App* AddNotebook(CLI::App& app, NotebookOptions& o) {
  auto* notebook = app.add_subcommand("notebook", "Write DIR/notebook.ipynb and execute it to HTML");
  notebook->add_option("dir", o.dir, "Run directory")->required()->check(CLI::ExistingDirectory);
  notebook->add_flag("--no-execute", o.no_execute, "Only write the .ipynb");
  return notebook;
}

CLI::App* AddMerge(CLI::App& app, MergeRequest& o) {
  auto* merge = app.add_subcommand(
      "merge", "Combine run directories (an array job's shards) into OUT and rebuild its tables");
  merge->add_option("out", o.out_dir, "Result directory (created; may be one of DIR)")->required();
  merge->add_option("dirs", o.sources, "Run directories to combine")
      ->required()
      ->check(CLI::ExistingDirectory);
  return merge;
}

int DoMerge(const MergeRequest& o, std::ostream& out, std::ostream& err) {
  const MergeResult res = MergeRunDirs(o);
  for (const auto& n : res.notes) err << "note: " << n << "\n";
  out << FormatTable2(LoadRecords(o.out_dir));
  out << "\nmerged " << res.records << " trial records from " << o.sources.size() << " director"
      << (o.sources.size() == 1 ? "y" : "ies") << " into " << o.out_dir << "\n";
  return 0;
}

CLI::App* AddList(CLI::App& app, Selection& o) {
  auto* list = app.add_subcommand("list", "List the trials of plans with their indices");
  list->add_option("plans", o.plans, "Plan files (YAML)")->required()->check(CLI::ExistingFile);
  list->add_option("--trials", o.trials, "Selection, as for run");
  list->add_option("--shard", o.shard, "K/N, as for run");
  AddCostsFrom(list, o);
  return list;
}

// Every trial of the plans in their order with the index that --trials counts,
// those of this selection and shard only; linear in the plans' size.
int DoList(const Selection& o, std::ostream& out) {
  const auto all = ExpandTrials(LoadPlans(o.plans));
  std::unordered_set<std::string> chosen;
  for (const auto& c : Select(o).trials) chosen.insert(c.spec.trial_id);
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (!chosen.count(all[i].spec.trial_id)) continue;
    out << i << "\t" << all[i].spec.trial_id << "\t" << all[i].spec.scenario << "\tplacement "
        << all[i].spec.placement << "\tseed " << all[i].spec.seed << "\n";
  }
  return 0;
}

int DoDescribe(std::ostream& out) {
  for (const auto& f : config::Describe<TrialConfig>())
    out << "trial." << f.key_path << "\t" << f.type << "\tdefault " << f.default_value << "\t" << f.range
        << "\t" << f.description << "\n";
  return 0;
}

}  // namespace

int RunCli(int argc, char** argv, const CliHooks& hooks, std::ostream& out, std::ostream& err) {
  CLI::App app{"ctcr-suction: the paper's suction experiments, reports and notebooks"};
  app.require_subcommand(1);
  RunOptions run_o;
  ReportOptions report_o;
  DatasetOptions dataset_o;
  NotebookOptions notebook_o;
  MergeRequest merge_o;
  Selection list_o;
  const auto* run = AddRun(app, run_o);
  const auto* report = AddReport(app, report_o);
  const auto* dataset = AddDataset(app, dataset_o);
  const auto* notebook = AddNotebook(app, notebook_o);
  const auto* merge = AddMerge(app, merge_o);
  const auto* list = AddList(app, list_o);
  const auto* describe = app.add_subcommand("describe", "Keys of a plan's trial: section");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e, out, err);
  }
  try {
    if (*run) return DoRun(run_o, hooks, out, err);
    if (*report) return DoReport(report_o, out, err);
    if (*dataset) return DoDataset(dataset_o, hooks, err);
    if (*notebook) return Notebook(hooks, notebook_o.dir, !notebook_o.no_execute, err);
    if (*merge) return DoMerge(merge_o, out, err);
    if (*list) return DoList(list_o, out);
    if (*describe) return DoDescribe(out);
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace ctcr::experiments
