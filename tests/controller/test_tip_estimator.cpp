// Tip position from the rings on painted frames with a known tip.
#include "controller/tip_estimator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "controller/colour_segmenter.h"
#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

using testing::Paint;
using testing::SyntheticScene;

// The requirement: within 1 mm of the true tip when the rings are visible.
constexpr double kTipTol_m = 1e-3;

SyntheticScene SceneAt(const Eigen::Vector3d& p_B_tip, double pitch_rad, double yaw_rad) {
  SyntheticScene s;
  s.tool.present = true;
  s.tool.p_B_tip = p_B_tip;
  s.tool.tangent_B = Eigen::Vector3d(std::sin(pitch_rad), std::sin(yaw_rad), std::cos(pitch_rad));
  return s;
}

TEST(TipEstimator, WithinOneMillimetreWhenRingsVisible) {
  const TipEstimatorConfig cfg;
  double worst = 0.0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.0125, 0.0, 0.0972),
                                  Eigen::Vector3d(0.010, 0.004, 0.090),
                                  Eigen::Vector3d(0.015, -0.005, 0.100)})
    for (double pitch : {0.1, 0.26, 0.5})
      for (double yaw : {-0.2, 0.0, 0.3}) {
        const SyntheticScene s = SceneAt(p, pitch, yaw);
        const auto f = Paint(s, 0.0);
        const ToolMasks masks = ColourSegmenter().Segment(f.frame);
        // The model's tangent is off by 0.1 rad: with both rings the axis comes from vision.
        const Eigen::Vector3d model_tangent(std::sin(pitch + 0.1), 0.0, std::cos(pitch + 0.1));
        const TipDetection t = EstimateTip(masks, f.frame, s.calib, cfg, model_tangent);
        ASSERT_TRUE(t.found);
        EXPECT_EQ(t.source, "green+yellow");
        const double err = (t.p_B_tip - p).norm();
        worst = std::max(worst, err);
        EXPECT_LT(err, kTipTol_m) << "tip " << p.transpose() << " pitch " << pitch << " yaw " << yaw;
      }
  RecordProperty("worst_tip_error_mm", std::to_string(worst * 1e3));
}

TEST(TipEstimator, OneRingUsesTheModelTangent) {
  const SyntheticScene s = SceneAt(Eigen::Vector3d(0.0125, 0.0, 0.0972), 0.26, 0.0);
  const auto f = Paint(s, 0.0);
  ToolMasks masks = ColourSegmenter().Segment(f.frame);
  masks.green = ImageMask::Zeros(540, 540);  // green submerged
  const TipDetection t = EstimateTip(masks, f.frame, s.calib, TipEstimatorConfig{}, s.tool.tangent_B);
  ASSERT_TRUE(t.found);
  EXPECT_EQ(t.source, "yellow");
  EXPECT_FALSE(t.green.visible);
  EXPECT_LT((t.p_B_tip - s.tool.p_B_tip).norm(), kTipTol_m);
}

TEST(TipEstimator, NoRingsNoTip) {
  SyntheticScene s;
  const auto f = Paint(s, 0.0);
  const TipDetection t =
      EstimateTip(ColourSegmenter().Segment(f.frame), f.frame, s.calib, TipEstimatorConfig{},
                  Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(t.found);
  EXPECT_EQ(t.source, "none");
}

TEST(TipEstimator, RingsWithoutDepthAreVisibleButGiveNoPoint) {
  const SyntheticScene s = SceneAt(Eigen::Vector3d(0.0125, 0.0, 0.0972), 0.26, 0.0);
  auto f = Paint(s, 0.0);
  for (std::size_t i = 0; i < f.frame.depth_m.size(); ++i)
    if (f.green.data[i] || f.yellow.data[i]) f.frame.depth_m[i] = 0.0f;
  const TipDetection t = EstimateTip(ColourSegmenter().Segment(f.frame), f.frame, s.calib,
                                     TipEstimatorConfig{}, s.tool.tangent_B);
  EXPECT_TRUE(t.green.visible);
  EXPECT_TRUE(t.yellow.visible);
  EXPECT_FALSE(t.found);
}

TEST(TipEstimator, TooFewPixelsIsNotVisible) {
  ImageMask m = ImageMask::Zeros(540, 540);
  m.data[1000] = m.data[1001] = 1;
  SyntheticScene s;
  const auto f = Paint(s, 0.0);
  EXPECT_FALSE(DetectRing(m, f.frame, s.calib, TipEstimatorConfig{}).visible);
}

}  // namespace
}  // namespace ctcr::controller
