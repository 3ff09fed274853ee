#include "experiments/plan.h"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <limits>
#include <set>
#include <stdexcept>

#include "scenes/scenario.h"
#include "tools/config/config.h"

namespace ctcr::experiments {

namespace fs = std::filesystem;
using config::Node;
using config::Reader;

namespace {

// A bound for the YAML layer only: each placement is then checked against its scenario's
// own placements (scenes/data/<scenario>.yaml; the paper's have 4, a user may add more).
constexpr int kMaxPlacement = 1 << 20;
// Seeds stay exactly representable through the YAML layer's double path.
constexpr double kMaxSeed = 9007199254740992.0;  // 2^53

// Both keys of a trial entry are required: `{placement: 1}` ran seed 0, a trial
// nobody asked for. The defaults lie outside the keys' ranges, so only an absent
// key leaves one.
constexpr int kNoPlacement = -1;
constexpr std::uint64_t kNoSeed = std::numeric_limits<std::uint64_t>::max();
// A plan's trials at most: a million seeds took `list` 10 GB, and no run of ours comes
// near it (Table II has 32; a 16-task array job of the 0.5 mm plan 2 each).
constexpr std::size_t kMaxTrialsPerPlan = 10000;

struct TrialEntry {
  int placement = kNoPlacement;
  std::uint64_t seed = kNoSeed;
  template <class A>
  void Serialize(A& a) {
    a("placement", placement, 0, kMaxPlacement, "Index into the scenario's placements");
    a("seed", seed, 0, kMaxSeed, "Seed of every random draw of the trial");
  }
  std::string Check() const {
    if (placement == kNoPlacement) return "placement: missing (required)";
    if (seed == kNoSeed) return "seed: missing (required)";
    return "";
  }
};

const std::vector<std::string> kLeafKeys = {"name", "scenario", "placements", "seeds", "trials",
                                            "trial"};
// No `name`: an including plan yields its included plans, each under its own name (the
// prefix of its trial ids and the `plan` field of its records).
const std::vector<std::string> kIncluderKeys = {"include", "trial"};

std::string JoinKeys(const std::vector<std::string>& keys) {
  std::string s;
  for (std::size_t i = 0; i < keys.size(); ++i) s += (i ? ", " : "") + keys[i];
  return s;
}

void CheckKeys(const Node& root, const std::vector<std::string>& allowed, const std::string& kind) {
  for (const auto& k : root.Keys())
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      config::detail::Fail(root.Child(k), k,
                           "unknown key in a " + kind + "; allowed keys here: " + JoinKeys(allowed));
}

void LoadRecursive(const fs::path& path, const std::vector<Node>& overrides,
                   std::vector<fs::path>& stack, std::vector<Plan>& out) {
  fs::path canon = fs::weakly_canonical(path);
  if (std::find(stack.begin(), stack.end(), canon) != stack.end())
    throw std::invalid_argument(path.string() + ": include cycle (" + canon.string() +
                                " includes itself)");
  Node root = Node::ParseFile(path.string());  // throws naming the file
  if (!root.IsMap()) config::detail::Fail(root, "<root>", "a plan must be a map of keys");
  stack.push_back(canon);

  Node include = root.Child("include");
  if (include.valid()) {
    if (Node name = root.Child("name"); name.valid())
      config::detail::Fail(name, "name",
                           "a plan with include: has no name of its own (its trials keep the "
                           "included plans' names, the prefix of their ids); remove it, or name "
                           "the leaf plan");
    CheckKeys(root, kIncluderKeys, "plan with include:");
    if (!include.IsSequence() || include.size() == 0)
      config::detail::Fail(include, "include", "expected a non-empty list of plan files");
    std::vector<Node> next = overrides;
    Node trial = root.Child("trial");
    if (trial.valid()) next.insert(next.begin(), trial);  // innermost override first
    for (std::size_t i = 0; i < include.size(); ++i) {
      Node item = include.At(i);
      if (!item.IsScalar())
        config::detail::Fail(item, "include[" + std::to_string(i) + "]", "expected a file name");
      fs::path child = path.parent_path() / item.Scalar();
      // A name the file system refuses (a part over 255 bytes) is an error
      // of the plan too, not of the program.
      std::error_code ec;
      if (!fs::exists(child, ec))
        config::detail::Fail(item, "include[" + std::to_string(i) + "]",
                             "file '" + child.string() + "' " + (ec ? "cannot be looked up: " + ec.message()
                                                                    : std::string("does not exist")));
      LoadRecursive(child, next, stack, out);
    }
    stack.pop_back();
    return;
  }

  CheckKeys(root, kLeafKeys, "plan");
  Plan plan;
  plan.file = path.string();
  plan.name = path.stem().string();
  std::vector<int> placements;
  std::vector<std::uint64_t> seeds;
  std::vector<TrialEntry> entries;
  Reader r(root, "");
  r("name", plan.name, "Plan name, prefix of its trial ids");
  plan.scenario.clear();
  r.Choice("scenario", plan.scenario, {"bowl", "two_spheres", "terrain_flat", "terrain_curved"},
           "Phantom of the paper");
  r("placements", placements, 0, kMaxPlacement, "Placements, crossed with seeds");
  r("seeds", seeds, 0, kMaxSeed, "Seeds, crossed with placements");
  r("trials", entries, "Explicit {placement, seed} trials");
  r("trial", plan.trial, "Trial settings (TrialConfig)");
  if (plan.scenario.empty()) config::detail::Fail(root, "scenario", "missing (required)");
  if (plan.name.empty() ||
      plan.name.find_first_of("/\\ \t") != std::string::npos)
    config::detail::Fail(root.Child("name"), "name",
                         "value '" + plan.name + "' must be non-empty without '/' or spaces");
  if (placements.empty() != seeds.empty())
    config::detail::Fail(root.Child(placements.empty() ? "seeds" : "placements"),
                         placements.empty() ? "seeds" : "placements",
                         "placements and seeds go together (every placement x every seed)");
  if (placements.size() * seeds.size() + entries.size() > kMaxTrialsPerPlan)
    config::detail::Fail(root, "<root>",
                         std::to_string(placements.size() * seeds.size() + entries.size()) +
                             " trials in one plan; at most " + std::to_string(kMaxTrialsPerPlan) +
                             " (split it into plans)");
  // Overrides from including files, innermost first; absent keys keep values.
  for (const Node& o : overrides) Reader::ReadStruct(o, "trial", plan.trial);

  // Only the count of placements: the trial loads the whole scenario (LoadScenario, whose
  // check builds the phantom) when it runs.
  const int scenario_placements =
      static_cast<int>(scenes::LoadScenarioSettings(plan.scenario).placements.size());
  std::set<std::string> ids;
  auto add = [&](int placement, std::uint64_t seed, const Node& where, const std::string& key) {
    if (placement >= scenario_placements)
      config::detail::Fail(where, key,
                           "placement " + std::to_string(placement) + " is out of range [0, " +
                               std::to_string(scenario_placements - 1) + "]: scenario '" +
                               plan.scenario + "' has " + std::to_string(scenario_placements) +
                               " placements (scenes/data/" + plan.scenario + ".yaml)");
    TrialSpec s;
    s.plan_name = plan.name;
    s.scenario = plan.scenario;
    s.placement = placement;
    s.seed = seed;
    s.trial_id = MakeTrialId(plan.name, placement, seed);
    if (!ids.insert(s.trial_id).second)
      config::detail::Fail(where, key, "duplicate trial " + s.trial_id);
    plan.trials.push_back(s);
  };
  for (int p : placements)
    for (std::uint64_t s : seeds) add(p, s, root.Child("placements"), "placements");
  for (std::size_t i = 0; i < entries.size(); ++i)
    add(entries[i].placement, entries[i].seed, root.Child("trials").At(i).Child("placement"),
        "trials[" + std::to_string(i) + "].placement");
  if (plan.trials.empty())
    config::detail::Fail(root, "trials", "the plan has no trials (give placements + seeds or trials)");
  out.push_back(std::move(plan));
  stack.pop_back();
}

}  // namespace

std::string MakeTrialId(const std::string& plan_name, int placement, std::uint64_t seed) {
  return plan_name + "-p" + std::to_string(placement) + "-s" + std::to_string(seed);
}

std::vector<Plan> LoadPlanFile(const std::string& path) {
  if (!fs::exists(path)) throw std::invalid_argument(path + ": plan file does not exist");
  std::vector<Plan> out;
  std::vector<fs::path> stack;
  LoadRecursive(fs::path(path), {}, stack, out);
  std::set<std::string> names;
  for (const auto& p : out)
    if (!names.insert(p.name).second)
      throw std::invalid_argument(p.file + ": plan name '" + p.name +
                                  "' appears twice in " + path + " (names must be unique)");
  return out;
}

std::vector<Plan> LoadPlans(const std::vector<std::string>& paths) {
  std::vector<Plan> all;
  std::set<std::string> names;
  for (const auto& path : paths)
    for (auto& p : LoadPlanFile(path)) {
      if (!names.insert(p.name).second)
        throw std::invalid_argument(p.file + ": plan name '" + p.name +
                                    "' is used by two plans of this run (names must be unique)");
      all.push_back(std::move(p));
    }
  return all;
}

std::vector<PlannedTrial> ExpandTrials(const std::vector<Plan>& plans) {
  std::vector<PlannedTrial> out;
  for (const auto& p : plans)
    for (const auto& s : p.trials) out.push_back({s, p.trial});
  return out;
}

}  // namespace ctcr::experiments
