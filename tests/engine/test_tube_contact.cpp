// engine/tube_contact: the tube pressed on a flat wall, against the robot's
// own statics (closed-form wall, exact SDF).
#include "engine/tube_contact.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/tube_body.h"

namespace ctcr::engine {
namespace {

constexpr double kMm = 1e-3;
// The bound on any capsule's penetration.
constexpr double kMaxPenetrationM = 0.05e-3;

// A wall: the solid z >= z_w (base frame = world), 200 mm square, 50 mm thick,
// as 12 exact triangles, and its exact SDF.
struct Wall {
  double z_w;
  scenes::TriangleMesh Mesh() const {
    scenes::TriangleMesh m;
    const double h = 100 * kMm;
    for (int i = 0; i < 8; ++i)
      m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? z_w : z_w + 50 * kMm);
    const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
    return m;
  }
  PhantomCollider Collider() const {
    const double z = z_w;
    return PhantomCollider(Mesh(), [z](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q =
          (p - Eigen::Vector3d(0, 0, z + 25 * kMm)).cwiseAbs() - Eigen::Vector3d(100, 100, 25) * kMm;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    });
  }
};

const Eigen::Isometry3d kX_W_B = Eigen::Isometry3d::Identity();

// The free tip's z, and the wall placed so that the free tip sphere would
// press `depth` into it.
double WallFor(const robot::CtcrModel& m, const robot::Joints& q, double depth) {
  const robot::FkResult fk = robot::SolveFk(m, q, nullptr);
  return fk.X_B_tip.translation().z() + m.tube(robot::TubeId::kInner).outer_radius_m - depth;
}

double InnerRadius(const robot::CtcrModel& m) { return m.tube(robot::TubeId::kInner).outer_radius_m; }

// Frictionless, one contact at the tip: the force that puts the tip sphere on
// the wall, found by bisection on the loaded statics itself.
double ExactNormalForce(const robot::CtcrModel& m, const robot::Joints& q, double z_w) {
  const double s_tip = robot::TipArcLength(m, q);
  double lo = 0.0, hi = 5.0;  // N
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    const robot::StaticsResult r =
        robot::SolveStatics(m, q, {{s_tip, Eigen::Vector3d(0, 0, -mid)}}, nullptr, robot::FkOutput::kTipOnly);
    (r.X_B_tip.translation().z() + InnerRadius(m) > z_w ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TubeContactConfig Precise(double mu) {
  TubeContactConfig c;
  c.friction_coefficient = mu;
  c.penetration_tol_mm = 1e-4;
  c.max_outer_iterations = 40;
  return c;
}

// The solve puts the tip on the wall (to its tolerance, 0.1 um = 0.05% of the
// force at 0.2 mm), so it must reproduce the exact force to 0.5%.
constexpr double kExactForceRelTol = 0.005;
// The linear prediction delta / (n^T C n) at the free shape: the frictionless
// tip slides along the wall as the force grows, and the rod's response
// changes with it: 8.3% below the prediction at 0.2 mm, about proportional to
// the depth, so 0.8% at 0.02 mm; 2% there.
constexpr double kLinearPredictionRelTol = 0.02;

TEST(TubeContact, FrictionlessPushMatchesTheStaticsAndTheCompliance) {
  const robot::CtcrModel model;
  const robot::Joints q = model.Home();
  const double depth = 0.2 * kMm;
  const Wall wall{WallFor(model, q, depth)};
  const PhantomCollider collider = wall.Collider();
  TubeContactState st;
  const TubeContactResult r = SolveTubeContact(model, Precise(0.0), q, kX_W_B, collider, &st);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_LE(r.max_penetration_m, 1e-4 * kMm * 1.0001);
  ASSERT_FALSE(r.contacts.empty());
  const Eigen::Vector3d F = TotalForceW(r.contacts);
  EXPECT_NEAR(F.x(), 0.0, 1e-9);  // frictionless: along the wall normal only
  EXPECT_NEAR(F.y(), 0.0, 1e-9);
  const double exact = ExactNormalForce(model, q, wall.z_w);
  EXPECT_NEAR(-F.z(), exact, kExactForceRelTol * exact);
  // The contact log sees the tube touching, with its force.
  ASSERT_TRUE(r.collision.in_contact);
  EXPECT_NEAR(r.collision.contacts.back().force_N, F.norm(), 1e-12);

  const double shallow = 0.02 * kMm;
  const PhantomCollider near_wall = Wall{WallFor(model, q, shallow)}.Collider();
  TubeContactState st2;
  const TubeContactResult r2 = SolveTubeContact(model, Precise(0.0), q, kX_W_B, near_wall, &st2);
  ASSERT_TRUE(r2.converged) << r2.failure;
  const double s_tip = robot::TipArcLength(model, q);
  const robot::ComplianceResult c =
      robot::ComputeCompliance(model, q, {{s_tip, Eigen::Vector3d::Zero()}}, {}, nullptr);
  const double predicted = shallow / c.C(2, 2);
  EXPECT_NEAR(-TotalForceW(r2.contacts).z(), predicted, kLinearPredictionRelTol * predicted);
}

// Driven 1.2 mm toward the wall in 20 um steps (0.3 mm of gap first): the tube
// stops at the wall at every step; without contact it ends ~0.9 mm inside.
TEST(TubeContact, ATubeDrivenIntoAWallStopsAtIt) {
  const robot::CtcrModel model;
  robot::Joints q = model.Home();
  const Wall wall{WallFor(model, q, -0.3 * kMm)};
  const PhantomCollider collider = wall.Collider();
  TubeContactState on, off;
  TubeContactConfig off_cfg;
  off_cfg.enabled = false;
  double max_on = 0.0, last_force = 0.0;
  TubeContactResult free;
  for (int k = 0; k < 60; ++k) {
    q[3] += 20e-6;  // insert the inner tube
    const TubeContactResult r = SolveTubeContact(model, TubeContactConfig{}, q, kX_W_B, collider, &on);
    ASSERT_TRUE(r.converged) << r.failure;
    max_on = std::max(max_on, r.max_penetration_m);
    last_force = MaxForceN(r.contacts);
    free = SolveTubeContact(model, off_cfg, q, kX_W_B, collider, &off);
  }
  EXPECT_LE(max_on, kMaxPenetrationM);
  EXPECT_GT(last_force, 0.1);  // N: a real push
  EXPECT_GT(free.max_penetration_m, 0.5 * kMm);
  EXPECT_TRUE(free.contacts.empty() || MaxForceN(free.contacts) == 0.0);
}

// Pressed on the wall by insertion, the curved tip is pushed sideways along
// it. With mu above the ratio it needs, it sticks: the touching point stays
// put and |f_t| < mu f_n; with a small mu it slides on the cone, |f_t| = mu f_n.
struct Pressed {
  double ratio_min = 1e9, ratio_max = 0.0;  // |f_t| / f_n over the pressed steps
  double surface_travel_m = 0.0;            // of the touching point on the wall
  bool any_sliding = false, all_sliding = true;
};

Pressed PressOnWall(double mu) {
  const robot::CtcrModel model;
  robot::Joints q = model.Home();
  const Wall wall{WallFor(model, q, 0.0)};
  const PhantomCollider collider = wall.Collider();
  TubeContactState st;
  Pressed out;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  bool touching = false;
  for (int k = 0; k < 30; ++k) {
    q[3] += 2e-6;  // a stuck tip takes ~0.45 N per 10 um of insertion
    const TubeContactResult r = SolveTubeContact(model, Precise(mu), q, kX_W_B, collider, &st);
    EXPECT_TRUE(r.converged) << r.failure;
    if (r.contacts.empty()) continue;
    const TubeContact& c = r.contacts.back();
    const double fn = c.f_W.dot(c.n_W);
    const double ft = (c.f_W - fn * c.n_W).norm();
    if (!touching) first = c.p_W_surface, touching = true;
    if (k < 5) continue;  // the first steps of contact
    out.ratio_min = std::min(out.ratio_min, ft / fn);
    out.ratio_max = std::max(out.ratio_max, ft / fn);
    out.surface_travel_m = (c.p_W_surface - first).norm();
    out.any_sliding = out.any_sliding || c.sliding;
    out.all_sliding = out.all_sliding && c.sliding;
  }
  return out;
}

// The tip's own tolerance (0.1 um per step, 25 steps) bounds how far a
// sticking point can creep.
constexpr double kStickTravelM = 5e-6;

TEST(TubeContact, BelowTheConeItSticksOnItItSlides) {
  const Pressed stick = PressOnWall(1.5);
  EXPECT_FALSE(stick.any_sliding);
  EXPECT_LT(stick.ratio_max, 1.5);
  EXPECT_GT(stick.ratio_min, 0.05);  // friction does hold it
  EXPECT_LT(stick.surface_travel_m, kStickTravelM);
  const Pressed slide = PressOnWall(0.05);
  EXPECT_TRUE(slide.all_sliding);
  EXPECT_NEAR(slide.ratio_min, 0.05, 1e-9);
  EXPECT_NEAR(slide.ratio_max, 0.05, 1e-9);
  EXPECT_GT(slide.surface_travel_m, 20 * kStickTravelM);
}

// A solid box, centre c and half sizes h, as 12 exact triangles and its exact SDF.
PhantomCollider BoxCollider(const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
  scenes::TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(c.x() + ((i & 1) ? h.x() : -h.x()), c.y() + ((i & 2) ? h.y() : -h.y()),
                            c.z() + ((i & 4) ? h.z() : -h.z()));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return PhantomCollider(m, [c, h](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  });
}

// The whole robot turned 60 deg about its base axis in one step (all three tubes
// alike: a rigid turn), its tip swinging past a cube that neither shape touches,
// centred on the tip's chord or beside it: the chord passes through the cube
// `chord_depth` deep.
struct Swing {
  TubeContactResult result;
  Eigen::Vector3d p_tip_start, p_tip_free;  // base frame: before, and where it goes without the cube
};

Swing SwingPastCube(double chord_depth) {
  const robot::CtcrModel model;
  const robot::Joints q0 = model.Home();
  robot::Joints q1 = q0;
  q1.head<3>().array() += 60.0 * std::acos(-1.0) / 180.0;
  const Eigen::Vector3d p0 = robot::SolveFk(model, q0, nullptr).X_B_tip.translation();
  const Eigen::Vector3d p1 = robot::SolveFk(model, q1, nullptr).X_B_tip.translation();
  EXPECT_GT((p1 - p0).norm(), 6 * kMm);  // so a 2 mm cube between them touches neither
  const double half = 1.0 * kMm;
  // Off the chord sideways (away from the base axis, toward the arc the tip
  // really sweeps) until the chord is only chord_depth inside.
  const Eigen::Vector3d mid = 0.5 * (p0 + p1);
  const Eigen::Vector3d out = Eigen::Vector3d(mid.x(), mid.y(), 0.0).normalized();
  const PhantomCollider cube = BoxCollider(mid + (half - chord_depth) * out, Eigen::Vector3d::Constant(half));
  TubeContactState st;
  const TubeContactResult start = SolveTubeContact(model, TubeContactConfig{}, q0, kX_W_B, cube, &st);
  EXPECT_TRUE(start.converged) << start.failure;
  EXPECT_TRUE(start.contacts.empty());
  return {SolveTubeContact(model, TubeContactConfig{}, q1, kX_W_B, cube, &st), p0, p1};
}

// A step whose sweep would carry the tip through the cube is caught at the
// face the tip approached (the tube stops there, pressing on it) rather than
// refused or let through; one whose chord only cuts a corner passes freely.
TEST(TubeContact, AStepAcrossASolidIsCaughtAtItsFaceACornerCutIsNot) {
  const double limit = TubeContactConfig{}.tunnel_depth_mm * kMm;
  const Swing through = SwingPastCube(2.0 * limit);
  ASSERT_TRUE(through.result.converged) << through.result.failure;
  EXPECT_LE(through.result.max_penetration_m, kMaxPenetrationM);
  ASSERT_FALSE(through.result.contacts.empty());
  EXPECT_GT(MaxForceN(through.result.contacts), 0.0);
  // Held on the side it came from: every force pushes back toward the start,
  // and the tip stopped short of the cube's far side.
  const Eigen::Vector3d travel = through.p_tip_free - through.p_tip_start;
  for (const TubeContact& c : through.result.contacts)
    if (c.f_W.squaredNorm() > 0.0) {
      EXPECT_LT(c.f_W.dot(travel), 0.0);
    }
  const Eigen::Vector3d p_tip = through.result.backbone.back().p_B;
  EXPECT_LT((p_tip - through.p_tip_start).dot(travel), 0.5 * travel.squaredNorm());
  const Swing corner = SwingPastCube(0.5 * limit);
  EXPECT_TRUE(corner.result.converged) << corner.result.failure;
  EXPECT_TRUE(corner.result.contacts.empty());
}

}  // namespace
}  // namespace ctcr::engine
