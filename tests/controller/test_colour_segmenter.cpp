// The colour Segmenter on painted frames with known tube and ring masks.
#include "controller/colour_segmenter.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

using testing::Paint;
using testing::SyntheticScene;

// Painted colours are flat, so the rules should reproduce the masks exactly;
// 0.99 leaves room for nothing but a rule change that misclassifies a few pixels.
constexpr double kMinIoU = 0.99;

SyntheticScene SceneWithTool() {
  SyntheticScene s;
  s.liquid.push_back(testing::LiquidDisc{0.0, 0.090, 0.004, 0.016, true});
  s.tool.present = true;
  s.tool.p_B_tip = Eigen::Vector3d(0.0125, 0.0, 0.0972);
  s.tool.tangent_B = Eigen::Vector3d(std::sin(0.26), 0.0, std::cos(0.26));
  return s;
}

TEST(ColourSegmenter, MasksMatchGroundTruth) {
  const SyntheticScene s = SceneWithTool();
  const auto f = Paint(s, 0.0);
  ASSERT_GT(f.green.Count(), 20);
  ASSERT_GT(f.yellow.Count(), 30);
  const ToolMasks m = ColourSegmenter().Segment(f.frame);
  EXPECT_GE(IntersectionOverUnion(m.green, f.green), kMinIoU);
  EXPECT_GE(IntersectionOverUnion(m.yellow, f.yellow), kMinIoU);
  EXPECT_GE(IntersectionOverUnion(m.tube, f.tube), kMinIoU);
}

TEST(ColourSegmenter, NothingOnPhantomAndLiquid) {
  SyntheticScene s;
  s.liquid.push_back(testing::LiquidDisc{0.0, 0.090, 0.004, 0.016, true});
  const auto f = Paint(s, 0.0);
  const ToolMasks m = ColourSegmenter().Segment(f.frame);
  EXPECT_EQ(m.green.Count(), 0);
  EXPECT_EQ(m.yellow.Count(), 0);
  EXPECT_EQ(m.tube.Count(), 0);
}

TEST(ColourSegmenter, ShadedAndHighlightedRingsStillClassified) {
  // Ring colours at 40% brightness and with a 25% white highlight.
  Frame f;
  f.width = 4;
  f.height = 1;
  f.depth_m.assign(4, 0.1f);
  auto scale = [](const std::uint8_t* c, double k, double add) {
    std::vector<std::uint8_t> out(3);
    for (int i = 0; i < 3; ++i) out[i] = static_cast<std::uint8_t>(std::min(255.0, c[i] * k + add));
    return out;
  };
  for (auto px : {scale(testing::kGreenRgb, 0.4, 0), scale(testing::kGreenRgb, 1.0, 40),
                  scale(testing::kYellowRgb, 0.4, 0), scale(testing::kYellowRgb, 0.8, 40)})
    f.rgb.insert(f.rgb.end(), px.begin(), px.end());
  const ToolMasks m = ColourSegmenter().Segment(f);
  EXPECT_TRUE(m.green.at(0, 0));
  EXPECT_TRUE(m.green.at(1, 0));
  EXPECT_TRUE(m.yellow.at(2, 0));
  EXPECT_TRUE(m.yellow.at(3, 0));
}

/// A stand-in for a learned model: the decision path takes any Segmenter.
class OracleSegmenter final : public Segmenter {
 public:
  explicit OracleSegmenter(ToolMasks m) : m_(std::move(m)) {}
  ToolMasks Segment(const Frame&) const override { return m_; }
  std::string Name() const override { return "oracle"; }

 private:
  ToolMasks m_;
};

TEST(ColourSegmenter, InterfaceAdmitsOtherModels) {
  const auto f = Paint(SceneWithTool(), 0.0);
  std::unique_ptr<Segmenter> seg = std::make_unique<OracleSegmenter>(ToolMasks{f.tube, f.green, f.yellow});
  EXPECT_EQ(seg->Name(), "oracle");
  EXPECT_EQ(IntersectionOverUnion(seg->Segment(f.frame).green, f.green), 1.0);
}

}  // namespace
}  // namespace ctcr::controller
