// --trials and --shard: which trials a run executes.
#include "experiments/selection.h"

#include <gtest/gtest.h>

#include <map>

#include "experiments/cost.h"

namespace ctcr::experiments {
namespace {

std::vector<PlannedTrial> Trials() {
  std::vector<PlannedTrial> v;
  for (const std::string plan : {"bowl", "two_spheres"})
    for (int p = 0; p < 4; ++p)
      for (std::uint64_t s = 1; s <= 2; ++s) {
        PlannedTrial t;
        t.spec = {plan, plan, p, s, MakeTrialId(plan, p, s)};
        v.push_back(t);
      }
  return v;
}

std::vector<std::string> Ids(const std::vector<PlannedTrial>& v) {
  std::vector<std::string> out;
  for (const auto& t : v) out.push_back(t.spec.trial_id);
  return out;
}

TEST(Selection, EmptySelectsAll) { EXPECT_EQ(SelectTrials(Trials(), "").size(), 16u); }

// `run --trials ,` ran nothing and exited 0: a selection of only commas names no trial.
TEST(Selection, OnlyCommasAreRefused) {
  for (const char* sel : {",", " , ,", ",,"}) {
    try {
      SelectTrials(Trials(), sel);
      ADD_FAILURE() << "'" << sel << "' accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("names no trial"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(SelectTrials(Trials(), "0,").size(), 1u);  // a trailing comma is still fine
}

TEST(Selection, IndicesRangesIdsAndPatternsKeepPlanOrder) {
  auto v = Ids(SelectTrials(Trials(), "9, 0-1,bowl-p3-s2,two_spheres-p3-*"));
  EXPECT_EQ(v, (std::vector<std::string>{"bowl-p0-s1", "bowl-p0-s2", "bowl-p3-s2",
                                         "two_spheres-p0-s2", "two_spheres-p3-s1",
                                         "two_spheres-p3-s2"}));
}

TEST(Selection, BadSelectionsSayWhy) {
  try {
    SelectTrials(Trials(), "16");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("[0, 15]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SelectTrials(Trials(), "cup-*"), std::invalid_argument);
  EXPECT_THROW(SelectTrials(Trials(), "5-2"), std::invalid_argument);
}

TEST(Selection, ShardsPartitionTheTrialsExactlyOnce) {
  auto all = Trials();
  const std::vector<double> costs = TrialCosts(all);
  constexpr int kShards = 3;
  std::map<std::string, int> seen;
  for (int k = 0; k < kShards; ++k)
    for (const auto& id : Ids(ApplyShard(all, ParseShard(std::to_string(k) + "/3"), costs)))
      ++seen[id];
  ASSERT_EQ(seen.size(), all.size());
  for (const auto& [id, n] : seen) EXPECT_EQ(n, 1) << id;
}

// Longest first, each to the least loaded shard: {1, 5, 3, 4, 2, 3} over 2 shards is
// 5+3+1 = 9 and 4+3+2 = 9; round robin gave 1+3+2 = 6 and 5+4+3 = 12.
TEST(Selection, ShardsTakeTrialsByCostLongestFirst) {
  const std::vector<double> costs = {1, 5, 3, 4, 2, 3};
  EXPECT_EQ(AssignShards(costs, 2), (std::vector<int>{0, 0, 1, 1, 1, 0}));
  const std::vector<PlannedTrial> all = Trials();
  const std::vector<PlannedTrial> six(all.begin(), all.begin() + 6);
  EXPECT_EQ(Ids(ApplyShard(six, ParseShard("1/2"), costs)),
            (std::vector<std::string>{"bowl-p1-s1", "bowl-p1-s2", "bowl-p2-s1"}));  // plan order
  EXPECT_THROW(ApplyShard(six, ParseShard("0/2"), {1.0}), std::invalid_argument);
}

TEST(Selection, ShardSyntaxIsChecked) {
  EXPECT_THROW(ParseShard("3/3"), std::invalid_argument);
  EXPECT_THROW(ParseShard("1"), std::invalid_argument);
  EXPECT_THROW(ParseShard("0/0"), std::invalid_argument);
  EXPECT_THROW(ParseShard("-1/2"), std::invalid_argument);
  EXPECT_EQ(ParseShard("2/5").index, 2);
}

// Numbers too large for their type name the flag and the allowed range (std::stoull and
// std::stoi once threw out_of_range saying only "stoull" / "stoi").
TEST(Selection, NumbersTooLargeNameTheFlagAndTheRange) {
  auto error_of = [](const auto& f) -> std::string {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  const std::string huge = "99999999999999999999999";  // over 2^64
  std::string e = error_of([&] { SelectTrials(Trials(), huge); });
  EXPECT_NE(e.find("--trials"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 15]"), std::string::npos) << e;
  e = error_of([&] { SelectTrials(Trials(), "0-" + huge); });
  EXPECT_NE(e.find("[0, 15]"), std::string::npos) << e;
  e = error_of([] { ParseShard("0/99999999999"); });  // over INT_MAX
  EXPECT_NE(e.find("--shard"), std::string::npos) << e;
  EXPECT_NE(e.find("0 <= K < N <= 2147483647"), std::string::npos) << e;
  e = error_of([] { ParseShard("99999999999/3"); });
  EXPECT_NE(e.find("--shard"), std::string::npos) << e;
}

}  // namespace
}  // namespace ctcr::experiments
