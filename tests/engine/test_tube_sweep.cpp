// engine/tube_sweep: paths against a solid box with an exact SDF, whose
// entries, normals and depths are known in closed form.
#include "engine/tube_sweep.h"

#include <gtest/gtest.h>

namespace ctcr::engine {
namespace {

constexpr double kMm = 1e-3;
// The entry is bisected to under a nanometre; the normal is a central
// difference of an SDF that is exactly linear on a face.
constexpr double kEntryTolM = 1e-8;
constexpr double kNormalTol = 1e-9;

// A cube of half size 1 mm at the origin (P = W here), 12 exact triangles.
PhantomCollider Cube() {
  const double h = 1.0 * kMm;
  scenes::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return PhantomCollider(m, [h](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(h);
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  });
}

TEST(TubeSweep, APathThroughAFaceEntersWhereTheCapsuleTouchesIt) {
  const PhantomCollider cube = Cube();
  const double r = 0.3 * kMm;
  const Eigen::Vector3d a(-5 * kMm, 0.2 * kMm, 0), b(5 * kMm, 0.2 * kMm, 0);
  const SweepEntry e = FirstEntry(a, b, r, cube);
  ASSERT_TRUE(e.found);
  // The capsule touches the face x = -1 mm when its axis is at x = -1.3 mm.
  EXPECT_NEAR(e.p_P.x(), -1.3 * kMm, kEntryTolM);
  EXPECT_NEAR(e.t, 3.7 / 10.0, kEntryTolM / (b - a).norm());
  EXPECT_NEAR(e.n_P.x(), -1.0, kNormalTol);
  EXPECT_NEAR(e.n_P.tail<2>().norm(), 0.0, kNormalTol);
  // Stopping short of the entry, or starting within r of the solid: none.
  EXPECT_FALSE(FirstEntry(a, b, r, cube, 0.3).found);
  EXPECT_FALSE(FirstEntry(Eigen::Vector3d(-1.1 * kMm, 0, 0), b, r, cube).found);
  // A path that passes 0.1 mm outside the capsule's reach never enters.
  const Eigen::Vector3d up(0, 1.4 * kMm, 0);
  EXPECT_FALSE(FirstEntry(a + up, b + up, r, cube).found);
}

// One point tunnelling straight through the cube, one passing beside it.
TEST(TubeSweep, TheDepthIsHalfTheWallAndTheFirstHitIsTheEarliestEntry) {
  const PhantomCollider cube = Cube();
  TubeBodyState body;
  body.p_W = {Eigen::Vector3d(5 * kMm, 0, 0), Eigen::Vector3d(5 * kMm, 0.5 * kMm, 0)};
  body.s_m = {10 * kMm, 11 * kMm};
  body.radius_m = {0.2 * kMm};
  body.tube = {robot::TubeId::kInner};
  TubeContactState st;
  st.has_prev = true;
  st.prev_s_m = body.s_m;
  // The second point starts nearer the cube, so its path enters first.
  st.prev_p_P = {Eigen::Vector3d(-5 * kMm, 0, 0), Eigen::Vector3d(-3 * kMm, 0.5 * kMm, 0)};
  const Eigen::Isometry3d X_W_P = Eigen::Isometry3d::Identity();
  // Sampled every 0.25 mm, the deepest sample lies within a sample of the centre.
  EXPECT_NEAR(TunnellingDepth(body, X_W_P, st, cube), 1.0 * kMm, 0.25 * kMm);
  SweepEntry hit;
  EXPECT_EQ(FirstHit(body, X_W_P, st, cube, nullptr, &hit), 1);
  EXPECT_NEAR(hit.p_P.x(), -1.2 * kMm, kEntryTolM);
  EXPECT_NEAR(hit.t, 1.8 / 8.0, kEntryTolM / (8 * kMm));
  // Skipping that arc length, the other point's entry stands.
  EXPECT_EQ(FirstHit(body, X_W_P, st, cube, [](double s) { return s > 10.5 * kMm; }, &hit), 0);
  EXPECT_NEAR(hit.p_P.x(), -1.2 * kMm, kEntryTolM);
  // Without a last step there is no sweep.
  st.has_prev = false;
  EXPECT_EQ(TunnellingDepth(body, X_W_P, st, cube), 0.0);
  EXPECT_EQ(FirstHit(body, X_W_P, st, cube, nullptr, &hit), -1);
}

}  // namespace
}  // namespace ctcr::engine
