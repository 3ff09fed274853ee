// The rod under point forces against closed forms, an independent solver,
// reciprocity, finite differences and the equilibrium it must satisfy.
#include "robot/statics.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "robot/detail/loaded_shooting.h"
#include "robot/joint_limits.h"

namespace ctcr::robot {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMm = 1e-3;

Joints RadMm(double ai, double am, double ao, double bi, double bm, double bo) {
  Eigen::Matrix<double, 6, 1> v;
  v << ai, am, ao, bi, bm, bo;
  return JointsFromRadMm(v);
}

double TipS(const CtcrModel& m, const Joints& q) { return TipArcLength(m, q); }

std::vector<Joints> RandomJoints(const CtcrModel& m, int n, unsigned seed) {
  JointSampler sampler(m);
  std::mt19937_64 rng(seed);
  std::vector<Joints> q(n);
  for (auto& x : q) x = sampler.Sample(rng);
  return q;
}

// The issue: with no load the present FK's tip, to 1e-9 m.
constexpr double kNoLoadTolM = 1e-9;

TEST(Statics, NoLoadIsTheUnloadedFk) {
  const CtcrModel model;
  std::vector<Joints> qs = {RadMm(0, 0, 0, -40, -20, 0),       RadMm(0, kPi, 0, -40, -20, 0),
                            RadMm(kPi / 2, 0, 0, -40, -20, 0), RadMm(0, kPi / 2, 0, -10, -5, 0),
                            RadMm(0.5, -1, 2, -57, -40, -20),  RadMm(kPi, 0, 0, -30, -30, 0)};
  for (const Joints& q : RandomJoints(model, 100, 3)) qs.push_back(q);
  for (const Joints& q : qs) {
    const FkResult fk = SolveFk(model, q, nullptr);
    ASSERT_TRUE(fk.converged);
    const double s_mid = 0.5 * TipS(model, q);
    for (const std::vector<PointForce>& loads :
         {std::vector<PointForce>{}, std::vector<PointForce>{{s_mid, Eigen::Vector3d::Zero()},
                                                             {TipS(model, q), Eigen::Vector3d::Zero()}}}) {
      const StaticsResult st = SolveStatics(model, q, loads, nullptr);
      ASSERT_TRUE(st.converged) << st.failure;
      EXPECT_LT((st.X_B_tip.translation() - fk.X_B_tip.translation()).norm(), kNoLoadTolM);
      EXPECT_TRUE(st.X_B_tip.linear().isApprox(fk.X_B_tip.linear(), 1e-12));
      ASSERT_EQ(st.backbone.size(), fk.backbone.size());
      ASSERT_EQ(st.p_B_load.size(), loads.size());
      if (!loads.empty()) {  // the tip load's point is the tip
        EXPECT_LT((st.p_B_load[1] - fk.X_B_tip.translation()).norm(), 1e-6);
      }
    }
  }
}

// Straight tubes: stepped Euler-Bernoulli cantilever from the plate.
TubeSet StraightTubes() {
  TubeSet t;
  t.inner.kappa_per_mm = t.middle.kappa_per_mm = 0.0;
  return t;
}

// delta = F int_0^L (L - s)^2 / EI(s) ds over the pieces of constant EI (exact).
double CantileverDeflection(const CtcrModel& m, const Joints& q, double F) {
  std::vector<double> pts = {0.0};
  for (int i = 0; i < kNumTubes; ++i) pts.push_back(std::max(0.0, q[3 + i] + m.tube(i).length_m));
  std::sort(pts.begin(), pts.end());
  const double L = pts.back();
  double integral = 0.0;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const double a = pts[k], b = pts[k + 1];
    if (b - a <= 0.0) continue;
    double EI = 0.0;
    for (int i = 0; i < kNumTubes; ++i)
      if (q[3 + i] + m.tube(i).length_m > 0.5 * (a + b)) EI += m.tube(i).EI_Nm2;
    integral += (std::pow(L - a, 3) - std::pow(L - b, 3)) / 3.0 / EI;
  }
  return F * integral;
}

// The bound. At 10 mN the deflection is ~0.05 mm of a 100 mm rod:
// the geometric nonlinearity, ~(delta/L)^2, is ~1e-6 of it.
constexpr double kCantileverRelTol = 0.005;

TEST(Statics, SmallLateralTipForceIsTheSteppedCantilever) {
  const CtcrModel model(StraightTubes());
  const double F = 0.01;  // N
  for (const Joints& q : {RadMm(0, 0, 0, -40, -20, 0), RadMm(0.3, 1, -2, -57, -40, -20),
                          RadMm(0, 0, 0, -10, -5, 0)}) {
    const double expected = CantileverDeflection(model, q, F);
    const FkResult free = SolveFk(model, q, nullptr);
    for (const Eigen::Vector3d& dir : {Eigen::Vector3d(Eigen::Vector3d::UnitX()), Eigen::Vector3d(Eigen::Vector3d::UnitY())}) {
      const StaticsResult st = SolveStatics(model, q, {{TipS(model, q), F * dir}}, nullptr);
      ASSERT_TRUE(st.converged) << st.failure;
      const double delta = (st.X_B_tip.translation() - free.X_B_tip.translation()).dot(dir);
      EXPECT_NEAR(delta, expected, kCantileverRelTol * expected) << "q " << JointsToRadMm(q).transpose();
    }
  }
}

// robot-notes.md: loaded tips of an independent solver (agrees with pyctr and
// Euler-Bernoulli), rounded to 0.1 um. Its unloaded tips agree with ours to
// 0.5 um; 2 um covers the rounding and both solvers' discretisation.
constexpr double kReferenceTipTolM = 2e-6;

TEST(Statics, ReferenceLoadedTips) {
  const CtcrModel model;
  struct Row {
    Joints q;
    Eigen::Vector3d F, unloaded_mm, loaded_mm;
  };
  const Row rows[] = {
      {RadMm(0, 0, 0, -40, -20, 0), {0.2, 0, 0}, {12.5315, 0, 97.2326}, {13.6479, 0, 96.8876}},
      {RadMm(0, 0, 0, -40, -20, 0), {0, 0.2, 0}, {12.5315, 0, 97.2326}, {12.5215, 1.4437, 97.2097}},
      {RadMm(0, 0, 0, -40, -20, 0), {0, 0, -0.2}, {12.5315, 0, 97.2326}, {12.8740, 0, 97.1261}},
      {RadMm(0.5, -1, 2, -57, -40, -20), {0.1, -0.1, 0.05}, {9.9947, -3.1268, 80.7502}, {10.6291, -3.9259, 80.5534}},
  };
  for (const Row& r : rows) {
    const FkResult free = SolveFk(model, r.q, nullptr);
    const StaticsResult st = SolveStatics(model, r.q, {{TipS(model, r.q), r.F}}, nullptr);
    ASSERT_TRUE(st.converged) << st.failure;
    EXPECT_LT((free.X_B_tip.translation() - r.unloaded_mm * kMm).norm(), kReferenceTipTolM);
    EXPECT_LT((st.X_B_tip.translation() - r.loaded_mm * kMm).norm(), kReferenceTipTolM)
        << "loaded tip mm " << (st.X_B_tip.translation() / kMm).transpose();
  }
}

// Maxwell-Betti: the tangent compliance of an elastic rod under dead loads is
// symmetric. The discrete rod is not exactly: one RK4 step per segment is no
// discrete energy minimiser, and the asymmetry falls as h^4 with the step
// (measured 4e-5 of C at the default 25 mm, 2.5e-7 at 10 mm, 1.6e-7 at 5 mm).
// So: 1e-4 of C at the default step, and 1e-6 at 2.5 mm, where what is left
// is the central differences' error (~1e-9 of C).
constexpr double kReciprocityRelTolDefaultStep = 1e-4;
constexpr double kReciprocityRelTolFineStep = 1e-6;

TEST(Statics, ComplianceIsReciprocal) {
  FkOptions fine_opt;
  fine_opt.max_step_mm = 2.5;
  const CtcrModel fine(TubeSet{}, fine_opt), coarse;
  for (const auto& [model, tol] : {std::pair<const CtcrModel*, double>{&coarse, kReciprocityRelTolDefaultStep},
                                   std::pair<const CtcrModel*, double>{&fine, kReciprocityRelTolFineStep}}) {
    for (const Joints& q : {RadMm(0, 0, 0, -40, -20, 0), RadMm(0.5, -1, 2, -57, -40, -20)}) {
      const double s_tip = TipS(*model, q);
      for (const Eigen::Vector3d& F_tip : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, -0.05, 0.02)}) {
        const std::vector<PointForce> loads = {{0.6 * s_tip, Eigen::Vector3d::Zero()}, {s_tip, F_tip}};
        const ComplianceResult c = ComputeCompliance(*model, q, loads, {}, nullptr);
        ASSERT_TRUE(c.statics.converged) << c.statics.failure;
        ASSERT_EQ(c.C.rows(), 6);
        ASSERT_EQ(c.C.cols(), 6);
        const double scale = c.C.cwiseAbs().maxCoeff();
        EXPECT_GT(scale, 1e-3);  // m/N: a 0.1 N push moves the tip ~1 mm
        EXPECT_LT((c.C - c.C.transpose()).cwiseAbs().maxCoeff(), tol * scale) << "C =\n" << c.C;
      }
    }
  }
}

// Against the difference of two loaded solves, +-1 mN around the load: h^2 p'''
// is ~1e-6 of C (the response bends visibly at ~1 N) and the solves' residual
// (1e-9 1/m) moves points by ~1e-11 m, 5e-9 of C per 2 mN.
constexpr double kComplianceFdRelTol = 1e-4;

TEST(Statics, ComplianceMatchesDifferencesOfLoadedSolves) {
  const CtcrModel model;
  const Joints q = RadMm(0.5, -1, 2, -57, -40, -20);
  const double s_tip = TipS(model, q);
  std::vector<PointForce> loads = {{0.55 * s_tip, Eigen::Vector3d(0.02, 0.01, 0)},
                                   {s_tip, Eigen::Vector3d(0.05, -0.05, 0.02)}};
  const std::vector<double> query = {0.4 * s_tip, 0.8 * s_tip, s_tip};
  const ComplianceResult c = ComputeCompliance(model, q, loads, query, nullptr);
  ASSERT_TRUE(c.statics.converged);
  ASSERT_EQ(c.C.rows(), 9);
  ASSERT_EQ(c.C.cols(), 6);
  const double scale = c.C.cwiseAbs().maxCoeff();
  constexpr double kH = 1e-3;  // N
  for (int col = 0; col < 6; ++col) {
    std::vector<PointForce> lp = loads, lm = loads;
    lp[col / 3].F_B[col % 3] += kH;
    lm[col / 3].F_B[col % 3] -= kH;
    // The queried points as zero-force loads: the same layout as c's.
    for (double sq : query) {
      lp.push_back({sq, Eigen::Vector3d::Zero()});
      lm.push_back({sq, Eigen::Vector3d::Zero()});
    }
    const StaticsResult ra = SolveStatics(model, q, lp, nullptr, FkOutput::kTipOnly);
    const StaticsResult rb = SolveStatics(model, q, lm, nullptr, FkOutput::kTipOnly);
    ASSERT_TRUE(ra.converged && rb.converged);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d fd = (ra.p_B_load[2 + k] - rb.p_B_load[2 + k]) / (2 * kH);
      EXPECT_LT((fd - c.C.block<3, 1>(3 * k, col)).cwiseAbs().maxCoeff(), kComplianceFdRelTol * scale)
          << "query " << k << " column " << col << ": fd " << fd.transpose() << " C "
          << c.C.block<3, 1>(3 * k, col).transpose();
    }
  }
}

// The converged shape in equilibrium: m(tip) = 0, m(s) = sum over distal
// forces of (p_k - p(s)) x F_k (statics of the distal part), the twisting
// part of m equals the tubes' torsional moments, tube ends torque free. The
// moment balance is integrated by RK4 along a shape that RK4 also integrates:
// a few 1e-9 of |m|; the torsion check compares two differently integrated
// quantities (2e-6 of the shape), so it gets 1e-5 of the largest moment.
constexpr double kMomentBalanceRel = 1e-8;
constexpr double kTorsionBalanceRel = 1e-5;

TEST(Statics, ConvergedShapeIsInEquilibrium) {
  const CtcrModel model;
  const Joints q = RadMm(0.5, -1, 2, -57, -40, -20);
  const double s_tip = TipS(model, q);
  const std::vector<PointForce> loads = {{0.5 * s_tip, Eigen::Vector3d(-0.05, 0.03, 0.01)},
                                         {s_tip, Eigen::Vector3d(0.1, -0.1, 0.05)}};
  StaticsState state;
  const StaticsResult r = SolveStatics(model, q, loads, &state);
  ASSERT_TRUE(r.converged) << r.failure;

  detail::LoadedLayout L;
  detail::MakeLoadedLayout(model, q, {loads[0].s_m, loads[1].s_m}, &L);
  detail::LoadedIvp ivp;
  std::vector<detail::Node> nodes;
  std::vector<detail::LoadedNodeState> ns;
  detail::IntegrateLoaded(L, q, detail::PackUnknowns(state.uz0_per_m, state.m0_B_Nm, L.EI_tip),
                          {loads[0].F_B, loads[1].F_B}, &ivp, &nodes, &ns);
  double m_max = 0.0;
  for (const auto& n : ns) m_max = std::max(m_max, n.m_B.norm());
  ASSERT_GT(m_max, 1e-3);  // N m: the loads bend the rod
  EXPECT_LT(ns.back().m_B.norm(), 1e-9 * L.EI_tip);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    Eigen::Vector3d m_expected = Eigen::Vector3d::Zero();
    for (std::size_t f = 0; f < loads.size(); ++f)
      if (loads[f].s_m > nodes[k].s)
        m_expected += (ivp.p_points[f] - nodes[k].p).cross(loads[f].F_B);
    EXPECT_LT((ns[k].m_B - m_expected).norm(), kMomentBalanceRel * m_max) << "s " << nodes[k].s;
    const detail::Segment& g = L.seg[nodes[k].segment];
    double torsion = 0.0;
    for (int i = 0; i < kNumTubes; ++i)
      if (g.present >> i & 1u) torsion += model.tube(i).GJ_Nm2 * ns[k].uz[i];
    const double m_z = nodes[k].R.col(2).dot(ns[k].m_B);
    EXPECT_LT(std::abs(m_z - torsion), kTorsionBalanceRel * m_max) << "s " << nodes[k].s;
  }
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(ivp.residual[i]), 1e-9);
  // The plate's moment is the loads' moment about it.
  Eigen::Vector3d m0 = Eigen::Vector3d::Zero();
  for (std::size_t f = 0; f < loads.size(); ++f) m0 += r.p_B_load[f].cross(loads[f].F_B);
  EXPECT_LT((r.m0_B_Nm - m0).norm(), kMomentBalanceRel * m_max);
}

// Warm solves along a load path land where cold ones do.
TEST(Statics, WarmAndColdSolvesAgree) {
  const CtcrModel model;
  const Joints q = RadMm(0, 0, 0, -40, -20, 0);
  const double s_tip = TipS(model, q);
  StaticsState warm;
  for (int k = 0; k <= 20; ++k) {
    const std::vector<PointForce> loads = {{s_tip, Eigen::Vector3d(0.01 * k, -0.005 * k, 0.0)}};
    const StaticsResult a = SolveStatics(model, q, loads, &warm, FkOutput::kTipOnly);
    const StaticsResult b = SolveStatics(model, q, loads, nullptr, FkOutput::kTipOnly);
    ASSERT_TRUE(a.converged && b.converged);
    EXPECT_LT((a.X_B_tip.translation() - b.X_B_tip.translation()).norm(), 1e-9);
  }
  EXPECT_EQ(warm.failures, 0);
}

// A load too large for a direct Newton solve is ramped, and the ramped shape
// is still in equilibrium (its tip is where the same load reached in small
// warm steps puts it).
TEST(Statics, LargeLoadIsReachedByContinuation) {
  const CtcrModel model;
  const Joints q = RadMm(0, 0, 0, -40, -20, 0);
  const double s_tip = TipS(model, q);
  const Eigen::Vector3d F(3.0, 2.0, 0.0);  // N: bends the exposed tubes through tens of degrees
  const StaticsResult cold = SolveStatics(model, q, {{s_tip, F}}, nullptr);
  ASSERT_TRUE(cold.converged) << cold.failure;
  StaticsState warm;
  StaticsResult path;
  for (int k = 1; k <= 40; ++k) path = SolveStatics(model, q, {{s_tip, F * (k / 40.0)}}, &warm);
  ASSERT_TRUE(path.converged);
  EXPECT_LT((cold.X_B_tip.translation() - path.X_B_tip.translation()).norm(), 1e-8);
  EXPECT_GT((cold.X_B_tip.translation() - SolveFk(model, q, nullptr).X_B_tip.translation()).norm(), 5 * kMm);
}

TEST(Statics, FailureIsExplicit) {
  FkOptions fk;
  fk.max_newton_iterations = 1;  // a solver that cannot get far
  const CtcrModel model(TubeSet{}, fk);
  const Joints q = RadMm(0, 0, 0, -40, -20, 0);
  StaticsOptions no_ramp;
  no_ramp.max_ramp_halvings = 0;
  StaticsState st;
  const StaticsResult r = SolveStatics(model, q, {{TipS(model, q), Eigen::Vector3d(20, 0, 0)}}, &st,
                                       FkOutput::kBackbone, no_ramp);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.failure.find("did not converge"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.backbone.empty());
  EXPECT_FALSE(st.has_warm_start);
  EXPECT_EQ(st.failures, 1);
  EXPECT_EQ(st.ramps, 1);
  const ComplianceResult c = ComputeCompliance(model, q, {{TipS(model, q), Eigen::Vector3d(20, 0, 0)}}, {},
                                               nullptr, FkOutput::kTipOnly, no_ramp);
  EXPECT_FALSE(c.statics.converged);
  EXPECT_EQ(c.C.size(), 0);
}

TEST(Statics, LoadsOffTheBackboneAreRefused) {
  const CtcrModel model;
  const Joints q = RadMm(0, 0, 0, -40, -20, 0);
  const double s_tip = TipS(model, q);
  for (double s : {0.0, -0.01, s_tip + 1e-6, std::nan("")}) {
    try {
      SolveStatics(model, q, {{s, Eigen::Vector3d(0.1, 0, 0)}}, nullptr);
      ADD_FAILURE() << "s = " << s << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("arc length outside"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(SolveStatics(model, q, {{s_tip, Eigen::Vector3d(std::nan(""), 0, 0)}}, nullptr),
               std::invalid_argument);
  EXPECT_THROW(ComputeCompliance(model, q, {{s_tip, Eigen::Vector3d(0.1, 0, 0)}}, {-1.0}, nullptr),
               std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::robot
