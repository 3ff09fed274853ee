// Blood segmentation on painted frames with known masks and known geometry.
#include "controller/blood_segmentation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "controller/camera_geometry.h"
#include "synthetic_frames.h"

namespace ctcr::controller {
namespace {

using testing::LiquidDisc;
using testing::Paint;
using testing::SyntheticScene;

// Discs are painted pixel-exactly and cleaned with radius-1 morphology, which
// only touches the outline's corner pixels: IoU well above the paper-level 0.9.
constexpr double kMinDiscIoU = 0.97;
// The surface point is lifted from a pixel centre: half a pixel (~0.12 mm at
// 0.116 m with f = 480 px) of lateral error, depth exact.
constexpr double kLiftTol_m = 0.2e-3;

TEST(BloodSegmentation, RedRatioSeparatesRendererColours) {
  BloodSegmentationConfig c;
  auto ratio = [](const std::uint8_t* p) { return p[0] / double(p[0] + p[1] + p[2]); };
  // Liquid, even in deep shade (x0.3), with a white highlight of 20% of its
  // brightness on top, and at its worst under the camera-facing fill
  // highlight (ratio 0.56, controller/README.md), stays above the threshold;
  // the others stay below.
  EXPECT_GT(ratio(testing::kLiquidRgb), c.red_ratio_threshold);
  const std::uint8_t shaded[3] = {38, 2, 2};
  EXPECT_GT(ratio(shaded), c.red_ratio_threshold);
  const std::uint8_t highlight[3] = {154, 31, 34};
  EXPECT_GT(ratio(highlight), c.red_ratio_threshold);
  // kLiquidRgb plus 72 of white: 200 / 357 = 0.560.
  const std::uint8_t fill_highlight[3] = {200, 77, 80};
  EXPECT_NEAR(ratio(fill_highlight), 0.56, 0.001);
  EXPECT_GT(ratio(fill_highlight), c.red_ratio_threshold);
  Frame one;  // ... and the integer mask agrees
  one.width = one.height = 1;
  one.rgb.assign(fill_highlight, fill_highlight + 3);
  one.depth_m = {0.1f};
  EXPECT_EQ(RedRatioMask(one, c.red_ratio_threshold, c.min_rgb_sum).data[0], 1);
  for (const std::uint8_t* other : {testing::kPhantomRgb, testing::kTubeRgb, testing::kGreenRgb,
                                    testing::kYellowRgb})
    EXPECT_LT(ratio(other), c.red_ratio_threshold - 0.04);
}

TEST(BloodSegmentation, DiscMatchesGroundTruthAndLiftsTo3D) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{0.002, 0.095, 0.004, 0.016, true});
  const auto f = Paint(s, 0.0);
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  ASSERT_TRUE(b.found);
  EXPECT_EQ(b.region_count, 1);
  EXPECT_GE(IntersectionOverUnion(b.liquid, f.liquid), kMinDiscIoU);
  ASSERT_TRUE(b.has_depth);
  EXPECT_NEAR(b.p_B_target.x(), 0.016, 1e-6) << "surface depth is exact";
  EXPECT_NEAR(b.p_B_target.y(), 0.002, kLiftTol_m);
  EXPECT_NEAR(b.p_B_target.z(), 0.095, kLiftTol_m);
}

TEST(BloodSegmentation, LargestRegionIsTheTarget) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{-0.008, 0.100, 0.002, 0.016, true});
  s.liquid.push_back(LiquidDisc{0.006, 0.085, 0.004, 0.018, true});
  const auto f = Paint(s, 0.0);
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  ASSERT_TRUE(b.found);
  EXPECT_EQ(b.region_count, 2);
  EXPECT_NEAR(b.p_B_target.x(), 0.018, 1e-6);
  EXPECT_NEAR(b.p_B_target.y(), 0.006, kLiftTol_m);
  EXPECT_NEAR(b.p_B_target.z(), 0.085, kLiftTol_m);
  EXPECT_GE(IntersectionOverUnion(b.liquid, f.liquid), kMinDiscIoU);
}

TEST(BloodSegmentation, GivenUpPlacesAreSkippedForTheNextRegion) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{-0.008, 0.100, 0.002, 0.016, true});  // small
  s.liquid.push_back(LiquidDisc{0.006, 0.085, 0.004, 0.018, true});   // large
  const auto f = Paint(s, 0.0);
  const BloodDetection all = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  ASSERT_TRUE(all.found);
  // The large region's place given up: the small one is the target.
  constexpr double kRadius_m = 1.0e-3;
  std::vector<Eigen::Vector3d> places = {all.p_B_target};
  const BloodDetection b =
      SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{}, {places, kRadius_m});
  ASSERT_TRUE(b.found);
  EXPECT_EQ(b.excluded_regions, 1);
  EXPECT_EQ(b.region_count, 2);
  EXPECT_NEAR(b.p_B_target.x(), 0.016, 1e-6);
  EXPECT_NEAR(b.p_B_target.y(), -0.008, kLiftTol_m);
  EXPECT_NEAR(b.p_B_target.z(), 0.100, kLiftTol_m);
  // Both given up: no target, but the liquid is still reported.
  places.push_back(b.p_B_target);
  const BloodDetection none =
      SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{}, {places, kRadius_m});
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.excluded_regions, 2);
  EXPECT_EQ(none.liquid_px, all.liquid_px);
  // A place farther than the radius from every target excludes nothing.
  const std::vector<Eigen::Vector3d> far = {all.p_B_target + Eigen::Vector3d(0, 0.003, 0)};
  EXPECT_EQ(SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{}, {far, kRadius_m})
                .excluded_regions,
            0);
}

TEST(BloodSegmentation, ThePreferredRegionStaysTheTargetWhileItIsNear) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{-0.008, 0.100, 0.002, 0.016, true});  // small
  s.liquid.push_back(LiquidDisc{0.006, 0.085, 0.004, 0.018, true});   // large
  const auto f = Paint(s, 0.0);
  const BloodSegmentationConfig c;
  const BloodDetection largest = SegmentBlood(f.frame, s.calib, c);
  ASSERT_TRUE(largest.found);
  // Heading for the small pool, a few pixels off its edge: it stays the target.
  const auto small_px = ProjectFromBase(s.calib, Eigen::Vector3d(0.016, -0.008, 0.100));
  ASSERT_TRUE(small_px.has_value());
  const auto small_edge_px = ProjectFromBase(s.calib, Eigen::Vector3d(0.016, -0.006, 0.100));
  ASSERT_TRUE(small_edge_px.has_value());
  const double small_radius_px = (*small_edge_px - *small_px).norm();  // disc radius in the image
  ASSERT_GT(small_radius_px, 2.0);
  const Eigen::Vector2d near_edge =
      *small_px + (*small_edge_px - *small_px) / small_radius_px *
                      (small_radius_px + 0.5 * c.keep_target_radius_px);
  const BloodDetection kept = SegmentBlood(f.frame, s.calib, c, {}, {true, near_edge});
  ASSERT_TRUE(kept.found);
  EXPECT_TRUE(kept.kept_target);
  EXPECT_NEAR(kept.p_B_target.y(), -0.008, kLiftTol_m);
  EXPECT_NEAR(kept.p_B_target.z(), 0.100, kLiftTol_m);
  EXPECT_EQ(kept.region_count, 2);
  // Farther than the radius from both pools: the largest again.
  // (outward, on the side away from the large pool, which lies toward +y)
  const Eigen::Vector2d far = *small_px - (*small_edge_px - *small_px) / small_radius_px *
                                              (small_radius_px + 2.0 * c.keep_target_radius_px);
  const BloodDetection away = SegmentBlood(f.frame, s.calib, c, {}, {true, far});
  EXPECT_FALSE(away.kept_target);
  EXPECT_EQ(away.p_B_target, largest.p_B_target);
  // Radius 0 turns the preference off.
  BloodSegmentationConfig off = c;
  off.keep_target_radius_px = 0;
  EXPECT_EQ(SegmentBlood(f.frame, s.calib, off, {}, {true, *small_px}).p_B_target,
            largest.p_B_target);
  // A given-up place still wins over the preference.
  const std::vector<Eigen::Vector3d> given_up = {kept.p_B_target};
  const BloodDetection skipped = SegmentBlood(f.frame, s.calib, c, {given_up, 1e-3}, {true, *small_px});
  EXPECT_EQ(skipped.p_B_target, largest.p_B_target);
  EXPECT_EQ(skipped.excluded_regions, 1);
}

// The tube covering the preferred pool (two_spheres-p2-s2 at 0.5 mm): the
// target is reported hidden, not replaced, while a tool pixel is within the keep
// radius of it; the largest visible region is still given for the caller.
TEST(BloodSegmentation, APreferredTargetBehindTheToolIsHidden) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{0.006, 0.085, 0.004, 0.018, true});  // the other pool, in view
  const auto f = Paint(s, 0.0);
  const BloodSegmentationConfig c;
  const auto hidden_px = ProjectFromBase(s.calib, Eigen::Vector3d(0.016, -0.008, 0.100));
  ASSERT_TRUE(hidden_px.has_value());
  const int r = c.keep_target_radius_px;
  // A tool mask with one pixel at (du, 0) from the preferred pixel.
  auto tool_at = [&](double du) {
    ToolMasks t{ImageMask::Zeros(f.frame.width, f.frame.height),
                ImageMask::Zeros(f.frame.width, f.frame.height),
                ImageMask::Zeros(f.frame.width, f.frame.height)};
    const int u = static_cast<int>(std::lround(hidden_px->x() + du));
    const int v = static_cast<int>(std::lround(hidden_px->y()));
    t.tube.data[static_cast<std::size_t>(v) * t.tube.width + u] = 1;
    return t;
  };
  const Eigen::Vector2d on_pixel(std::round(hidden_px->x()), std::round(hidden_px->y()));
  const ToolMasks inside = tool_at(r - 1), outside = tool_at(r + 2);
  const BloodDetection hid = SegmentBlood(f.frame, s.calib, c, {}, {true, on_pixel, &inside});
  EXPECT_TRUE(hid.target_hidden);
  ASSERT_TRUE(hid.found);
  EXPECT_NEAR(hid.p_B_target.y(), 0.006, kLiftTol_m) << "the visible pool, for the caller";
  EXPECT_FALSE(SegmentBlood(f.frame, s.calib, c, {}, {true, on_pixel, &outside}).target_hidden);
  EXPECT_FALSE(SegmentBlood(f.frame, s.calib, c, {}, {true, on_pixel, nullptr}).target_hidden);
  // The rings count as the tool too.
  ToolMasks ring = inside;
  std::swap(ring.tube, ring.yellow);
  EXPECT_TRUE(SegmentBlood(f.frame, s.calib, c, {}, {true, on_pixel, &ring}).target_hidden);
  // A visible region near the preferred pixel is kept, not hidden.
  SyntheticScene both = s;
  both.liquid.push_back(LiquidDisc{-0.008, 0.100, 0.002, 0.016, true});
  const BloodDetection kept =
      SegmentBlood(Paint(both, 0.0).frame, s.calib, c, {}, {true, on_pixel, &inside});
  EXPECT_TRUE(kept.kept_target);
  EXPECT_FALSE(kept.target_hidden);
}

TEST(BloodSegmentation, SpecklesAndTinyRegionsAreDropped) {
  SyntheticScene s;
  auto f = Paint(s, 0.0);
  // Isolated red pixels (noise) on the phantom.
  for (int k = 0; k < 50; ++k) {
    const std::size_t i = static_cast<std::size_t>(37 + 10 * k) * 540 + 11 * k + 3;
    std::copy(testing::kLiquidRgb, testing::kLiquidRgb + 3, f.frame.rgb.begin() + 3 * i);
  }
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  EXPECT_FALSE(b.found);
  EXPECT_EQ(b.liquid_px, 0);
}

TEST(BloodSegmentation, EmptyFrameHasNoLiquid) {
  SyntheticScene s;
  const auto f = Paint(s, 0.0);
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  EXPECT_FALSE(b.found);
  EXPECT_EQ(b.liquid_fraction, 0.0);
}

TEST(BloodSegmentation, AllRedFrameReportsFullCoverage) {
  SyntheticScene s;
  auto f = Paint(s, 0.0);
  for (std::size_t i = 0; i < f.frame.rgb.size(); i += 3)
    std::copy(testing::kLiquidRgb, testing::kLiquidRgb + 3, f.frame.rgb.begin() + i);
  const BloodSegmentationConfig c;
  const BloodDetection b = SegmentBlood(f.frame, s.calib, c);
  EXPECT_GT(b.liquid_fraction, c.max_liquid_fraction);  // the controller calls this implausible
}

TEST(BloodSegmentation, DepthHoleAtTargetFallsBackToRegionMedian) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{0.0, 0.095, 0.004, 0.016, true});
  auto f = Paint(s, 0.0);
  // Knock out the depth in a 21x21 window around the disc's centre pixel.
  const auto px = *ProjectFromBase(s.calib, Eigen::Vector3d(0.016, 0.0, 0.095));
  for (int v = int(px.y()) - 10; v <= int(px.y()) + 10; ++v)
    for (int u = int(px.x()) - 10; u <= int(px.x()) + 10; ++u) f.frame.depth_m[v * 540 + u] = 0.0f;
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  ASSERT_TRUE(b.has_depth);
  EXPECT_NEAR(b.p_B_target.x(), 0.016, 1e-6);
}

TEST(BloodSegmentation, RegionWithoutAnyDepthIsFlagged) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{0.0, 0.095, 0.004, 0.016, false});
  const auto f = Paint(s, 0.0);
  const BloodDetection b = SegmentBlood(f.frame, s.calib, BloodSegmentationConfig{});
  EXPECT_TRUE(b.found);
  EXPECT_FALSE(b.has_depth);
}

TEST(BloodSegmentation, TargetPixelLiesInsideANonConvexRegion) {
  // A ring of liquid: its centroid is in the hole, the target must not be.
  SyntheticScene s;
  auto f = Paint(s, 0.0);
  const auto c = *ProjectFromBase(s.calib, Eigen::Vector3d(0.016, 0.0, 0.095));
  for (int v = 0; v < 540; ++v)
    for (int u = 0; u < 540; ++u) {
      const double r = std::hypot(u - c.x(), v - c.y());
      if (r >= 12 && r <= 20) {
        std::copy(testing::kLiquidRgb, testing::kLiquidRgb + 3, f.frame.rgb.begin() + 3 * (v * 540 + u));
      }
    }
  for (const char* mode : {"centroid", "innermost"}) {
    BloodSegmentationConfig cfg;
    cfg.target_point = mode;
    const BloodDetection b = SegmentBlood(f.frame, s.calib, cfg);
    ASSERT_TRUE(b.found) << mode;
    EXPECT_NEAR(b.centroid_px.x(), c.x(), 0.5) << mode;
    EXPECT_TRUE(b.liquid.at(int(b.target_px.x()), int(b.target_px.y()))) << mode;
  }
}

TEST(BloodSegmentation, LowestTargetsThePoolNotTheWetFloorJoiningIt) {
  // A wet floor (big disc, surface at x_B 16 mm) joined to a pool 3 mm lower
  // (x_B 19 mm, gravity along +x_B): one region, whose centroid is on the floor.
  SyntheticScene s;
  s.calib.gravity_B = Eigen::Vector3d::UnitX();
  const double pool_y = 0.0045, pool_z = 0.095, pool_r = 0.0025;
  s.liquid.push_back(LiquidDisc{-0.003, 0.095, 0.005, 0.016, true});
  s.liquid.push_back(LiquidDisc{pool_y, pool_z, pool_r, 0.019, true});
  const auto f = Paint(s, 0.0);
  BloodSegmentationConfig cfg;
  const BloodDetection centroid = SegmentBlood(f.frame, s.calib, cfg);
  ASSERT_TRUE(centroid.found);
  ASSERT_EQ(centroid.region_count, 1) << "the floor and the pool must touch";
  EXPECT_NEAR(centroid.p_B_target.x(), 0.016, 1e-6) << "the centre is on the floor";
  cfg.target_point = "lowest";
  const BloodDetection lowest = SegmentBlood(f.frame, s.calib, cfg);
  ASSERT_TRUE(lowest.found && lowest.has_depth);
  EXPECT_NEAR(lowest.p_B_target.x(), 0.019, 1e-6) << "the target is on the pool's surface";
  // The pool is seen whole (it only touches the floor): its centre, to a pixel
  // (0.25 mm at 0.12 m) plus the half-pixel lift.
  constexpr double kPoolCentreTol_m = 0.4e-3;
  EXPECT_LT(std::hypot(lowest.p_B_target.y() - pool_y, lowest.p_B_target.z() - pool_z),
            kPoolCentreTol_m);
}

TEST(BloodSegmentation, LowestOnALevelPoolIsTheRegionCentre) {
  SyntheticScene s;
  s.calib.gravity_B = Eigen::Vector3d::UnitX();
  s.liquid.push_back(LiquidDisc{0.002, 0.095, 0.004, 0.016, true});
  const auto f = Paint(s, 0.0);
  BloodSegmentationConfig cfg;
  const BloodDetection centroid = SegmentBlood(f.frame, s.calib, cfg);
  cfg.target_point = "lowest";
  const BloodDetection lowest = SegmentBlood(f.frame, s.calib, cfg);
  ASSERT_TRUE(centroid.found && lowest.found);
  // The disc is level (one x_B), so all of it is the lowest pool: the paper's target.
  EXPECT_EQ(lowest.target_px, centroid.target_px);
}

TEST(BloodSegmentation, ThresholdIsConfigurable) {
  SyntheticScene s;
  s.liquid.push_back(LiquidDisc{0.0, 0.095, 0.004, 0.016, true});
  const auto f = Paint(s, 0.0);
  BloodSegmentationConfig c;
  c.red_ratio_threshold = 0.99;  // above the liquid's ratio (0.92)
  EXPECT_FALSE(SegmentBlood(f.frame, s.calib, c).found);
  c.red_ratio_threshold = 0.34;  // just above white: the phantom (0.346) counts as liquid
  EXPECT_GT(SegmentBlood(f.frame, s.calib, c).liquid_fraction, 0.9);
}

}  // namespace
}  // namespace ctcr::controller
