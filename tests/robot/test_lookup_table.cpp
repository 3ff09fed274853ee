#include "robot/lookup_table.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "robot/joint_limits.h"
#include "robot/kinematics.h"

namespace ctcr::robot {
namespace {

LookupTableConfig SmallConfig() {
  LookupTableConfig cfg;
  cfg.num_samples = 5000;  // enough to fill cells; keeps the test well under a second
  cfg.seed = 17;
  return cfg;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ctcr_robot_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(LookupTable, SamplesAreValidJointsWithTheirFkTips) {
  const CtcrModel model;
  const LookupTable t = LookupTable::Build(model, SmallConfig());
  ASSERT_EQ(t.size() + t.dropped(), 5000u);
  EXPECT_EQ(t.dropped(), 0);
  for (int k = 0; k < 50; ++k) {
    const Joints q = t.samples().row(k).head<6>().transpose();
    EXPECT_TRUE(IsValid(model, q));
    const FkResult fk = SolveFk(model, q, nullptr, FkOutput::kTipOnly);
    EXPECT_LT((fk.X_B_tip.translation() - t.samples().row(k).tail<3>().transpose()).norm(), 1e-12);
  }
  // Same seed, same table (bit for bit).
  const LookupTable t2 = LookupTable::Build(model, SmallConfig());
  EXPECT_EQ(t.samples(), t2.samples());
}

TEST(LookupTable, QueryEqualsBruteForce) {
  const CtcrModel model;
  const LookupTable t = LookupTable::Build(model, SmallConfig());
  JointSampler sampler(model);
  std::mt19937_64 rng(99);
  int found = 0;
  for (int k = 0; k < 300; ++k) {
    // Targets near sampled tips (jittered by up to 3 mm) and current joints elsewhere.
    const Joints q_target = sampler.Sample(rng);
    Eigen::Vector3d target = SolveFk(model, q_target, nullptr, FkOutput::kTipOnly).X_B_tip.translation();
    for (int a = 0; a < 3; ++a) target[a] += (UniformUnit(rng) - 0.5) * 6e-3;
    const Joints q_now = sampler.Sample(rng);
    for (int w : {0, 1, 2, 4}) {
      const TableHit fast = t.Query(target, q_now, w);
      const TableHit slow = t.QueryBruteForce(target, q_now, w);
      ASSERT_EQ(fast.found, slow.found);
      if (!fast.found) continue;
      ++found;
      EXPECT_EQ(fast.index, slow.index);
      EXPECT_EQ(fast.cost, slow.cost);
    }
  }
  EXPECT_GT(found, 600);  // most windows are not empty, so the comparison has teeth
  // With a window covering everything, the windowed query is the global optimum.
  const Eigen::Vector3d target(0.01, -0.005, 0.09);
  const TableHit all = t.Query(target, model.Home(), 1000);
  const TableHit global = t.QueryBruteForce(target, model.Home(), -1);
  EXPECT_EQ(all.index, global.index);
}

TEST(LookupTable, JointDistanceTermPrefersNearbyJoints) {
  const CtcrModel model;
  const LookupTableConfig cfg_on = SmallConfig();  // default joint_distance_weight
  LookupTableConfig cfg_off = SmallConfig();
  cfg_off.joint_distance_weight = 0.0;             // task distance alone
  ASSERT_GT(cfg_on.joint_distance_weight, 0.0);
  const LookupTable on = LookupTable::Build(model, cfg_on);
  const LookupTable off = LookupTable::Build(model, cfg_off);
  ASSERT_EQ(on.samples(), off.samples());  // the weight only enters the query
  const auto& S = on.samples();
  auto tip = [&](int k) { return Eigen::Vector3d(S.row(k).tail<3>().transpose()); };
  auto joints = [&](int k) { return Joints(S.row(k).head<6>().transpose()); };
  // The table's joint distance (rad, mm, per-joint weights) from sample k's
  // nearest whole-turn copy to q_ref.
  auto joint_distance = [&](int k, const Joints& q_ref) {
    const Joints q_k = NearestEquivalentRotations(model, joints(k), q_ref);
    double d2 = 0.0;
    for (int j = 0; j < 6; ++j) {
      const double d = (q_k[j] - q_ref[j]) * (j < 3 ? 1.0 : 1e3);
      d2 += cfg_on.joint_distance_scale[j] * d * d;
    }
    return std::sqrt(d2);
  };
  // Two samples with nearly the same tip but far apart in joints: a, and b,
  // a's nearest neighbour in task space, within 0.5 mm (inside the 2-cell
  // window) and closer than half of the joint-distance term between them.
  constexpr double kNearTipsMm = 0.5;
  int a = -1, b = -1;
  for (int i = 0; i < static_cast<int>(on.size()) && a < 0; ++i) {
    int nearest = -1;
    double nearest_mm = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(on.size()); ++k) {
      const double d_mm = (tip(k) - tip(i)).norm() * 1e3;
      if (k != i && d_mm < nearest_mm) {
        nearest_mm = d_mm;
        nearest = k;
      }
    }
    if (nearest_mm < kNearTipsMm &&
        nearest_mm < 0.5 * cfg_on.joint_distance_weight * joint_distance(i, joints(nearest))) {
      a = i;
      b = nearest;
    }
  }
  ASSERT_GE(a, 0) << "no pair of near tips with distant joints in the table";
  // Target on a's tip, the robot at b's joints.
  const Eigen::Vector3d target = tip(a);
  const Joints q_current = joints(b);
  // Weight off: a, sitting on the target, wins.
  const TableHit hit_off = off.Query(target, q_current, 2);
  ASSERT_TRUE(hit_off.found);
  EXPECT_EQ(hit_off.index, a);
  EXPECT_EQ(hit_off.task_distance_m, 0.0);
  // Weight on: b costs only its task distance (joint distance 0), a its joint
  // term, at least twice that; every other sample is farther from the target
  // than b. So the sample nearer the current joints wins.
  const TableHit hit_on = on.Query(target, q_current, 2);
  ASSERT_TRUE(hit_on.found);
  EXPECT_EQ(hit_on.index, b);
  EXPECT_GT(hit_on.task_distance_m, 0.0);
  EXPECT_EQ(hit_on.q, q_current);
}

TEST(LookupTable, HitsAreTheSamplesCopyNearestTheCurrentRotations) {
  const CtcrModel model;
  LookupTableConfig cfg = SmallConfig();
  const LookupTable t = LookupTable::Build(model, cfg);
  const Eigen::Vector3d target = t.samples().row(10).tail<3>().transpose();
  // The robot a turn of every tube away from home: the same tip shape, so
  // the same sample must win, returned as the copy next to the robot.
  Joints q_far = model.Home();
  for (int i = 0; i < 3; ++i) q_far[i] += 2.0 * std::numbers::pi;
  const TableHit near_home = t.Query(target, model.Home(), 2);
  const TableHit near_far = t.Query(target, q_far, 2);
  ASSERT_TRUE(near_home.found && near_far.found);
  EXPECT_EQ(near_home.index, near_far.index);
  EXPECT_NEAR(near_home.cost, near_far.cost, 1e-9);  // mm; round-off of the turn shift
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(near_home.q[i] - model.Home()[i]), std::numbers::pi + 1e-12);
    EXPECT_LE(std::abs(near_far.q[i] - q_far[i]), std::numbers::pi + 1e-12);
  }
  EXPECT_TRUE(IsValid(model, near_far.q));
  // The returned copy still reaches the sample's tip.
  const FkResult fk = SolveFk(model, near_far.q, nullptr, FkOutput::kTipOnly);
  ASSERT_TRUE(fk.converged);
  EXPECT_LT((fk.X_B_tip.translation() - near_far.p_B_tip).norm(), 1e-9);  // m, FK accuracy
}

TEST(LookupTable, UnreachableTargetStillGetsTheNearestSample) {
  const CtcrModel model;
  const LookupTable t = LookupTable::Build(model, SmallConfig());
  const Eigen::Vector3d far(0.0, 0.0, 0.5);  // 0.5 m out: no cell near it
  EXPECT_FALSE(t.Query(far, model.Home(), 2).found);
  const TableHit hit = t.QueryWidening(far, model.Home());
  ASSERT_TRUE(hit.found);
  EXPECT_EQ(hit.index, t.QueryBruteForce(far, model.Home(), -1).index);
}

TEST(LookupTable, CacheLoadsWhenValidAndRebuildsWhenStaleOrCorrupt) {
  const CtcrModel model;
  const LookupTableConfig cfg = SmallConfig();
  const std::string path = TempPath("cache.bin");
  std::filesystem::remove(path);
  CacheStatus st;
  const LookupTable built = LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kBuiltNoCacheFile);
  ASSERT_TRUE(std::filesystem::exists(path));

  const LookupTable loaded = LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kLoaded);
  EXPECT_EQ(loaded.samples(), built.samples());
  const Eigen::Vector3d target(0.01, 0.0, 0.1);
  EXPECT_EQ(loaded.Query(target, model.Home()).index, built.Query(target, model.Home()).index);

  // Stale: a different tube set must not reuse the file.
  TubeSet soft;
  soft.inner.youngs_modulus_GPa = 50.0;
  const CtcrModel other(soft);
  const LookupTable rebuilt = LookupTable::LoadOrBuild(other, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kRebuiltStale);
  EXPECT_NE(rebuilt.key(), built.key());
  LookupTable::LoadOrBuild(other, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kLoaded);  // ... and the rewritten file is then reused

  // Corrupt: flip one byte of the samples.
  LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kRebuiltStale);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    char c = 0;
    f.read(&c, 1);
    f.seekp(200);
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  const LookupTable fixed = LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kRebuiltCorrupt);
  EXPECT_EQ(fixed.samples(), built.samples());

  // Corrupt: truncated file, and a file of garbage.
  std::filesystem::resize_file(path, 1000);
  LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kRebuiltCorrupt);
  { std::ofstream(path, std::ios::trunc) << "not a table"; }
  LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kRebuiltCorrupt);
  LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kLoaded);
  std::filesystem::remove(path);
}

// Parallel trials of a fresh run all miss the cache and build the same table at once
// (experiments' --jobs). Each must end with a table, and the file must be a valid one.
TEST(LookupTable, ConcurrentBuildsOfOneCacheFileAllSucceed) {
  const CtcrModel model;
  const LookupTableConfig cfg = SmallConfig();
  const std::string path = TempPath("race.bin");
  std::filesystem::remove(path);
  const LookupTable built = LookupTable::Build(model, cfg);
  constexpr int kWriters = 4;
  constexpr int kSavesEach = 25;  // many renames onto one name, to make an overlap likely
  std::vector<std::thread> writers;
  std::vector<int> failures(kWriters, 0);
  for (int w = 0; w < kWriters; ++w)
    writers.emplace_back([&, w] {
      for (int i = 0; i < kSavesEach; ++i) {
        try {
          built.Save(path);
        } catch (const std::exception&) {
          ++failures[w];
        }
      }
    });
  for (auto& t : writers) t.join();
  for (int w = 0; w < kWriters; ++w) EXPECT_EQ(failures[w], 0) << "writer " << w;
  CacheStatus st;
  const LookupTable loaded = LookupTable::LoadOrBuild(model, cfg, path, &st);
  EXPECT_EQ(st, CacheStatus::kLoaded);
  EXPECT_EQ(loaded.samples(), built.samples());
  // No writer's temporary file is left beside the cache.
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_EQ(e.path().string().rfind(path + ".tmp", 0), std::string::npos) << e.path();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace ctcr::robot
