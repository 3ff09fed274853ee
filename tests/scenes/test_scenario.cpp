// scenes/scenario: the four shipped scenario files and the loader's errors.
#include "scenes/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "scenes/fill.h"

namespace ctcr::scenes {
namespace {

std::string ErrorOf(const std::string& yaml, const std::string& file = "bad_scenario.yaml") {
  {
    std::ofstream f(file);
    f << yaml;
  }
  try {
    LoadScenario("./" + file);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal =
    "name: t\nphantom:\n  cavities:\n    - {shape: sphere, radius_mm: 10}\n"
    "liquid_volume_mL: 1.0\nplacements:\n  - {offset_mm: [0, 0, 0], yaw_deg: 0}\n";

TEST(Scenario, AllFourLoadWithFourPlacementsAndTwoTrialsEach) {
  ASSERT_EQ(ScenarioNames().size(), 4u);
  for (const std::string& name : ScenarioNames()) {
    const ScenarioSpec s = LoadScenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.placements.size(), 4u) << name;
    EXPECT_EQ(s.trials_per_placement, 2) << name;  // 8 trials, as in the paper
    EXPECT_EQ(s.phantom.cube_size_mm, 30.0) << name;
  }
}

TEST(Scenario, LiquidAmountsAndPlacementsFollowThePaper) {
  EXPECT_DOUBLE_EQ(LoadScenario("bowl").liquid_volume_mL, 1.5);
  EXPECT_DOUBLE_EQ(LoadScenario("two_spheres").liquid_volume_mL, 0.5);
  EXPECT_DOUBLE_EQ(LoadScenario("terrain_flat").liquid_volume_mL, 1.3);
  EXPECT_DOUBLE_EQ(LoadScenario("terrain_curved").liquid_volume_mL, 4.6);
  auto yaws = [](const std::string& n) {
    std::multiset<double> y;
    for (const auto& p : LoadScenario(n).placements) y.insert(p.yaw_deg);
    return y;
  };
  EXPECT_EQ(yaws("two_spheres"), (std::multiset<double>{0, 45, 90, 180}));
  EXPECT_EQ(yaws("terrain_flat"), (std::multiset<double>{0, 90, 180, 270}));
  EXPECT_EQ(yaws("terrain_curved"), (std::multiset<double>{0, 90, 180, 270}));
  // Bowl: four distinct positions, all within 5 mm of nominal.
  std::set<std::array<double, 3>> offsets;
  for (const auto& p : LoadScenario("bowl").placements) {
    offsets.insert(p.offset_mm);
    EXPECT_LE(std::hypot(p.offset_mm[0], p.offset_mm[1], p.offset_mm[2]), 5.0);
  }
  EXPECT_EQ(offsets.size(), 4u);
}

TEST(Scenario, ResolutionPresets) {
  ScenarioSpec s = LoadScenario("bowl");
  EXPECT_DOUBLE_EQ(s.ParticleSpacing(), 0.5e-3);
  s.resolution = "paper";
  // The paper's Bowl ran 46166 +- 4698 particles; the preset lands within its spread.
  const double n = s.LiquidVolume() / std::pow(s.ParticleSpacing(), 3);
  EXPECT_NEAR(n, 46166, 4698);
}

TEST(Scenario, PlacementPoseIsOffsetThenYaw) {
  PlacementSpec p;
  p.offset_mm = {1, -2, 3};
  p.yaw_deg = 90;
  const Eigen::Isometry3d X = p.Pose();
  constexpr double kTol = 1e-12;
  EXPECT_TRUE((X * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(1e-3, -2e-3, 3e-3), kTol));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), kTol));
}

TEST(Scenario, MinimalFileLoadsWithDefaults) {
  EXPECT_EQ(ErrorOf(kMinimal), "");
}

TEST(Scenario, UnknownKeyIsRejectedNamingFileAndKey) {
  const std::string e = ErrorOf(std::string(kMinimal) + "liquid_volume_ml: 1.0\n");
  EXPECT_NE(e.find("bad_scenario.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("liquid_volume_ml"), std::string::npos) << e;
  const std::string nested = ErrorOf(
      "phantom:\n  cavities:\n    - {shape: sphere, radius_mm: 10, depth_mm: 3}\n"
      "placements:\n  - {yaw_deg: 0}\n");
  EXPECT_NE(nested.find("depth_mm"), std::string::npos) << nested;
}

TEST(Scenario, OutOfRangeAndBadChoiceNameTheKey) {
  const std::string yaw = ErrorOf(std::string(kMinimal) + "trials_per_placement: 0\n");
  EXPECT_NE(yaw.find("trials_per_placement"), std::string::npos) << yaw;
  EXPECT_NE(yaw.find("[1, 100]"), std::string::npos) << yaw;
  const std::string off = ErrorOf(
      "phantom:\n  cavities:\n    - {radius_mm: 10}\nplacements:\n  - {offset_mm: [9, 0, 0]}\n");
  EXPECT_NE(off.find("placements[0].offset_mm[0]"), std::string::npos) << off;
  const std::string res = ErrorOf(std::string(kMinimal) + "resolution: ultra\n");
  EXPECT_NE(res.find("resolution"), std::string::npos) << res;
  EXPECT_NE(res.find("paper"), std::string::npos) << res;
  const std::string shape = ErrorOf(
      "phantom:\n  cavities:\n    - {shape: cone}\nplacements:\n  - {yaw_deg: 0}\n");
  EXPECT_NE(shape.find("cavities[0].shape"), std::string::npos) << shape;
}

TEST(Scenario, LiquidThatOverflowsTheCavityIsRejected) {
  const std::string e = ErrorOf(
      "phantom:\n  cavities:\n    - {radius_mm: 10}\nliquid_volume_mL: 2.5\n"
      "placements:\n  - {yaw_deg: 0}\n");
  EXPECT_NE(e.find("liquid_volume_mL"), std::string::npos) << e;
  EXPECT_NE(e.find("bad_scenario.yaml"), std::string::npos) << e;
}

// Records keep the scenario file's hash so that `run --resume` sees an edited scene: one
// byte changes it, the same bytes under another name do not, and the name resolves to the
// file LoadScenario reads.
TEST(Scenario, ContentHashFollowsTheFileBytes) {
  ASSERT_EQ(ErrorOf(kMinimal, "hash_a.yaml"), "");  // writes the file
  const std::string h = ScenarioContentHash("./hash_a.yaml");
  EXPECT_EQ(h.size(), 8u + 16u) << h;
  EXPECT_EQ(h.rfind("fnv1a64:", 0), 0u) << h;
  EXPECT_EQ(ErrorOf(kMinimal, "hash_b.yaml"), "");
  EXPECT_EQ(ScenarioContentHash("./hash_b.yaml"), h);
  std::string edited = kMinimal;
  edited.replace(edited.find("1.0"), 3, "1.1");
  EXPECT_EQ(ErrorOf(edited, "hash_b.yaml"), "");
  EXPECT_NE(ScenarioContentHash("./hash_b.yaml"), h);
  EXPECT_EQ(ScenarioContentHash("bowl"), ScenarioContentHash(ScenarioDataDir() + "/bowl.yaml"));
  EXPECT_NE(ScenarioContentHash("bowl"), ScenarioContentHash("two_spheres"));
  EXPECT_THROW(ScenarioContentHash("bowel"), std::invalid_argument);
}

TEST(Scenario, NoPlacementsOrUnknownNameIsRejected) {
  const std::string e = ErrorOf("phantom:\n  cavities:\n    - {radius_mm: 10}\n");
  EXPECT_NE(e.find("placements"), std::string::npos) << e;
  try {
    LoadScenario("bowel");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& ex) {
    const std::string m = ex.what();
    EXPECT_NE(m.find("bowel"), std::string::npos) << m;
    EXPECT_NE(m.find("terrain_curved"), std::string::npos) << m;  // lists the shipped ones
  }
}

}  // namespace
}  // namespace ctcr::scenes
