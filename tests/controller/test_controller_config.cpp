// The controller's typed configuration through the project config layer.
#include "controller/controller_config.h"

#include <gtest/gtest.h>

#include "tools/config/config.h"

namespace ctcr::controller {
namespace {

TEST(ControllerConfig, EveryFieldIsDescribedWithUnitsInLengthKeys) {
  const auto rows = config::Describe<ControllerConfig>();
  bool has_step = false, has_window = false, has_confirm = false, has_threshold = false;
  for (const auto& r : rows) {
    EXPECT_FALSE(r.description.empty()) << r.key_path;
    has_step |= r.key_path == "decision.move_step_mm";
    has_window |= r.key_path == "tip_window_px";
    has_confirm |= r.key_path == "decision.confirm_frames";
    has_threshold |= r.key_path == "blood.red_ratio_threshold";
    // Step sizes and distances speak mm in their key.
    if (r.key_path.find("step") != std::string::npos && r.type == "number") {
      EXPECT_NE(r.key_path.find("_mm"), std::string::npos) << r.key_path;
    }
  }
  EXPECT_TRUE(has_step && has_window && has_confirm && has_threshold);
}

TEST(ControllerConfig, LoadsFromYaml) {
  const auto c = config::LoadYamlString<ControllerConfig>(
      "blood: {red_ratio_threshold: 0.6}\n"
      "decision: {move_step_mm: 1.5, confirm_frames: 7, rehome_between_regions: false}\n"
      "down_axis: base_vector\n"
      "down_B: [0, 0, -1]\n");
  EXPECT_EQ(c.blood.red_ratio_threshold, 0.6);
  EXPECT_EQ(c.decision.move_step_mm, 1.5);
  EXPECT_EQ(c.decision.confirm_frames, 7);
  EXPECT_FALSE(c.decision.rehome_between_regions);
  EXPECT_EQ(c.down_axis, "base_vector");
  EXPECT_EQ(c.down_B[2], -1.0);
}

TEST(ControllerConfig, RejectsBadValuesNamingTheKey) {
  auto message = [](const std::string& yaml) {
    try {
      config::LoadYamlString<ControllerConfig>(yaml);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message("blood: {red_ratio_threshold: 0.2}\n").find("blood.red_ratio_threshold"),
            std::string::npos);
  EXPECT_NE(message("decision: {move_step_mm: -1}\n").find("decision.move_step_mm"),
            std::string::npos);
  EXPECT_NE(message("down_axis: sideways\n").find("down_axis"), std::string::npos);
  EXPECT_NE(message("down_axis: base_vector\ndown_B: [0, 0, 0]\n").find("down_B"),
            std::string::npos);
  EXPECT_NE(message("decision: {no_such_key: 1}\n").find("no_such_key"), std::string::npos);
}

}  // namespace
}  // namespace ctcr::controller
