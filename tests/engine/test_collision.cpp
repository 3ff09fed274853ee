// engine/collision: capsule chain against phantom meshes, hand-computed cases.
#include "engine/collision.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "scenes/phantom.h"

namespace ctcr::engine {
namespace {

constexpr double kMm = 1e-3;
// FCL's GJK distance on exact flat faces comes back to about 1e-6 m on
// millimetre shapes (its default tolerances); 5 um leaves margin.
constexpr double kFlatTol = 5e-6;  // m
// Depth, point and s come from the exact SDF minimised along the axis
// (golden section to ~4e-9 of the capsule length): 10 nm is generous.
constexpr double kSdfTol = 1e-8;  // m

// The 30 mm phantom cube without cavities, as 12 exact triangles (frame P:
// top face at z = 0), so that every distance below is known in closed form.
scenes::TriangleMesh CubeMesh() {
  scenes::TriangleMesh m;
  const double h = 15 * kMm;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? 0.0 : -2 * h);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

// Exact SDF of that cube.
double CubeSdf(const Eigen::Vector3d& p_P) {
  const Eigen::Vector3d q = (p_P - Eigen::Vector3d(0, 0, -15 * kMm)).cwiseAbs().array() - 15 * kMm;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

PhantomCollider CubeCollider() { return PhantomCollider(CubeMesh(), CubeSdf); }

TubeCapsule Capsule(Eigen::Vector3d a_mm, Eigen::Vector3d b_mm, double r_mm,
                    CollisionTube tube = CollisionTube::kOuter, double s0_mm = 10,
                    double s1_mm = 20) {
  return {a_mm * kMm, b_mm * kMm, r_mm * kMm, tube, s0_mm * kMm, s1_mm * kMm};
}

TEST(CollisionCubeMesh, IsWatertightWithTheCubesVolume) {
  const scenes::TriangleMesh m = CubeMesh();
  EXPECT_TRUE(m.IsWatertight());
  EXPECT_NEAR(m.Volume(), 27e-6, 1e-15);
}

TEST(Collision, OneMillimetreClearanceAboveTheTopFace) {
  PhantomCollider c = CubeCollider();
  // Horizontal capsule, axis 1.5 mm above the top face, radius 0.5 mm: 1 mm gap.
  const CollisionResult r = c.Check({Capsule({-5, 0, 1.5}, {5, 0, 1.5}, 0.5)});
  EXPECT_FALSE(r.in_contact);
  EXPECT_NEAR(r.min_clearance_m, 1.0 * kMm, kFlatTol);
  EXPECT_EQ(r.clearance_capsule_index, 0);
}

TEST(Collision, JustTouchingAndJustApart) {
  PhantomCollider c = CubeCollider();
  constexpr double kGapMm = 0.002;  // 2 um either side of touching
  const CollisionResult apart =
      c.Check({Capsule({-5, 0, 0.5 + kGapMm}, {5, 0, 0.5 + kGapMm}, 0.5)});
  EXPECT_FALSE(apart.in_contact);
  EXPECT_NEAR(apart.min_clearance_m, kGapMm * kMm, kFlatTol);
  const CollisionResult touching =
      c.Check({Capsule({-5, 0, 0.5 - kGapMm}, {5, 0, 0.5 - kGapMm}, 0.5)});
  ASSERT_TRUE(touching.in_contact);
  EXPECT_NEAR(touching.deepest.penetration_m, kGapMm * kMm, kSdfTol);
  EXPECT_EQ(touching.min_clearance_m, 0.0);
}

TEST(Collision, HalfMillimetrePenetrationAtTheLowEnd) {
  PhantomCollider c = CubeCollider();
  // Tilted capsule: end a 1.5 mm above the face, end b on it; radius 0.5 mm,
  // so end b's sphere reaches 0.5 mm into the solid and nothing else is deeper.
  const CollisionResult r = c.Check(
      {Capsule({-5, 0, 3}, {-3, 0, 1.5}, 0.5, CollisionTube::kOuter, 0, 2.5),
       Capsule({-3, 0, 1.5}, {3, 0, 0}, 0.5, CollisionTube::kInner, 10, 16.18)});
  ASSERT_TRUE(r.in_contact);
  ASSERT_EQ(r.contacts.size(), 1u);
  EXPECT_EQ(r.deepest.capsule_index, 1);
  EXPECT_EQ(r.deepest.tube, CollisionTube::kInner);
  EXPECT_NEAR(r.deepest.penetration_m, 0.5 * kMm, kSdfTol);
  // The surface point under end b, and end b's arc length.
  EXPECT_LE((r.deepest.p_W_contact - Eigen::Vector3d(3, 0, 0) * kMm).norm(), kSdfTol);
  EXPECT_NEAR(r.deepest.s_m, 16.18 * kMm, kSdfTol);
}

TEST(Collision, VerticalTipPressedIntoTheFace) {
  PhantomCollider c = CubeCollider();
  const CollisionResult r = c.Check({Capsule({2, 1, 5}, {2, 1, 0.2}, 0.7)});
  ASSERT_TRUE(r.in_contact);
  EXPECT_NEAR(r.deepest.penetration_m, 0.5 * kMm, kSdfTol);
  EXPECT_NEAR(r.deepest.s_m, 20 * kMm, kSdfTol);
  EXPECT_LE((r.deepest.p_W_contact - Eigen::Vector3d(2, 1, 0) * kMm).norm(), kSdfTol);
}

TEST(Collision, FollowsThePhantomPose) {
  PhantomCollider c = CubeCollider();
  Eigen::Isometry3d X_W_phantom = Eigen::Isometry3d::Identity();
  X_W_phantom.translation() = Eigen::Vector3d(0.10, -0.02, 0.05);
  X_W_phantom.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.SetPose(X_W_phantom);
  // The 1 mm-clearance capsule, carried along with the phantom.
  TubeCapsule cap = Capsule({-5, 0, 1.5}, {5, 0, 1.5}, 0.5);
  cap.p_W_a = X_W_phantom * cap.p_W_a;
  cap.p_W_b = X_W_phantom * cap.p_W_b;
  CollisionResult r = c.Check({cap});
  EXPECT_FALSE(r.in_contact);
  EXPECT_NEAR(r.min_clearance_m, 1.0 * kMm, kFlatTol);
  // Lowered by 1.5 mm in the phantom frame: 0.5 mm deep, the contact point in
  // world coordinates lies on the moved capsule.
  cap = Capsule({-5, 0, 0}, {5, 0, 0}, 0.5);
  cap.p_W_a = X_W_phantom * cap.p_W_a;
  cap.p_W_b = X_W_phantom * cap.p_W_b;
  r = c.Check({cap});
  ASSERT_TRUE(r.in_contact);
  EXPECT_NEAR(r.deepest.penetration_m, 0.5 * kMm, kSdfTol);
  const Eigen::Vector3d p_P = X_W_phantom.inverse() * r.deepest.p_W_contact;
  EXPECT_LE(std::abs(p_P.y()), kSdfTol);
  EXPECT_LE(std::abs(p_P.z()), kSdfTol);
  EXPECT_LE(std::abs(p_P.x()), 5 * kMm + kSdfTol);
}

TEST(Collision, CapsuleBuriedInTheSolidTouchesNoTriangleButIsInContact) {
  PhantomCollider c = CubeCollider();
  // Axis 3 mm below the top face, radius 0.5 mm: no triangle is touched, the
  // SDF sees it; depth = 3 mm to the surface + the radius.
  const CollisionResult r = c.Check({Capsule({-4, 0, -3}, {4, 0, -3}, 0.5)});
  ASSERT_TRUE(r.in_contact);
  EXPECT_NEAR(r.deepest.penetration_m, 3.5 * kMm, kSdfTol);
  EXPECT_NEAR(r.deepest.p_W_contact.z(), 0.0, kSdfTol);
}

TEST(Collision, DeepestOfSeveralCapsulesAndTheirTubes) {
  PhantomCollider c = CubeCollider();
  const CollisionResult r =
      c.Check({Capsule({0, 0, 5}, {0, 0, 0.3}, 0.5, CollisionTube::kOuter, 0, 4.7),
               Capsule({0, 0, 0.3}, {0, 0, -0.4}, 0.4, CollisionTube::kMiddle, 4.7, 5.4),
               Capsule({0, 0, -0.4}, {0, 0, -0.6}, 0.3, CollisionTube::kInner, 5.4, 5.6)});
  ASSERT_EQ(r.contacts.size(), 3u);
  EXPECT_NEAR(r.contacts[0].penetration_m, 0.2 * kMm, kSdfTol);
  EXPECT_NEAR(r.contacts[1].penetration_m, 0.8 * kMm, kSdfTol);
  EXPECT_NEAR(r.contacts[2].penetration_m, 0.9 * kMm, kSdfTol);
  EXPECT_EQ(r.deepest.tube, CollisionTube::kInner);
  EXPECT_NEAR(r.deepest.s_m, 5.6 * kMm, kSdfTol);
}

TEST(Collision, ClearanceInsideTheBowlMatchesTheSphere) {
  // A capsule hanging in the Bowl's 10 mm hemisphere: its clearance is
  // 10 mm - |axis point farthest from the centre| - r, known in closed form.
  scenes::PhantomSpec spec;
  scenes::CavitySpec cav;
  cav.radius_mm = 10;
  spec.cavities = {cav};
  const scenes::Phantom phantom(spec);
  // Mesh chords cut inside the sphere by at most cell^2 / (8 R) plus the
  // marching-tetrahedra error; 0.4 mm cells on a 10 mm sphere keep it < 20 um.
  constexpr double kMeshTol = 20e-6;  // m
  PhantomCollider c(phantom, 0.4 * kMm);
  const CollisionResult r = c.Check({Capsule({0, 0, 2}, {0, 0, -6}, 0.6)});
  EXPECT_FALSE(r.in_contact);
  EXPECT_NEAR(r.min_clearance_m, (10 - 6 - 0.6) * kMm, kMeshTol);
  // Pushed 0.5 mm into the bottom of the bowl: depth from the exact SDF.
  const CollisionResult d = c.Check({Capsule({0, 0, 2}, {0, 0, -9.9}, 0.6)});
  ASSERT_TRUE(d.in_contact);
  EXPECT_NEAR(d.deepest.penetration_m, 0.5 * kMm, kSdfTol);
  EXPECT_LE((d.deepest.p_W_contact - Eigen::Vector3d(0, 0, -10) * kMm).norm(), kSdfTol);

  // A bent chain over the rim: the pruned clearance of the chain must equal the
  // least of its capsules' clearances queried one by one (no pruning there).
  std::vector<TubeCapsule> chain;
  Eigen::Vector3d p_mm(14, 3, 6);
  for (int i = 0; i < 12; ++i) {
    const Eigen::Vector3d q_mm = p_mm + Eigen::Vector3d(-1.2, -0.2, -0.1 * i);
    chain.push_back(Capsule(p_mm, q_mm, 0.5, CollisionTube::kOuter, i, i + 1));
    p_mm = q_mm;
  }
  const CollisionResult whole = c.Check(chain);
  ASSERT_FALSE(whole.in_contact);
  double least = std::numeric_limits<double>::infinity();
  int least_index = -1;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const double d_i = c.Check({chain[i]}).min_clearance_m;
    if (d_i < least) least = d_i, least_index = static_cast<int>(i);
  }
  EXPECT_EQ(whole.min_clearance_m, least);
  EXPECT_EQ(whole.clearance_capsule_index, least_index);
}

TEST(Collision, EmptyBodyHasNoContactAndInfiniteClearance) {
  PhantomCollider c = CubeCollider();
  const CollisionResult r = c.Check({});
  EXPECT_FALSE(r.in_contact);
  EXPECT_TRUE(std::isinf(r.min_clearance_m));
}

TEST(Collision, EmptyMeshIsRejected) {
  EXPECT_THROW(PhantomCollider(scenes::TriangleMesh{}, CubeSdf), std::invalid_argument);
  EXPECT_THROW(PhantomCollider(CubeMesh(), PhantomSdf{}), std::invalid_argument);
}

CollisionResult Touch(std::initializer_list<std::pair<CollisionTube, double>> depths_mm) {
  CollisionResult r;
  int i = 0;
  for (const auto& [tube, depth_mm] : depths_mm) {
    CapsuleContact c;
    c.capsule_index = i++;
    c.tube = tube;
    c.penetration_m = depth_mm * kMm;
    c.p_W_contact = Eigen::Vector3d(depth_mm, 0, 0) * kMm;
    c.s_m = 10 * depth_mm * kMm;
    r.contacts.push_back(c);
    r.in_contact = true;
  }
  return r;
}

TEST(ContactEventLog, GroupsConsecutiveStepsPerTube) {
  constexpr double kDt = 0.01;
  ContactEventLog log(kDt);
  using T = CollisionTube;
  // step: 1 none, 2-4 outer (0.1, 0.3, 0.2 mm) with inner at 3, 5-6 none,
  // 7-8 outer, 9 none, 10 inner (left open until Finish).
  const std::vector<CollisionResult> steps = {
      Touch({}), Touch({{T::kOuter, 0.1}}), Touch({{T::kOuter, 0.3}, {T::kInner, 0.05}}),
      Touch({{T::kOuter, 0.2}}), Touch({}), Touch({}), Touch({{T::kOuter, 0.4}}),
      Touch({{T::kOuter, 0.1}, {T::kOuter, 0.45}}), Touch({}), Touch({{T::kInner, 0.2}})};
  for (std::size_t i = 0; i < steps.size(); ++i) log.Add((i + 1) * kDt, steps[i]);
  EXPECT_EQ(log.open_count(), 1);
  log.Finish();
  EXPECT_EQ(log.open_count(), 0);
  const auto& ev = log.events();
  ASSERT_EQ(ev.size(), 4u);
  // Closing order: inner (closes at step 4), outer (step 5), outer (step 9), inner (Finish).
  EXPECT_EQ(ev[0].tube, T::kInner);
  EXPECT_DOUBLE_EQ(ev[0].start_s, 3 * kDt);
  EXPECT_EQ(ev[0].steps, 1);
  EXPECT_DOUBLE_EQ(ev[0].duration_s, kDt);
  EXPECT_EQ(ev[1].tube, T::kOuter);
  EXPECT_DOUBLE_EQ(ev[1].start_s, 2 * kDt);
  EXPECT_DOUBLE_EQ(ev[1].end_s, 4 * kDt);
  EXPECT_EQ(ev[1].steps, 3);
  EXPECT_DOUBLE_EQ(ev[1].duration_s, 3 * kDt);
  EXPECT_DOUBLE_EQ(ev[1].max_depth_m, 0.3 * kMm);
  EXPECT_DOUBLE_EQ(ev[1].s_at_max_m, 3 * kMm);
  EXPECT_EQ(ev[2].tube, T::kOuter);
  EXPECT_DOUBLE_EQ(ev[2].start_s, 7 * kDt);
  EXPECT_DOUBLE_EQ(ev[2].max_depth_m, 0.45 * kMm);  // deepest of two capsules in one step
  EXPECT_EQ(ev[3].tube, T::kInner);
  EXPECT_DOUBLE_EQ(ev[3].start_s, 10 * kDt);
  EXPECT_EQ(ev[3].steps, 1);

  const std::string csv = log.ToCsv();
  std::istringstream lines(csv);
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header, "tube,start_s,end_s,duration_s,steps,max_depth_mm,x_mm,y_mm,z_mm,s_mm,peak_force_N,impulse_N_s");
  EXPECT_EQ(first, "inner,0.030000,0.030000,0.010000,1,0.0500,0.0500,0.0000,0.0000,0.5000,0.000000,0.00000000");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
}

// Per tube and step the force is the sum over its capsules; an event keeps the
// largest step's and the impulse, force times dt summed over its steps.
TEST(ContactEventLog, PeakForceAndImpulsePerEvent) {
  constexpr double kDt = 0.004;
  ContactEventLog log(kDt);
  const double forces_N[] = {0.1, 0.25, 0.05};
  int k = 0;
  for (double f : forces_N) {
    CollisionResult r = Touch({{CollisionTube::kInner, 0.0}, {CollisionTube::kInner, 0.01}});
    r.contacts[0].force_N = f;
    r.contacts[1].force_N = 0.5 * f;
    log.Add(++k * kDt, r);
  }
  log.Add(++k * kDt, Touch({}));
  ASSERT_EQ(log.events().size(), 1u);
  EXPECT_DOUBLE_EQ(log.events()[0].peak_force_N, 1.5 * 0.25);
  EXPECT_NEAR(log.events()[0].impulse_N_s, 1.5 * (0.1 + 0.25 + 0.05) * kDt, 1e-15);
}

TEST(ContactEventLog, WritesTheCsvFile) {
  ContactEventLog log(0.001);
  log.Add(0.001, Touch({{CollisionTube::kMiddle, 0.2}}));
  log.Finish();
  const std::string path = "test_collision_events.csv";
  log.WriteCsv(path);
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  EXPECT_EQ(s.str(), log.ToCsv());
  EXPECT_NE(s.str().find("middle,0.001000"), std::string::npos);
  EXPECT_THROW(log.WriteCsv("/nonexistent-dir/x.csv"), std::invalid_argument);
}

TEST(ContactEventLog, RejectsTimeThatDoesNotAdvanceAndBadStep) {
  ContactEventLog log(0.01);
  log.Add(0.01, Touch({}));
  EXPECT_THROW(log.Add(0.01, Touch({})), std::invalid_argument);
  EXPECT_THROW(ContactEventLog{0.0}, std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::engine
