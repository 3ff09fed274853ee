#include "robot/statics.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/detail/backbone.h"
#include "robot/detail/loaded_shooting.h"

namespace ctcr::robot {

namespace {

using detail::LoadedLayout;
using detail::Vector6d;

// Central-difference steps at the converged solution. Unknowns are ~1-10 1/m
// and the shape is smooth in them: h^2 f''' and round-off (eps * 0.1 m / h)
// are both near 1e-10 relative. Forces: the tip moves ~5 mm/N and bends
// visibly only at ~1 N, so 0.1 mN is deep in the linear range and 1e4 times
// above round-off.
constexpr double kStepX = 1e-5;
constexpr double kStepForceN = 1e-4;
// A point within this of the plate or beyond the tip is refused (MakeLayout's merge).
constexpr double kMergeM = 1e-10;

void CheckPoints(const CtcrModel& model, const Joints& q, const std::vector<PointForce>& loads,
                 const std::vector<double>& query_s_m) {
  const double s_tip = TipArcLength(model, q);
  auto fail = [&](const std::string& what, std::size_t k, double s) {
    std::ostringstream m;
    m << what << " " << k << " at s = " << s * 1e3 << " mm: ";
    return m;
  };
  for (std::size_t k = 0; k < loads.size(); ++k) {
    const PointForce& f = loads[k];
    if (!std::isfinite(f.s_m) || !(f.s_m > kMergeM) || f.s_m > s_tip + kMergeM)
      throw std::invalid_argument(
          (fail("load", k, f.s_m) << "arc length outside (0, " << s_tip * 1e3 << "] mm (the tip)").str());
    if (!f.F_B.allFinite()) throw std::invalid_argument((fail("load", k, f.s_m) << "force is not finite").str());
  }
  for (std::size_t k = 0; k < query_s_m.size(); ++k) {
    const double s = query_s_m[k];
    if (!std::isfinite(s) || !(s > kMergeM) || s > s_tip + kMergeM)
      throw std::invalid_argument(
          (fail("query point", k, s) << "arc length outside (0, " << s_tip * 1e3 << "] mm (the tip)").str());
  }
}

// The solve on a fixed layout: directly from the warm start (or a guess from
// the unloaded shape), then, failing that, along a load ramp from zero.
struct LayoutSolve {
  bool converged = false;
  std::string failure;
  detail::LoadedShooting sh;
  int iterations = 0;
  int ramp_steps = 0;
};

LayoutSolve SolveOnLayout(const CtcrModel& model, const Joints& q, const LoadedLayout& L,
                          const std::vector<Eigen::Vector3d>& F, StaticsState* st,
                          const StaticsOptions& opt, std::vector<detail::Node>* nodes) {
  LayoutSolve out;
  long n_int = 0;
  auto attempt = [&](const std::vector<Eigen::Vector3d>& Fx, const Vector6d& x0, const detail::Matrix6d& J0,
                     bool have_J0, std::vector<detail::Node>* nd) {
    detail::LoadedShooting sh = detail::SolveLoadedShooting(model, L, q, Fx, x0, J0, have_J0, nd);
    n_int += sh.newton.evaluations;
    out.iterations += sh.newton.iterations;
    return sh;
  };
  // The unloaded torsions: the ramp's start, and with the force moments about
  // the plate at the unloaded points, a guess for a cold solve.
  auto unloaded_start = [&]() {
    const FkResult fk = SolveFk(model, q, &st->unloaded, FkOutput::kTipOnly);
    return std::pair<bool, Vector6d>(fk.converged, detail::PackUnknowns(st->unloaded.uz0_per_m,
                                                                        Eigen::Vector3d::Zero(), L.EI_tip));
  };
  Vector6d x0;
  if (st->has_warm_start) {
    x0 = detail::PackUnknowns(st->uz0_per_m, st->m0_B_Nm, L.EI_tip);
  } else {
    const auto [ok, xs] = unloaded_start();
    if (!ok) {
      out.failure = "the unloaded shape at these joints did not converge";
      st->integrations += n_int;
      return out;
    }
    detail::LoadedIvp free;
    detail::IntegrateLoaded(L, q, xs, std::vector<Eigen::Vector3d>(F.size(), Eigen::Vector3d::Zero()), &free,
                            nullptr);
    ++n_int;
    Eigen::Vector3d m0 = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < F.size(); ++k) m0 += free.p_points[k].cross(F[k]);
    x0 = detail::PackUnknowns(st->unloaded.uz0_per_m, m0, L.EI_tip);
  }
  out.sh = attempt(F, x0, st->dres_dx, st->has_warm_start && st->has_jacobian, nodes);
  out.converged = out.sh.converged;
  if (!out.converged) {
    const auto [ok, xs] = unloaded_start();
    Vector6d x = xs, x_prev = xs;
    detail::Matrix6d J = detail::Matrix6d::Identity();
    bool have_J = false;
    double t = 0.0, dt = 0.5, dt_prev = 0.0;
    const double dt_min = std::ldexp(1.0, -opt.max_ramp_halvings);
    std::vector<Eigen::Vector3d> Ft(F.size());
    while (ok && t < 1.0 && dt >= dt_min) {
      const double tt = std::min(1.0, t + dt);
      for (std::size_t k = 0; k < F.size(); ++k) Ft[k] = tt * F[k];
      // Secant predictor along the ramp.
      const Vector6d guess = dt_prev > 0.0 ? Vector6d(x + (x - x_prev) * ((tt - t) / dt_prev)) : x;
      detail::LoadedShooting sh = attempt(Ft, guess, J, have_J, tt == 1.0 ? nodes : nullptr);
      if (!sh.converged) {
        dt *= 0.5;
        continue;
      }
      ++out.ramp_steps;
      x_prev = x;
      x = sh.newton.x;
      J = sh.newton.J;
      have_J = sh.newton.have_J;
      dt_prev = tt - t;
      t = tt;
      dt = std::min(2.0 * dt, 0.5);
      if (t == 1.0) out.sh = std::move(sh);
    }
    out.converged = t == 1.0;
    ++st->ramps;
    if (!out.converged) {
      std::ostringstream m;
      m << "shooting did not converge beyond " << 100.0 * t << "% of the load (ramp step down to 1/"
        << std::ldexp(1.0, opt.max_ramp_halvings) << "): past a snap-through or buckling load, "
        << "or a shape the model cannot hold";
      out.failure = ok ? m.str() : "the unloaded shape at these joints did not converge";
    }
  }
  st->integrations += n_int;
  return out;
}

void StoreWarmStart(const LayoutSolve& r, const LoadedLayout& L, StaticsState* st) {
  ++st->solves;
  if (!r.converged) {
    ++st->failures;
    st->has_warm_start = false;
    st->has_jacobian = false;
    return;
  }
  st->uz0_per_m = r.sh.newton.x.head<3>();
  st->m0_B_Nm = r.sh.newton.x.tail<3>() * L.EI_tip;
  st->dres_dx = r.sh.newton.J;
  st->has_jacobian = r.sh.newton.have_J;
  st->has_warm_start = true;
}

void FillResult(const CtcrModel& model, const LoadedLayout& L, const LayoutSolve& r, std::size_t n_loads,
                const std::vector<detail::Node>* nodes, StaticsResult* res) {
  res->converged = r.converged;
  res->failure = r.failure;
  res->iterations = r.iterations;
  res->ramp_steps = r.ramp_steps;
  res->residual = r.sh.newton.residual;
  if (!r.converged) return;
  res->X_B_tip.linear() = r.sh.ivp.R_tip;
  res->X_B_tip.translation() = r.sh.ivp.p_tip;
  res->p_B_load.assign(r.sh.ivp.p_points.begin(), r.sh.ivp.p_points.begin() + long(n_loads));
  res->m0_B_Nm = r.sh.newton.x.tail<3>() * L.EI_tip;
  if (nodes) detail::SampleBackbone(model, L.seg.data(), int(L.seg.size()), L.s_tip, *nodes, &res->backbone);
}

// The load points followed by the query points, and one force per point.
void PointsOf(const std::vector<PointForce>& loads, const std::vector<double>& query_s_m,
              std::vector<double>* s, std::vector<Eigen::Vector3d>* F) {
  s->clear();
  F->clear();
  for (const PointForce& f : loads) {
    s->push_back(f.s_m);
    F->push_back(f.F_B);
  }
  for (double x : query_s_m) {
    s->push_back(x);
    F->push_back(Eigen::Vector3d::Zero());
  }
}

}  // namespace

double TipArcLength(const CtcrModel& model, const Joints& q) {
  double s = 0.0;
  for (int i = 0; i < kNumTubes; ++i) s = std::max(s, q[3 + i] + model.tube(i).length_m);
  return s;
}

StaticsResult SolveStatics(const CtcrModel& model, const Joints& q, const std::vector<PointForce>& loads,
                           StaticsState* state, FkOutput output, const StaticsOptions& options) {
  CheckPoints(model, q, loads, {});
  StaticsState local;
  StaticsState* st = state ? state : &local;
  StaticsResult res;
  const bool loaded =
      std::any_of(loads.begin(), loads.end(), [](const PointForce& f) { return !f.F_B.isZero(0.0); });
  std::vector<double> s;
  std::vector<Eigen::Vector3d> F;
  PointsOf(loads, {}, &s, &F);
  LoadedLayout L;  // the no-force path needs it only to place its loads' points
  if (loaded || !loads.empty()) detail::MakeLoadedLayout(model, q, s, &L);
  if (!loaded) {
    // Warm from the last solution, loaded or not: the unloaded shooting may
    // have other roots, and the released rod takes the one nearest its shape.
    if (st->has_warm_start && st->unloaded.uz0_per_m != st->uz0_per_m) {
      st->unloaded.uz0_per_m = st->uz0_per_m;
      st->unloaded.has_warm_start = true;
      st->unloaded.has_jacobian = false;
    }
    const FkResult fk = SolveFk(model, q, &st->unloaded, output);
    res.converged = fk.converged;
    res.failure = fk.converged ? "" : "the unloaded shape at these joints did not converge";
    res.X_B_tip = fk.X_B_tip;
    res.backbone = fk.backbone;
    res.residual = fk.residual;
    res.iterations = fk.iterations;
    if (fk.converged && !loads.empty()) {
      detail::LoadedIvp ivp;
      const Vector6d x = detail::PackUnknowns(st->unloaded.uz0_per_m, Eigen::Vector3d::Zero(), L.EI_tip);
      detail::IntegrateLoaded(L, q, x, F, &ivp, nullptr);
      res.p_B_load = ivp.p_points;
    }
    if (fk.converged) {
      st->uz0_per_m = st->unloaded.uz0_per_m;
      st->m0_B_Nm.setZero();
      st->has_warm_start = true;
    }
    return res;
  }
  std::vector<detail::Node> nodes;
  const bool want_backbone = output == FkOutput::kBackbone;
  const LayoutSolve r = SolveOnLayout(model, q, L, F, st, options, want_backbone ? &nodes : nullptr);
  StoreWarmStart(r, L, st);
  FillResult(model, L, r, loads.size(), want_backbone ? &nodes : nullptr, &res);
  return res;
}

ComplianceResult ComputeCompliance(const CtcrModel& model, const Joints& q,
                                   const std::vector<PointForce>& loads,
                                   const std::vector<double>& query_s_m, StaticsState* state,
                                   FkOutput output, const StaticsOptions& options) {
  CheckPoints(model, q, loads, query_s_m);
  StaticsState local;
  StaticsState* st = state ? state : &local;
  std::vector<double> s;
  std::vector<Eigen::Vector3d> F;
  PointsOf(loads, query_s_m, &s, &F);
  LoadedLayout L;
  detail::MakeLoadedLayout(model, q, s, &L);
  std::vector<detail::Node> nodes;
  const bool want_backbone = output == FkOutput::kBackbone;
  const LayoutSolve r = SolveOnLayout(model, q, L, F, st, options, want_backbone ? &nodes : nullptr);
  StoreWarmStart(r, L, st);
  ComplianceResult out;
  FillResult(model, L, r, loads.size(), want_backbone ? &nodes : nullptr, &out.statics);
  if (!r.converged) return out;

  const int nl = static_cast<int>(loads.size());
  const int first_query = query_s_m.empty() ? 0 : nl;
  const int nq = query_s_m.empty() ? nl : static_cast<int>(query_s_m.size());
  const Vector6d x = r.sh.newton.x;
  detail::LoadedIvp a, b;
  auto stacked = [&](const detail::LoadedIvp& v) {
    Eigen::VectorXd P(3 * nq);
    for (int k = 0; k < nq; ++k) P.segment<3>(3 * k) = v.p_points[first_query + k];
    return P;
  };
  detail::Matrix6d dr_dx;
  Eigen::MatrixXd dP_dx(3 * nq, 6), dr_dF(6, 3 * nl), dP_dF(3 * nq, 3 * nl);
  for (int j = 0; j < 6; ++j) {
    const double h = kStepX * std::max(1.0, std::abs(x[j]));
    Vector6d xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    detail::IntegrateLoaded(L, q, xp, F, &a, nullptr);
    detail::IntegrateLoaded(L, q, xm, F, &b, nullptr);
    dr_dx.col(j) = (a.residual - b.residual) / (2 * h);
    dP_dx.col(j) = (stacked(a) - stacked(b)) / (2 * h);
  }
  std::vector<Eigen::Vector3d> Fp = F, Fm = F;
  for (int c = 0; c < 3 * nl; ++c) {
    Fp[c / 3][c % 3] += kStepForceN;
    Fm[c / 3][c % 3] -= kStepForceN;
    detail::IntegrateLoaded(L, q, x, Fp, &a, nullptr);
    detail::IntegrateLoaded(L, q, x, Fm, &b, nullptr);
    Fp[c / 3][c % 3] = Fm[c / 3][c % 3] = F[c / 3][c % 3];
    dr_dF.col(c) = (a.residual - b.residual) / (2 * kStepForceN);
    dP_dF.col(c) = (stacked(a) - stacked(b)) / (2 * kStepForceN);
  }
  st->integrations += 2 * (6 + 3 * nl);
  // The unknowns move so that the residuals stay zero as the forces change.
  out.C = dP_dF - dP_dx * Eigen::PartialPivLU<detail::Matrix6d>(dr_dx).solve(dr_dF);
  st->dres_dx = dr_dx;
  st->has_jacobian = true;
  return out;
}

}  // namespace ctcr::robot
