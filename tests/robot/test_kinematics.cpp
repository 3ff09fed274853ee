// Forward kinematics against published values, closed forms and invariants.
#include "robot/kinematics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "robot/joint_limits.h"

namespace ctcr::robot {
namespace {

constexpr double kPi = std::numbers::pi;

// The conventions file: two public implementations agree to 0.04 mm; a correct
// implementation reproduces them within 0.05 mm.
constexpr double kReferenceTolM = 0.05e-3;

struct ReferenceRow {
  double beta_mm[3];
  double alpha_rad[3];
  double tip_mm[3];
};
const ReferenceRow kRows[] = {
    {{-40, -20, 0}, {0, 0, 0}, {12.527, 0.000, 97.204}},
    {{-40, -20, 0}, {0, kPi, 0}, {-0.786, 0.000, 98.833}},
    {{-40, -20, 0}, {kPi / 2, 0, 0}, {7.272, 6.043, 97.914}},
    {{-10, -5, 0}, {0, kPi / 2, 0}, {9.526, 16.444, 126.027}},
    {{-57, -40, -20}, {0.5, -1, 2}, {9.991, -3.124, 80.741}},
    {{-30, -30, 0}, {kPi, 0, 0}, {-5.925, 0.000, 108.267}},
};

Joints RowJoints(const ReferenceRow& r) {
  Eigen::Matrix<double, 6, 1> v;
  v << r.alpha_rad[0], r.alpha_rad[1], r.alpha_rad[2], r.beta_mm[0], r.beta_mm[1], r.beta_mm[2];
  return JointsFromRadMm(v);
}

TEST(Kinematics, SixReferenceRowsWithin005mm) {
  const CtcrModel model;
  for (const auto& row : kRows) {
    const FkResult fk = SolveFk(model, RowJoints(row), nullptr);
    ASSERT_TRUE(fk.converged);
    const Eigen::Vector3d expected(row.tip_mm[0] * 1e-3, row.tip_mm[1] * 1e-3, row.tip_mm[2] * 1e-3);
    EXPECT_LT((fk.X_B_tip.translation() - expected).norm(), kReferenceTolM)
        << "beta_mm: [" << row.beta_mm[0] << ", " << row.beta_mm[1] << ", " << row.beta_mm[2]
        << "]\nalpha_rad: [" << row.alpha_rad[0] << ", " << row.alpha_rad[1] << ", " << row.alpha_rad[2]
        << "]\ntip_mm: " << (fk.X_B_tip.translation() * 1e3).transpose();
  }
}

// robot-notes.md: coarse RK4 (one step per segment) is within 0.01 mm of a
// finely resolved solution; the default (25 mm steps) must be at least that good.
constexpr double kDiscretisationTolM = 0.01e-3;

TEST(Kinematics, DefaultStepMatchesFineIntegration) {
  const CtcrModel coarse;
  FkOptions fine_opt;
  fine_opt.max_step_mm = 0.25;
  const CtcrModel fine(TubeSet{}, fine_opt);
  JointSampler sampler(coarse);
  std::mt19937_64 rng(7);
  for (int k = 0; k < 200; ++k) {
    const Joints q = sampler.Sample(rng);
    const FkResult a = SolveFk(coarse, q, nullptr, FkOutput::kTipOnly);
    const FkResult b = SolveFk(fine, q, nullptr, FkOutput::kTipOnly);
    ASSERT_TRUE(a.converged && b.converged);
    EXPECT_LT((a.X_B_tip.translation() - b.X_B_tip.translation()).norm(), kDiscretisationTolM);
  }
}

// A tube set whose middle and outer tubes are straight and 1e-8 times as stiff
// as the inner one: the inner tube alone decides the shape.
TubeSet SinglePrecurvedTube() {
  TubeSet t;
  t.middle.kappa_per_mm = 0.0;
  t.middle.youngs_modulus_GPa = 1e-6;
  t.outer.youngs_modulus_GPa = 1e-6;
  return t;
}

// Leakage of the soft tubes' stiffness (EI ratio ~7e-7) over a 60 mm arc plus
// RK4 error at 1 mm steps: far below 0.1 um.
constexpr double kClosedFormTolM = 1e-7;
constexpr double kClosedFormRotTol = 1e-6;  // rad

TEST(Kinematics, SinglePrecurvedTubeIsCircularArc) {
  FkOptions opt;
  opt.max_step_mm = 1.0;
  const CtcrModel model(SinglePrecurvedTube(), opt);
  const TubeSI& in = model.tube(TubeId::kInner);
  for (double alpha : {0.0, 0.7, -2.5}) {
    Joints q;
    q << alpha, 0.3, -1.0, -0.030, -0.030, -0.010;
    const FkResult fk = SolveFk(model, q, nullptr);
    ASSERT_TRUE(fk.converged);
    const double kappa = in.kappa_per_m;
    const double s_c = q[3] + in.straight_length_m;  // start of the arc
    const double theta = kappa * in.curved_length_m;
    const Eigen::Vector3d dir(std::cos(alpha), std::sin(alpha), 0.0);
    const Eigen::Vector3d p_expected =
        Eigen::Vector3d(0, 0, s_c) + (1 - std::cos(theta)) / kappa * dir + std::sin(theta) / kappa * Eigen::Vector3d::UnitZ();
    EXPECT_LT((fk.X_B_tip.translation() - p_expected).norm(), kClosedFormTolM);
    // Material frame: turned by alpha, then bent about its own y axis.
    const Eigen::Matrix3d R_expected =
        (Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    EXPECT_LT((fk.X_B_tip.linear() - R_expected).norm(), kClosedFormRotTol);
    // Every backbone point beyond s_c lies on the circle of radius 1/kappa.
    const Eigen::Vector3d centre = Eigen::Vector3d(0, 0, s_c) + dir / kappa;
    for (const auto& bp : fk.backbone) {
      if (bp.s_m <= s_c) {
        EXPECT_LT(bp.p_B.head<2>().norm(), kClosedFormTolM);
        EXPECT_NEAR(bp.p_B.z(), bp.s_m, kClosedFormTolM);
      } else {
        const double phi = kappa * (bp.s_m - s_c);
        const Eigen::Vector3d on_arc = Eigen::Vector3d(0, 0, s_c) + (1 - std::cos(phi)) / kappa * dir +
                                       std::sin(phi) / kappa * Eigen::Vector3d::UnitZ();
        // Interpolated samples: cubic Hermite error on this arc is ~1e-8 m.
        EXPECT_LT((bp.p_B - on_arc).norm(), 1e-7);
        EXPECT_NEAR((bp.p_B - centre).norm(), 1.0 / kappa, 1e-7);
      }
    }
  }
}

TEST(Kinematics, IdenticalTubesRotatedByPiCancel) {
  TubeSet t;
  t.middle = t.inner;
  t.outer.youngs_modulus_GPa = 1e-6;
  t.home_beta_mm = {-30.0, -30.0, 0.0};  // the default home has the middle tube ahead
  const CtcrModel model(t);
  // Exact cancellation: only round-off of sin(pi) remains.
  constexpr double kCancelTolM = 1e-12;
  for (double a : {0.0, 0.3, -1.9}) {
    Joints q;
    q << a, a + kPi, 0.4, -0.030, -0.030, 0.0;
    const FkResult fk = SolveFk(model, q, nullptr);
    ASSERT_TRUE(fk.converged);
    const double s_tip = q[3] + model.tube(0).length_m;
    EXPECT_LT((fk.X_B_tip.translation() - Eigen::Vector3d(0, 0, s_tip)).norm(), kCancelTolM);
    const Eigen::Matrix3d R_expected = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((fk.X_B_tip.linear() - R_expected).norm(), 1e-12);
  }
}

// Torsionally rigid closed form: psi_i = alpha_i everywhere, so each segment
// is an arc of constant curvature u = sum EI_i k_i R_z(alpha_i) e_y / sum EI_i,
// integrated exactly with Rodrigues' formula.
Eigen::Vector3d RigidTip(const CtcrModel& m, const Joints& q) {
  std::vector<double> pts = {0.0};
  double s_tip = 0.0;
  for (int i = 0; i < 3; ++i) s_tip = std::max(s_tip, q[3 + i] + m.tube(i).length_m);
  for (int i = 0; i < 3; ++i)
    for (double v : {q[3 + i] + m.tube(i).length_m, q[3 + i] + m.tube(i).straight_length_m})
      if (v > 0 && v < s_tip) pts.push_back(v);
  pts.push_back(s_tip);
  std::sort(pts.begin(), pts.end());
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (std::size_t j = 0; j + 1 < pts.size(); ++j) {
    const double mid = 0.5 * (pts[j] + pts[j + 1]), L = pts[j + 1] - pts[j];
    if (L <= 0) continue;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    double EI = 0.0;
    for (int i = 0; i < 3; ++i) {
      const TubeSI& t = m.tube(i);
      if (q[3 + i] + t.length_m <= mid) continue;
      EI += t.EI_Nm2;
      if (mid > q[3 + i] + t.straight_length_m)
        u += t.EI_Nm2 * t.kappa_per_m * Eigen::Vector3d(-std::sin(q[i]), std::cos(q[i]), 0);
    }
    u /= EI;
    const double k = u.norm();
    Eigen::Matrix3d U;
    U << 0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0;
    const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
    if (k == 0) {
      p += R * e3 * L;
      continue;
    }
    const Eigen::Vector3d integral =
        L * e3 + (1 - std::cos(k * L)) / (k * k) * U * e3 + (k * L - std::sin(k * L)) / (k * k * k) * U * U * e3;
    p += R * integral;
    R = R * (Eigen::Matrix3d::Identity() + std::sin(k * L) / k * U + (1 - std::cos(k * L)) / (k * k) * U * U);
  }
  return p;
}

TEST(Kinematics, StiffTorsionMatchesRigidClosedForm) {
  TubeSet t;
  // nu -> -1 makes G = E / (2 (1 + nu)) 5e7 times E: EI/GJ = 1 + nu = 1e-8.
  for (TubeParams* tp : {&t.inner, &t.middle, &t.outer}) tp->poisson_ratio = -0.99999999;
  FkOptions opt;
  opt.max_step_mm = 1.0;
  const CtcrModel model(t, opt);
  const CtcrModel compliant;  // default torsion, to show the test can tell them apart
  // Torsion leakage ~1e-8 relative over 0.1 m plus RK4 round-off.
  constexpr double kRigidTolM = 1e-8;
  JointSampler sampler(model);
  std::mt19937_64 rng(11);
  double max_compliance_effect = 0.0;
  for (int k = 0; k < 50; ++k) {
    const Joints q = sampler.Sample(rng);
    const FkResult fk = SolveFk(model, q, nullptr, FkOutput::kTipOnly);
    ASSERT_TRUE(fk.converged);
    const Eigen::Vector3d p_rigid = RigidTip(model, q);
    EXPECT_LT((fk.X_B_tip.translation() - p_rigid).norm(), kRigidTolM) << "q: " << q.transpose();
    const FkResult c = SolveFk(compliant, q, nullptr, FkOutput::kTipOnly);
    max_compliance_effect = std::max(max_compliance_effect, (c.X_B_tip.translation() - p_rigid).norm());
  }
  // Torsional compliance of Table I moves some tips by well over 0.1 mm.
  EXPECT_GT(max_compliance_effect, 1e-4);
}

TEST(Kinematics, WarmStartGivesTheColdAnswer) {
  const CtcrModel model;
  JointSampler sampler(model);
  std::mt19937_64 rng(3);
  FkState warm;
  Joints q = sampler.Sample(rng);
  // Converged answers of the same BVP differ by the Newton tolerance only.
  constexpr double kWarmColdTolM = 1e-9;
  for (int k = 0; k < 100; ++k) {
    Joints dq = Joints::Zero();
    dq[k % 6] = (k % 6 < 3) ? 0.01 : -0.0002;  // a path of small joint moves
    q = ProjectToLimits(model, q + dq);
    const FkResult a = SolveFk(model, q, &warm);
    const FkResult b = SolveFk(model, q, nullptr);
    ASSERT_TRUE(a.converged && b.converged);
    EXPECT_LT((a.X_B_tip.translation() - b.X_B_tip.translation()).norm(), kWarmColdTolM);
    EXPECT_LE(a.iterations, b.iterations);
  }
  EXPECT_EQ(warm.failures, 0);
}

TEST(Kinematics, BackboneIsDenseOrderedAndKnowsTheOutermostTube) {
  const CtcrModel model;
  JointSampler sampler(model);
  std::mt19937_64 rng(5);
  const double spacing = model.fk_options().backbone_spacing_mm * 1e-3;
  for (int k = 0; k < 50; ++k) {
    const Joints q = sampler.Sample(rng);
    const FkResult fk = SolveFk(model, q, nullptr);
    ASSERT_TRUE(fk.converged);
    const auto& bb = fk.backbone;
    ASSERT_GE(bb.size(), 2u);
    EXPECT_EQ(bb.front().s_m, 0.0);
    EXPECT_LT((bb.front().p_B).norm(), 1e-15);
    const double s_tip = q[3] + model.tube(0).length_m;
    EXPECT_NEAR(bb.back().s_m, s_tip, 1e-15);
    EXPECT_LT((bb.back().p_B - fk.X_B_tip.translation()).norm(), 1e-15);
    for (std::size_t j = 1; j < bb.size(); ++j) {
      EXPECT_GT(bb[j].s_m, bb[j - 1].s_m);
      EXPECT_LE(bb[j].s_m - bb[j - 1].s_m, spacing + 1e-12);
      // Chord never longer than arc length.
      EXPECT_LE((bb[j].p_B - bb[j - 1].p_B).norm(), bb[j].s_m - bb[j - 1].s_m + 1e-12);
      EXPECT_LT((bb[j].R_B.transpose() * bb[j].R_B - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    }
    // Transition points are samples; the radius is that of the outermost tube present.
    for (int i = 0; i < 3; ++i) {
      const double e = q[3 + i] + model.tube(i).length_m;
      if (e <= 0) continue;
      bool found = false;
      for (const auto& bp : bb) found = found || std::abs(bp.s_m - e) < 1e-15;
      EXPECT_TRUE(found) << "tube end " << i << " at s=" << e;
    }
    for (const auto& bp : bb) {
      int outermost = 0;
      for (int i = 0; i < 3; ++i)
        if (bp.s_m <= q[3 + i] + model.tube(i).length_m + 1e-15) outermost = i;
      EXPECT_EQ(static_cast<int>(bp.outermost), outermost) << "s=" << bp.s_m;
      EXPECT_EQ(bp.outer_radius_m, model.tube(outermost).outer_radius_m);
    }
  }
}

TEST(Kinematics, NonConvergenceIsReportedAndCounted) {
  FkOptions opt;
  opt.max_newton_iterations = 1;
  opt.residual_tol_per_m = 1e-15;
  const CtcrModel model(TubeSet{}, opt);
  FkState st;
  Joints q = RowJoints(kRows[4]);  // needs several Newton steps from cold
  const FkResult fk = SolveFk(model, q, &st);
  EXPECT_FALSE(fk.converged);
  EXPECT_GT(fk.residual, opt.residual_tol_per_m);
  EXPECT_EQ(st.failures, 1);
  EXPECT_FALSE(st.has_warm_start);  // a failed answer must not seed the next solve
}

TEST(Kinematics, ToStringNamesTubes) {
  EXPECT_STREQ(ToString(TubeId::kInner), "inner");
  EXPECT_STREQ(ToString(TubeId::kMiddle), "middle");
  EXPECT_STREQ(ToString(TubeId::kOuter), "outer");
}

TEST(Kinematics, BadTubeSetThrows) {
  TubeSet t;
  t.inner.id_mm = 2.0;  // larger than od_mm
  EXPECT_THROW(CtcrModel{t}, std::invalid_argument);
  TubeSet u;
  u.home_beta_mm = {-10.0, -20.0, 0.0};  // inner ahead of middle
  EXPECT_THROW(CtcrModel{u}, std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::robot
