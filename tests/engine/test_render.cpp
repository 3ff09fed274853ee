// Renderer: metric depth, calibration, labels, occlusion by the liquid,
// markers, determinism, sensor effects and clear errors.
#include "engine/render/paper_camera.h"
#include "engine/render/renderer.h"
#include "scenes/phantom.h"
#include "scenes/scenario.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace ctcr::engine::render {
namespace {

// Depth is z interpolated in float32 at about 0.2 m (ulp ~1.5e-8 m); the
// issue's requirement is 0.1 mm, far above that.
constexpr double kDepthTol_m = 1e-4;
// A disc of ~20 px radius: the centroid of its pixels is off the true centre
// by well under a tenth of a pixel from the staircase edge.
constexpr double kCentroidTol_px = 0.1;

CameraIntrinsics SmallCamera(int w = 160, int h = 120, double f = 150.0) {
  CameraIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = f;
  k.fy = 1.01 * f;  // unequal on purpose: fx and fy must not be swapped
  k.cx = 0.5 * (w - 1) + 3.25;
  k.cy = 0.5 * (h - 1) - 2.5;
  return k;
}

// Camera at the origin of W looking along W's +x (a non-trivial pose).
Eigen::Isometry3d CameraPose() {
  return LookAt(Eigen::Vector3d(0.01, -0.02, 0.03), Eigen::Vector3d(0.31, -0.02, 0.03),
                Eigen::Vector3d::UnitZ());
}

// Square of half-size `half` (m) in the plane through p_C with normal n_C,
// expressed in W through the camera pose.
std::shared_ptr<const TriMesh> Quad(const Eigen::Isometry3d& X_W_C, const Eigen::Vector3d& p_C,
                                    const Eigen::Vector3d& n_C, double half) {
  auto m = std::make_shared<TriMesh>();
  const Eigen::Vector3d a = n_C.unitOrthogonal(), b = n_C.cross(a);
  for (int i = 0; i < 4; ++i) {
    const double sa = (i & 1) ? 1 : -1, sb = (i & 2) ? 1 : -1;
    m->vertices_M.push_back((X_W_C * (p_C + half * (sa * a + sb * b))).cast<float>());
  }
  m->triangles = {{0, 1, 3}, {0, 3, 2}};
  return m;
}

MeshInstance Placed(std::shared_ptr<const TriMesh> mesh) {
  MeshInstance m;
  m.mesh = std::move(mesh);
  return m;
}

Eigen::Vector3d RayOf(const CameraIntrinsics& k, int u, int v) {
  return {(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0};
}

RenderConfig ExactLiquidConfig() {
  RenderConfig c;
  c.liquid_radius_scale = 1.0;    // spheres exactly as given
  c.liquid_smoothing_scale = 0.0;  // no smoothing, so depth is the sphere itself
  return c;
}

TEST(Render, FrontoParallelPlaneHasItsDistanceEverywhere) {
  Renderer r;
  const auto k = SmallCamera();
  const auto X_W_C = CameraPose();
  constexpr double kDistance_m = 0.2;
  RenderScene scene;
  scene.meshes.push_back(Placed(Quad(X_W_C, {0, 0, kDistance_m}, {0, 0, 1}, 1.0)));
  const RenderOutput out = r.Render(scene, k, X_W_C);
  ASSERT_EQ(out.depth_m.size(), static_cast<std::size_t>(k.width * k.height));
  double worst = 0.0;
  for (std::size_t i = 0; i < out.depth_m.size(); ++i) {
    worst = std::max(worst, std::abs(out.depth_m[i] - kDistance_m));
    ASSERT_EQ(out.labels[i], static_cast<std::uint8_t>(Label::kPhantom)) << "pixel " << i;
  }
  EXPECT_LT(worst, kDepthTol_m);
}

TEST(Render, TiltedPlaneDepthFollowsThePinholeModel) {
  Renderer r;
  const auto k = SmallCamera();
  const auto X_W_C = CameraPose();
  const Eigen::Vector3d n_C = Eigen::Vector3d(0.3, -0.4, -1.0).normalized();
  const Eigen::Vector3d p_C(0.01, 0.0, 0.25);
  RenderScene scene;
  scene.meshes.push_back(Placed(Quad(X_W_C, p_C, n_C, 2.0)));
  const RenderOutput out = r.Render(scene, k, X_W_C);
  double worst = 0.0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = RayOf(k, u, v);
      const double z = n_C.dot(p_C) / n_C.dot(ray);  // ray z = 1, so t = z
      worst = std::max(worst, std::abs(out.depth_m[v * k.width + u] - z));
    }
  EXPECT_LT(worst, kDepthTol_m);
}

TEST(Render, SphereCentreProjectsWhereThePinholeModelSays) {
  Renderer r(ExactLiquidConfig());
  const auto k = SmallCamera(240, 200);
  const auto X_W_C = CameraPose();
  const Eigen::Vector3d c_C(0.04, -0.025, 0.2);
  constexpr double kRadius_m = 0.02;
  RenderScene scene;
  scene.liquids.push_back({{(X_W_C * c_C).cast<float>()}, static_cast<float>(kRadius_m)});
  const RenderOutput out = r.Render(scene, k, X_W_C);
  double su = 0, sv = 0, n = 0, worst_depth = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const int i = v * k.width + u;
      if (out.labels[i] != static_cast<std::uint8_t>(Label::kLiquid)) {
        EXPECT_EQ(out.depth_m[i], 0.0f);
        continue;
      }
      su += u, sv += v, n += 1;
      // Depth = first ray-sphere hit.
      const Eigen::Vector3d d = RayOf(k, u, v).normalized();
      const double b = d.dot(c_C), disc = b * b - (c_C.squaredNorm() - kRadius_m * kRadius_m);
      if (disc > 1e-8)  // skip the grazing rim, where z is ill-conditioned
        worst_depth = std::max(worst_depth, std::abs(out.depth_m[i] - (b - std::sqrt(disc)) * d.z()));
    }
  ASSERT_GT(n, 500);
  // The silhouette is an ellipse (conic m^T (c c^T - k I) m = 0, m = (x, y, 1),
  // k = |c|^2 - R^2) whose centre is near, not at, the centre's projection.
  const double kk = c_C.squaredNorm() - kRadius_m * kRadius_m;
  Eigen::Matrix2d A;
  A << c_C.x() * c_C.x() - kk, c_C.x() * c_C.y(), c_C.x() * c_C.y(), c_C.y() * c_C.y() - kk;
  const Eigen::Vector2d m = A.inverse() * (-c_C.z() * c_C.head<2>());
  const Eigen::Vector2d ellipse_px(k.fx * m.x() + k.cx, k.fy * m.y() + k.cy);
  EXPECT_NEAR(su / n, ellipse_px.x(), kCentroidTol_px);
  EXPECT_NEAR(sv / n, ellipse_px.y(), kCentroidTol_px);
  // And the centre's pinhole projection is within the perspective shift of it.
  const Eigen::Vector2d centre_px = Project(k, c_C);
  EXPECT_NEAR(su / n, centre_px.x(), 0.5);
  EXPECT_NEAR(sv / n, centre_px.y(), 0.5);
  EXPECT_LT(worst_depth, kDepthTol_m);
}

// A wall behind, a pool of liquid particles in front of it and a tube
// crossing both; used by several tests below.
struct MixedScene {
  CameraIntrinsics k = SmallCamera(200, 160, 600.0);
  Eigen::Isometry3d X_W_C = CameraPose();
  RenderScene scene;
  double wall_z = 0.3, liquid_z_min = 1e9, liquid_z_max = 0, r_particle = 1e-3;
  MixedScene() {
    scene.meshes.push_back(Placed(Quad(X_W_C, {0, 0, wall_z}, {0, 0, 1}, 1.0)));
    LiquidParticles liq;
    liq.radius_m = static_cast<float>(r_particle);
    for (int i = -12; i <= 12; ++i)
      for (int j = -8; j <= 8; ++j)
        for (int l = 0; l < 3; ++l) {
          const Eigen::Vector3d p_C(i * 1.6e-3, j * 1.6e-3 + 0.01, 0.2 + l * 1.6e-3);
          liq.p_W.push_back((X_W_C * p_C).cast<float>());
          liquid_z_min = std::min(liquid_z_min, p_C.z());
          liquid_z_max = std::max(liquid_z_max, p_C.z());
        }
    scene.liquids.push_back(liq);
    TubeBody tube;  // from the right edge towards the centre, tip at the left
    for (int i = 0; i <= 40; ++i)
      tube.p_W_backbone.push_back(X_W_C * Eigen::Vector3d(0.08 - i * 0.002, -0.02, 0.19));
    tube.radius_m.assign(40, 1.5e-3);
    scene.tubes.push_back(tube);
  }
};

TEST(Render, LabelsAgreeWithGeometry) {
  Renderer r;
  MixedScene s;
  const RenderOutput out = r.Render(s.scene, s.k, s.X_W_C);
  const double r_drawn = s.r_particle * r.config().liquid_radius_scale;
  int counts[kLabelCount] = {0};
  for (std::size_t i = 0; i < out.labels.size(); ++i) {
    const auto label = static_cast<Label>(out.labels[i]);
    const float z = out.depth_m[i];
    ++counts[out.labels[i]];
    switch (label) {
      case Label::kLiquid:
        ASSERT_GE(z, s.liquid_z_min - r_drawn - kDepthTol_m) << "pixel " << i;
        ASSERT_LE(z, s.liquid_z_max + r_drawn + kDepthTol_m) << "pixel " << i;
        break;
      case Label::kPhantom: ASSERT_NEAR(z, s.wall_z, kDepthTol_m) << "pixel " << i; break;
      case Label::kTube:
      case Label::kGreenMarker:
      case Label::kYellowMarker:
        ASSERT_NEAR(z, 0.19, 1.5e-3 + kDepthTol_m) << "pixel " << i;  // tube radius
        break;
      default: FAIL() << "unexpected label " << int(out.labels[i]) << " at pixel " << i;
    }
  }
  EXPECT_GT(counts[int(Label::kLiquid)], 1000);
  EXPECT_GT(counts[int(Label::kPhantom)], 1000);
  EXPECT_GT(counts[int(Label::kTube)], 100);
  EXPECT_GT(counts[int(Label::kGreenMarker)], 10);
  EXPECT_GT(counts[int(Label::kYellowMarker)], 10);
  // Liquid is red by the paper's ratio test; the phantom is not.
  double red_liquid = 0, red_phantom = 0;
  for (std::size_t i = 0; i < out.labels.size(); ++i) {
    const double sum = out.rgb[3 * i] + out.rgb[3 * i + 1] + out.rgb[3 * i + 2] + 1e-9;
    const double ratio = out.rgb[3 * i] / sum;
    if (out.labels[i] == int(Label::kLiquid)) red_liquid += ratio;
    if (out.labels[i] == int(Label::kPhantom)) red_phantom += ratio;
  }
  EXPECT_GT(red_liquid / counts[int(Label::kLiquid)], 0.6);
  EXPECT_LT(red_phantom / counts[int(Label::kPhantom)], 0.4);
}

TEST(Render, MarkersSitAtTheTipGreenFirst) {
  RenderConfig c;
  Renderer r(c);
  const auto k = SmallCamera(320, 120);
  const auto X_W_C = CameraPose();
  RenderScene scene;
  TubeBody tube;  // straight, from the right (base) to the left (tip) at z = 0.2 m
  for (int i = 0; i <= 100; ++i)
    tube.p_W_backbone.push_back(X_W_C * Eigen::Vector3d(0.1 - i * 1e-3, 0.0, 0.2));
  tube.radius_m.assign(100, 1e-3);
  scene.tubes.push_back(tube);
  const RenderOutput out = r.Render(scene, k, X_W_C);
  // Extent in u of each class along the row through the axis.
  const int v = static_cast<int>(std::lround(k.cy));
  int gmin = 1 << 30, gmax = -1, ymin = 1 << 30, ymax = -1, tmin = 1 << 30;
  for (int u = 0; u < k.width; ++u) {
    const int l = out.labels[v * k.width + u];
    if (l == int(Label::kGreenMarker)) gmin = std::min(gmin, u), gmax = std::max(gmax, u);
    if (l == int(Label::kYellowMarker)) ymin = std::min(ymin, u), ymax = std::max(ymax, u);
    if (l == int(Label::kTube)) tmin = std::min(tmin, u);
  }
  ASSERT_GE(gmax, 0);
  ASSERT_GE(ymax, 0);
  EXPECT_LT(gmax, ymin);  // green nearer the tip (left) than yellow
  EXPECT_LT(ymax, tmin);  // bare tube behind the rings
  // Widths in pixels: f * width / z, to within one pixel of rasterisation.
  const double px_per_m = k.fx / 0.2;
  constexpr double kWidthTol_px = 1.5;
  EXPECT_NEAR(gmax - gmin + 1, c.green_ring_width_mm * 1e-3 * px_per_m, kWidthTol_px);
  EXPECT_NEAR(ymax - ymin + 1, c.yellow_ring_width_mm * 1e-3 * px_per_m, kWidthTol_px);
  // The tip is where the pinhole model puts it (tip cap radius aside).
  const double tip_u = Project(k, Eigen::Vector3d(0.0, 0.0, 0.2)).x();
  EXPECT_NEAR(gmin, tip_u, kWidthTol_px);
}

TEST(Render, SubmergedTipIsHiddenByTheLiquid) {
  Renderer r;
  const auto k = SmallCamera(160, 120, 600.0);
  const auto X_W_C = CameraPose();
  auto scene_with_tip_at = [&](double tip_z) {
    RenderScene scene;
    LiquidParticles liq;  // a slab of liquid at z in [0.2, 0.21], facing the camera
    liq.radius_m = 0.8e-3f;
    for (int i = -20; i <= 20; ++i)
      for (int j = -20; j <= 20; ++j)
        for (int l = 0; l < 8; ++l)
          liq.p_W.push_back((X_W_C * Eigen::Vector3d(i * 1e-3, j * 1e-3, 0.2 + l * 1e-3 + 1e-3)).cast<float>());
    scene.liquids.push_back(liq);
    TubeBody tube;  // parallel to the image plane at depth tip_z, inside the slab's extent
    for (int i = 0; i <= 15; ++i)
      tube.p_W_backbone.push_back(X_W_C * Eigen::Vector3d(0.002, -0.015 + i * 1e-3, tip_z));
    tube.radius_m.assign(15, 0.6e-3);
    scene.tubes.push_back(tube);
    return scene;
  };
  auto count = [&](const RenderOutput& o, Label l) {
    return std::count(o.labels.begin(), o.labels.end(), static_cast<std::uint8_t>(l));
  };
  // Slab front surface at about 0.2 m. Tube in front of it: rings visible.
  const RenderOutput above = r.Render(scene_with_tip_at(0.195), k, X_W_C);
  EXPECT_GT(count(above, Label::kGreenMarker), 5);
  EXPECT_GT(count(above, Label::kYellowMarker), 5);
  // The same tube inside the slab: hidden by the depth test.
  const RenderOutput below = r.Render(scene_with_tip_at(0.205), k, X_W_C);
  EXPECT_EQ(count(below, Label::kGreenMarker), 0);
  EXPECT_EQ(count(below, Label::kYellowMarker), 0);
  EXPECT_EQ(count(below, Label::kTube), 0);
}

TEST(Render, SameSceneRendersBitIdentically) {
  MixedScene s;
  RenderConfig c;
  Renderer a(c), b(c);
  const RenderOutput o1 = a.Render(s.scene, s.k, s.X_W_C);
  const RenderOutput o2 = a.Render(s.scene, s.k, s.X_W_C);
  const RenderOutput o3 = b.Render(s.scene, s.k, s.X_W_C);
  for (const RenderOutput* o : {&o2, &o3}) {
    EXPECT_EQ(o1.rgb, o->rgb);
    EXPECT_EQ(o1.labels, o->labels);
    ASSERT_EQ(o1.depth_m.size(), o->depth_m.size());
    EXPECT_EQ(0, std::memcmp(o1.depth_m.data(), o->depth_m.data(), o1.depth_m.size() * sizeof(float)));
  }
  RenderOutput no_labels = a.Render(s.scene, s.k, s.X_W_C, RenderRequest{false});
  EXPECT_TRUE(no_labels.labels.empty());
  EXPECT_EQ(no_labels.rgb, o1.rgb);
}

// The Bowl phantom's closed mesh (coarser than the world's, same topology).
std::shared_ptr<TriMesh> PhantomMesh(bool flip_faces) {
  const scenes::Phantom phantom(scenes::LoadScenario("bowl").phantom);
  const scenes::TriangleMesh m = phantom.Mesh(0.75e-3);
  auto out = std::make_shared<TriMesh>();
  for (const auto& v : m.vertices) out->vertices_M.push_back(v.cast<float>());
  for (const auto& t : m.triangles)
    out->triangles.push_back({std::uint32_t(t[0]), std::uint32_t(flip_faces ? t[2] : t[1]),
                              std::uint32_t(flip_faces ? t[1] : t[2])});
  return out;
}

// Where a front and a back face meet on a silhouette fold, the two are at
// the same depth to rounding and the reference may show either (shaded by its
// own normal); culling shows the front one. That is one pixel here and there
// (at most 1 in these 30 views when measured), at equal depth to ~1e-6 m.
constexpr int kFoldTiePixels = 3;
constexpr double kFoldTieDepth_m = 1e-5;

TEST(Render, CullingBackFacesOfClosedMeshesChangesOnlyFoldTies) {
  RenderConfig all;
  all.cull_closed_back_faces = false;
  Renderer culled{RenderConfig{}}, reference(all);
  const CameraIntrinsics k = PaperIntrinsics(PaperCameraConfig{});
  Eigen::Isometry3d mirror = Eigen::Isometry3d::Identity();
  mirror.linear() = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();  // a reflection flips the winding
  Eigen::Isometry3d turned = Eigen::Isometry3d::Identity();
  turned.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  turned.translation() << 0.002, -0.001, 0.0;
  int frames = 0;
  for (bool flip : {false, true}) {       // outward and inward-facing triangles
    const auto mesh = PhantomMesh(flip);
    for (const Eigen::Isometry3d& X_W_M : {Eigen::Isometry3d::Identity(), turned, mirror}) {
      // Eyes: the paper's view, a grazing one, one inside the cavity and one
      // inside the solid (where back faces are what shows), and one whose
      // near plane cuts the cube open.
      std::vector<Eigen::Isometry3d> eyes;
      for (double tilt : {-20.0, -75.0}) {
        PaperCameraConfig pc;
        pc.tilt_deg = tilt;
        eyes.push_back(MakePaperCamera(pc, Eigen::Vector3d(0, 0, -0.005), Eigen::Vector3d::UnitX())
                           .X_W_camera);
      }
      eyes.push_back(LookAt({0.0, 0.0, -0.004}, {0.01, 0.0, -0.01}, Eigen::Vector3d::UnitZ()));
      eyes.push_back(LookAt({0.012, 0.012, -0.025}, {0.0, 0.0, -0.01}, Eigen::Vector3d::UnitZ()));
      eyes.push_back(LookAt({0.0135, 0.0, 0.003}, {0.0135, 0.0, -0.01}, Eigen::Vector3d::UnitX()));
      for (std::size_t e = 0; e < eyes.size(); ++e) {
        RenderScene scene;
        MeshInstance inst;
        inst.mesh = mesh;
        inst.X_W_mesh = X_W_M;
        scene.meshes.push_back(inst);
        const RenderOutput a = culled.Render(scene, k, eyes[e]);
        const RenderOutput b = reference.Render(scene, k, eyes[e]);
        const std::string what = "flip " + std::to_string(flip) + " eye " + std::to_string(e);
        EXPECT_EQ(a.labels, b.labels) << what;
        int differ = 0;
        double worst_dz = 0.0;
        for (std::size_t i = 0; i < a.depth_m.size(); ++i) {
          if (a.depth_m[i] == b.depth_m[i] && a.rgb[3 * i] == b.rgb[3 * i] &&
              a.rgb[3 * i + 1] == b.rgb[3 * i + 1] && a.rgb[3 * i + 2] == b.rgb[3 * i + 2])
            continue;
          ++differ;
          worst_dz = std::max(worst_dz, double(std::abs(a.depth_m[i] - b.depth_m[i])));
        }
        EXPECT_LE(differ, kFoldTiePixels) << what;
        EXPECT_LE(worst_dz, kFoldTieDepth_m) << what;
        EXPECT_GT(std::count(b.labels.begin(), b.labels.end(), std::uint8_t(Label::kPhantom)), 1000)
            << what << ": the phantom should fill part of the view";
        ++frames;
      }
    }
  }
  EXPECT_EQ(frames, 30);
}

TEST(Render, ReusedMeshPassGivesTheFramesOfDrawingItAgain) {
  RenderConfig off;
  off.reuse_unchanged_meshes = false;
  Renderer reusing{RenderConfig{}}, drawing(off);
  MixedScene s;
  RenderScene scene = s.scene;
  Eigen::Isometry3d X_W_C = s.X_W_C;
  auto expect_same = [&](const std::string& what) {
    const RenderOutput a = reusing.Render(scene, s.k, X_W_C);
    const RenderOutput b = drawing.Render(scene, s.k, X_W_C);
    EXPECT_EQ(a.rgb, b.rgb) << what;
    EXPECT_EQ(a.labels, b.labels) << what;
    ASSERT_EQ(a.depth_m.size(), b.depth_m.size()) << what;
    EXPECT_EQ(0, std::memcmp(a.depth_m.data(), b.depth_m.data(), a.depth_m.size() * sizeof(float)))
        << what;
  };
  expect_same("first frame");
  expect_same("the same frame again");
  for (auto& p : scene.tubes[0].p_W_backbone) p += Eigen::Vector3d(0.0, 0.0, 0.002);
  expect_same("tube moved");
  for (auto& p : scene.liquids[0].p_W) p += Eigen::Vector3f(0.001f, 0.0f, 0.0f);
  expect_same("liquid moved");
  X_W_C.translate(Eigen::Vector3d(0.0, 0.0, 0.01));
  expect_same("camera moved towards the wall");
  scene.meshes[0].X_W_mesh.translate(X_W_C.linear() * Eigen::Vector3d(0.0, 0.0, 0.02));
  expect_same("wall moved back");
  scene.meshes[0].use_material = true;
  scene.meshes[0].material.rgb = {0.2f, 0.5f, 0.9f};
  expect_same("wall painted");
  scene.meshes[0].label = Label::kTube;
  expect_same("wall relabelled");
  scene.meshes[0].mesh = std::make_shared<TriMesh>(*scene.meshes[0].mesh);
  expect_same("same geometry in a new mesh");
  scene.meshes.clear();
  expect_same("no meshes");
  scene = s.scene;
  X_W_C = s.X_W_C;
  expect_same("back to the first frame");
}

TEST(Render, SensorEffectsAreSeededAndOffByDefault) {
  const auto k = SmallCamera();
  const auto X_W_C = CameraPose();
  RenderScene scene;
  scene.meshes.push_back(Placed(Quad(X_W_C, {0, 0, 0.5}, {0, 0, 1}, 2.0)));
  RenderConfig c;
  c.sensor.enabled = true;
  c.sensor.seed = 7;
  c.sensor.depth_sigma_at_1m_m = 0.004;  // sigma at 0.5 m: 1 mm
  c.sensor.hole_fraction = 0.1;
  c.sensor.rgb_sigma = 3.0;
  Renderer noisy(c), clean;
  const RenderOutput ref = clean.Render(scene, k, X_W_C);
  const RenderOutput n1 = noisy.Render(scene, k, X_W_C);
  const RenderOutput n2 = noisy.Render(scene, k, X_W_C);
  scene.noise_stream = 1;
  const RenderOutput n3 = noisy.Render(scene, k, X_W_C);
  EXPECT_EQ(n1.rgb, n2.rgb);
  EXPECT_EQ(n1.depth_m, n2.depth_m);
  EXPECT_NE(n1.depth_m, n3.depth_m);
  EXPECT_EQ(n1.labels, ref.labels);  // ground truth is not degraded
  double holes = 0, sum2 = 0, valid = 0;
  for (std::size_t i = 0; i < n1.depth_m.size(); ++i) {
    if (n1.depth_m[i] == 0.0f) { ++holes; continue; }
    const double e = n1.depth_m[i] - ref.depth_m[i];
    sum2 += e * e, ++valid;
  }
  const double n = static_cast<double>(n1.depth_m.size());
  // 19200 samples: binomial sd of the hole fraction 0.002, of sigma ~0.5 %.
  EXPECT_NEAR(holes / n, 0.1, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / valid), 0.004 * 0.25, 0.05 * 0.001);
  for (std::size_t i = 0; i < ref.depth_m.size(); ++i) ASSERT_NEAR(ref.depth_m[i], 0.5, kDepthTol_m);
}

TEST(Render, FailuresThrowClearErrorsNotBlackImages) {
  Renderer r;
  RenderScene scene;
  CameraIntrinsics huge = SmallCamera();
  huge.width = 1 << 20;
  try {
    r.Render(scene, huge, CameraPose());
    FAIL() << "no exception for a 1048576-px-wide image";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds"), std::string::npos) << e.what();
  }
  CameraIntrinsics zero = SmallCamera();
  zero.height = 0;
  EXPECT_THROW(r.Render(scene, zero, CameraPose()), std::invalid_argument);
  TubeBody bad;
  bad.p_W_backbone = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  scene.tubes.push_back(bad);  // radius_m missing
  EXPECT_THROW(r.Render(scene, SmallCamera(), CameraPose()), std::invalid_argument);
  // The renderer still works after the failures.
  scene.tubes.clear();
  const auto X_W_C = CameraPose();
  scene.meshes.push_back(Placed(Quad(X_W_C, {0, 0, 0.2}, {0, 0, 1}, 1.0)));
  const RenderOutput out = r.Render(scene, SmallCamera(), X_W_C);
  EXPECT_NEAR(out.depth_m[0], 0.2, kDepthTol_m);
  RenderConfig c;
  c.far_m = c.near_m;
  EXPECT_THROW(Renderer{c}, std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::engine::render
