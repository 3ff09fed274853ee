// Hidden-particle culling of the liquid (engine/render/liquid_cull.h): known
// answers on a few spheres, and frames bit-identical to drawing every
// particle on pools seen from several cameras.
#include "engine/render/liquid_cull.h"
#include "engine/render/paper_camera.h"
#include "engine/render/renderer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace ctcr::engine::render {
namespace {

using detail::LiquidCuller;
using detail::LiquidCullInput;
using detail::LiquidCullView;

CameraIntrinsics Camera(int w = 200, int h = 160, double f = 300.0) {
  CameraIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = f;
  k.fy = f;
  k.cx = 0.5 * (w - 1);
  k.cy = 0.5 * (h - 1);
  return k;
}

// Particles given in the camera frame (identity pose): which are kept?
std::vector<Eigen::Vector3f> Kept(const std::vector<Eigen::Vector3f>& p_C, double r) {
  LiquidCullView view;
  view.k = Camera();
  view.near_m = 0.005;
  view.far_m = 5.0;
  view.max_point_size_px = 255;
  LiquidCuller culler;
  std::vector<std::vector<Eigen::Vector3f>> kept;
  culler.Cull({LiquidCullInput{&p_C, r}}, view, kept);
  return kept.at(0);
}

TEST(LiquidCull, SphereRightBehindAnEqualOneIsDropped) {
  // Same radius, 1.5 radii farther on the same ray: its outline lies inside
  // the front one's, and its depth is larger everywhere.
  const std::vector<Eigen::Vector3f> p = {{0.0f, 0.0f, 0.2f}, {0.0f, 0.0f, 0.215f}};
  const auto kept = Kept(p, 0.01);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0], p[0]);
}

TEST(LiquidCull, SpherePeekingOutBehindIsKept) {
  // Shifted sideways by a fifth of a radius (2 mm = 3 px at 0.2 m): its rim
  // shows beside the front sphere, so it must stay.
  const std::vector<Eigen::Vector3f> p = {{0.0f, 0.0f, 0.2f}, {0.002f, 0.0f, 0.215f}};
  EXPECT_EQ(Kept(p, 0.01).size(), 2u);
}

TEST(LiquidCull, IdenticalSpheresAreBothKept) {
  // Identical spheres tie at every pixel (the first drawn wins): the culler
  // cannot prove either nearer, so both stay, in their input order.
  const std::vector<Eigen::Vector3f> p = {{0.001f, 0.0f, 0.2f}, {0.001f, 0.0f, 0.2f}};
  const auto kept = Kept(p, 0.01);
  EXPECT_EQ(kept.size(), 2u);
}

TEST(LiquidCull, OffscreenAndBehindCameraSpheresDrawNothing) {
  const std::vector<Eigen::Vector3f> p = {{0.0f, 0.0f, -0.1f},   // behind the camera
                                          {1.0f, 0.0f, 0.2f},    // far outside the image
                                          {0.0f, 0.0f, 0.2f}};
  const auto kept = Kept(p, 0.001);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0], p[2]);
}

TEST(LiquidCull, RejectsNonFinitePositions) {
  const std::vector<Eigen::Vector3f> p = {{0.0f, std::nanf(""), 0.2f}};
  EXPECT_THROW(Kept(p, 0.001), std::invalid_argument);
}

// A hemispherical pool filled on a jittered cubic lattice (0.5 mm spacing,
// like the fluid at the default resolution), in the world frame z up.
LiquidParticles Pool(double jitter_fraction, std::uint32_t seed) {
  LiquidParticles liq;
  liq.radius_m = 0.25e-3f;
  const double d = 0.5e-3, R = 0.008;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jit(-jitter_fraction * d, jitter_fraction * d);
  for (double z = -R; z < -0.002; z += d)
    for (double y = -R; y <= R; y += d)
      for (double x = -R; x <= R; x += d)
        if (x * x + y * y + z * z < R * R)
          liq.p_W.emplace_back(float(x + jit(rng)), float(y + jit(rng)), float(z + jit(rng)));
  return liq;
}

void ExpectSameFrames(const RenderOutput& a, const RenderOutput& b, const std::string& what) {
  ASSERT_EQ(a.depth_m.size(), b.depth_m.size()) << what;
  EXPECT_EQ(a.rgb, b.rgb) << what;
  EXPECT_EQ(a.labels, b.labels) << what;
  EXPECT_EQ(0, std::memcmp(a.depth_m.data(), b.depth_m.data(), a.depth_m.size() * sizeof(float)))
      << what;
}

TEST(LiquidCull, FramesAreBitIdenticalToDrawingEveryParticle) {
  RenderConfig all;
  all.liquid_cull_hidden = false;
  Renderer culled{RenderConfig{}}, reference(all);
  const CameraIntrinsics k = PaperIntrinsics(PaperCameraConfig{});
  int views = 0;
  for (double jitter : {0.0, 0.3}) {
    RenderScene scene;
    scene.liquids.push_back(Pool(jitter, 7));
    TubeBody tube;  // dipping into the pool: its submerged part must stay hidden
    for (int i = 0; i <= 60; ++i)
      tube.p_W_backbone.push_back(Eigen::Vector3d(0.002, 0.0, -0.004) +
                                  Eigen::Vector3d(0.8, 0.0, 0.6) * (60 - i) * 1e-3);
    tube.radius_m.assign(60, 0.6e-3);
    scene.tubes.push_back(tube);
    // Views: the paper's 8 cm at -20 deg; close and steep, so sprites are
    // large and the pool runs off the image; far and shallow.
    for (const auto& [tilt_deg, distance_m] :
         {std::pair{-20.0, 0.08}, std::pair{-60.0, 0.02}, std::pair{20.0, 0.2}}) {
      PaperCameraConfig pc;
      pc.tilt_deg = tilt_deg;
      pc.distance_m = distance_m;
      const CameraModel cam = MakePaperCamera(pc, Eigen::Vector3d(0.001, 0.0, -0.003),
                                              Eigen::Vector3d::UnitX());
      const std::string what = "jitter " + std::to_string(jitter) + " tilt " +
                               std::to_string(tilt_deg) + " distance " + std::to_string(distance_m);
      ExpectSameFrames(culled.Render(scene, k, cam.X_W_camera),
                       reference.Render(scene, k, cam.X_W_camera), what);
      // ... and the culling does its job: most of a pool is hidden.
      LiquidCullView view{k, cam.X_W_camera.inverse(), RenderConfig{}.near_m, RenderConfig{}.far_m,
                          255.0};
      LiquidCuller culler;
      std::vector<std::vector<Eigen::Vector3f>> kept;
      const auto& p = scene.liquids[0].p_W;
      culler.Cull({{&p, scene.liquids[0].radius_m * RenderConfig{}.liquid_radius_scale}}, view, kept);
      EXPECT_LT(kept[0].size(), p.size() / 2) << what << ": " << kept[0].size() << " of " << p.size();
      ++views;
    }
  }
  EXPECT_EQ(views, 6);
}

}  // namespace
}  // namespace ctcr::engine::render
