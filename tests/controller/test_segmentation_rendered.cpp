// Segmentation against the renderer's ground-truth labels on the four
// phantoms (issue 7): IoU >= 0.9 for liquid, >= 0.8 for each ring (the
// paper's learned tube segmentation reached 0.8), and the tip from vision
// within 1 mm of the plant's tip; the rings must be in view on every phantom. Links
// ctcr::engine for the frames only; the controller library does not.
#include <cstdio>

#include <gtest/gtest.h>

#include "controller/blood_segmentation.h"
#include "controller/colour_segmenter.h"
#include "controller/tip_estimator.h"
#include "engine/render/renderer.h"
#include "engine/tube_body.h"
#include "engine/world.h"
#include "robot/hybrid_ik.h"
#include "robot/kinematics.h"
#include "scenes/scenario.h"

namespace ctcr::controller {
namespace {

constexpr double kMinLiquidIoU = 0.9;   // issue 7
constexpr double kMinMarkerIoU = 0.8;   // issue 7 (paper's U-Net level)
constexpr double kTipTol_m = 1e-3;      // issue 7
// Every phantom's frame shows both rings whole (73-132 ground-truth pixels each, measured
// 2026-12-25); fewer than 40, about half the smallest, and a ring is hidden or cut off. The
// test asked for rings on one phantom of four, and skipped the ring and tip checks where
// a phantom showed fewer than 10 px.
constexpr int kMinRingPx = 40;
// The tube is placed by the nominal IK: it must have reached its target, within the IK's
// own tolerance (an unconverged solve puts the rings somewhere the test never meant).
const double kIkTolM = robot::IkConfig{}.tolerance_mm * 1e-3;

ImageMask LabelMask(const engine::render::RenderOutput& out, engine::render::Label l) {
  ImageMask m = ImageMask::Zeros(out.width, out.height);
  for (std::size_t i = 0; i < m.data.size(); ++i) m.data[i] = out.labels[i] == static_cast<std::uint8_t>(l);
  return m;
}

TEST(SegmentationRendered, FourPhantomsMeetIoUAndTipTargets) {
  for (const std::string& name : scenes::ScenarioNames()) {
    SCOPED_TRACE(name);
    const scenes::ScenarioSpec scenario = scenes::LoadScenario(name);
    engine::WorldConfig wc;
    engine::World world(wc, scenario, 0);
    engine::render::Renderer renderer(wc.render);
    engine::render::RenderRequest req;
    req.labels = true;
    engine::render::RenderScene scene = world.MakeRenderScene();
    const auto render = [&] {
      return renderer.Render(scene, world.camera().intrinsics, world.camera().X_W_camera, req);
    };
    CameraCalibration calib;
    const auto& k = world.camera().intrinsics;
    calib.width = k.width;
    calib.height = k.height;
    calib.fx = k.fx;
    calib.fy = k.fy;
    calib.cx = k.cx;
    calib.cy = k.cy;
    calib.X_B_camera = world.X_B_camera();

    // The home tip is out of view: put the tube (plant = nominal model here)
    // 3 mm above the liquid target the home frame shows, by the nominal IK.
    const engine::render::RenderOutput home = render();
    const Frame home_frame{home.width, home.height, home.rgb, home.depth_m, 0.0};
    const BloodDetection target = SegmentBlood(home_frame, calib, BloodSegmentationConfig{});
    ASSERT_TRUE(target.found && target.has_depth);
    const Eigen::Vector3d down_B = world.X_W_B_nominal().inverse().linear() * -Eigen::Vector3d::UnitZ();
    const robot::HybridIk ik(world.nominal_model());
    robot::IkRequest ik_req;
    ik_req.p_B_target = target.p_B_target - 3e-3 * down_B;
    ik_req.q_current = world.joints();
    robot::FkState st;
    const robot::IkResult sol = ik.Solve(ik_req, &st);
    ASSERT_TRUE(sol.converged) << "IK residual " << sol.residual * 1e3 << " mm";
    ASSERT_LE(sol.residual, kIkTolM);
    const robot::FkResult fk = robot::SolveFk(world.nominal_model(), sol.q, &st);
    scene.tubes.at(0) = engine::RenderTubeBody(engine::MakeTubeBody(fk.backbone, world.X_W_B_plant()));
    const engine::render::RenderOutput out = render();
    const Frame frame{out.width, out.height, out.rgb, out.depth_m, 0.0};

    const BloodDetection blood = SegmentBlood(frame, calib, BloodSegmentationConfig{});
    const ImageMask gt_liquid = LabelMask(out, engine::render::Label::kLiquid);
    ASSERT_GT(gt_liquid.Count(), 100) << "the liquid should be in view";
    const double iou_liquid = IntersectionOverUnion(blood.liquid, gt_liquid);
    EXPECT_GE(iou_liquid, kMinLiquidIoU);

    const ToolMasks masks = ColourSegmenter().Segment(frame);
    const ImageMask gt_green = LabelMask(out, engine::render::Label::kGreenMarker);
    const ImageMask gt_yellow = LabelMask(out, engine::render::Label::kYellowMarker);
    const double iou_green = IntersectionOverUnion(masks.green, gt_green);
    const double iou_yellow = IntersectionOverUnion(masks.yellow, gt_yellow);
    std::printf("%-15s liquid IoU %.3f (%d px)  green IoU %.3f (%d px)  yellow IoU %.3f (%d px)",
                name.c_str(), iou_liquid, gt_liquid.Count(), iou_green, gt_green.Count(),
                iou_yellow, gt_yellow.Count());
    EXPECT_GE(gt_green.Count(), kMinRingPx) << "the green ring is not in view";
    EXPECT_GE(gt_yellow.Count(), kMinRingPx) << "the yellow ring is not in view";
    EXPECT_GE(iou_green, kMinMarkerIoU);
    EXPECT_GE(iou_yellow, kMinMarkerIoU);
    const TipDetection tip =
        EstimateTip(masks, frame, calib, TipEstimatorConfig{}, fk.X_B_tip.linear().col(2));
    ASSERT_TRUE(tip.found);
    const Eigen::Vector3d p_B_true =
        world.X_W_B_nominal().inverse() * (world.X_W_B_plant() * fk.X_B_tip.translation());
    const double err = (tip.p_B_tip - p_B_true).norm();
    std::printf("  tip error %.3f mm", err * 1e3);
    EXPECT_LT(err, kTipTol_m);
    std::printf("\n");
  }
}

}  // namespace
}  // namespace ctcr::controller
