// The sink and the source, and the spill: the sink's draw toward its mouth (a velocity
// change before the density solve), its capture and removal after the move (whole, or
// fading over FluidParams::sink_fade_substeps), the source's emission, and the end of a
// world step's removal of particles that fell off every body. Also the checks of the
// sinks' and sources' fields (Step).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "fluid/detail/baked_sdf.h"
#include "fluid/detail/solver.h"

namespace ctcr::fluid::detail {

void Solver::SinkDraw() {
  for (const Sink& sk : in_.sinks) {
    if (!sk.enabled || sk.flow_cap_m3_per_s <= 0.0) continue;
    const double reach = sk.draw_reach_m();
    const double vmouth = sk.flow_cap_m3_per_s / (std::numbers::pi * sk.mouth_radius_m * sk.mouth_radius_m);
    For([&](int64_t i0, int64_t i1, int64_t) {
      for (int64_t i = i0; i < i1; ++i) {
        const Eigen::Vector3d r = Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - sk.position_W;
        const double d = r.norm();
        if (d >= reach || d <= 0.0) continue;
        const double speed = std::min(sk.flow_cap_m3_per_s / (4 * std::numbers::pi * d * d), vmouth);
        const Eigen::Vector3d dir = -r / d;
        const double vin = s_.vx[i] * dir.x() + s_.vy[i] * dir.y() + s_.vz[i] * dir.z();
        if (vin >= speed) continue;
        s_.vx[i] += (speed - vin) * dir.x();
        s_.vy[i] += (speed - vin) * dir.y();
        s_.vz[i] += (speed - vin) * dir.z();
      }
    });
  }
}

int64_t Solver::SinkRemove(double dt) {
  const int64_t n = N();
  const int fade = p_.sink_fade_substeps;
  std::vector<char> remove(n, 0);
  int64_t total = 0;
  // Leaving particles fade on; one at (nearly) zero mass is removed. The fraction
  // falls by repeated subtraction, so "zero" is below half a step.
  std::vector<double>& frac = s_.mass_fraction;
  int64_t leaving = 0;  // after this sub-step
  for (int64_t i = 0; i < int64_t(frac.size()); ++i) {
    if (!Leaving(i)) continue;
    frac[i] -= 1.0 / fade;
    if (frac[i] < 0.5 / fade) {
      remove[i] = 1;
      ++total;
    } else {
      ++leaving;
    }
  }
  s_.sink_budget.resize(in_.sinks.size(), 0.0);
  for (size_t k = 0; k < in_.sinks.size(); ++k) {
    const Sink& sk = in_.sinks[k];
    if (!sk.enabled) continue;
    std::vector<std::pair<double, int64_t>> cand;
    const double r2 = sk.capture_radius_m * sk.capture_radius_m;
    for (int64_t i = 0; i < n; ++i) {
      if (remove[i] || Leaving(i)) continue;  // captured already
      const double d2 = (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - sk.position_W).squaredNorm();
      if (d2 < r2) cand.push_back({d2, i});
    }
    if (cand.empty()) continue;  // in air: no removal, no budget
    double& budget = s_.sink_budget[k];
    budget += sk.flow_cap_m3_per_s * dt / m_.particle_volume_m3();
    const int64_t take = std::min<int64_t>(static_cast<int64_t>(std::floor(budget)), cand.size());
    std::sort(cand.begin(), cand.end());
    if (fade > 1 && take > 0 && frac.empty()) frac.assign(n, 1.0);
    for (int64_t c = 0; c < take; ++c) {
      const int64_t i = cand[c].second;
      if (fade > 1) {
        frac[i] = 1.0 - 1.0 / fade;  // leaves over this and the next fade - 1 sub-steps
        s_.pressure_pa[i] = 0.0;     // and holds none meanwhile (PressureSolve)
        ++leaving;
      } else {
        remove[i] = 1;
        ++total;
      }
    }
    budget -= double(take);
    budget = std::min(budget, 1.0);  // a starved mouth does not bank flow for later bursts
  }
  if (total == 0) return 0;
  // Every per-particle column, the carried wall bound too when it is known.
  std::vector<std::vector<double>*> cols = {&s_.x, &s_.y, &s_.z, &s_.vx, &s_.vy, &s_.vz,
                                            &s_.pressure_pa};
  if (!frac.empty()) cols.push_back(&frac);
  if (int64_t(s_.density_kg_per_m3.size()) == n) cols.push_back(&s_.density_kg_per_m3);
  if (int64_t(w_->body_lb.size()) == n) cols.push_back(&w_->body_lb);
  KeepUnflagged(cols, remove);
  // None leaving: back to whole particles everywhere (multiplying by 1 changes nothing).
  if (leaving == 0) frac.clear();
  s_.removed_count += total;
  return total;
}

int64_t Solver::Emit(double dt) {
  int64_t total = 0;
  const double sp = p_.particle_spacing_m;
  s_.source_budget.resize(in_.sources.size(), 0.0);
  s_.source_emitted.resize(in_.sources.size(), 0);
  for (size_t k = 0; k < in_.sources.size(); ++k) {
    const Source& src = in_.sources[k];
    if (!src.enabled || src.rate_m3_per_s <= 0.0) continue;
    const Eigen::Vector3d d = src.direction_W.normalized();
    const Eigen::Vector3d u = d.unitOrthogonal(), v = d.cross(u);
    std::vector<Eigen::Vector3d> pts;
    const int nr = static_cast<int>(src.radius_m / sp);
    for (int a = -nr; a <= nr; ++a)
      for (int b = -nr; b <= nr; ++b)
        if ((a * a + b * b) * sp * sp <= src.radius_m * src.radius_m + 1e-18)
          pts.push_back(src.position_W + sp * (a * u + b * v));
    double& budget = s_.source_budget[k];
    budget = std::min(budget + src.rate_m3_per_s * dt / m_.particle_volume_m3(), double(pts.size()));
    for (size_t t = 0; t < pts.size() && budget >= 1.0; ++t) {
      const Eigen::Vector3d& p = pts[(s_.source_emitted[k] + t) % pts.size()];
      bool free = true;
      const double lim2 = 0.81 * sp * sp;
      for (int64_t i = 0; i < N() && free; ++i)
        free = (Eigen::Vector3d(s_.x[i], s_.y[i], s_.z[i]) - p).squaredNorm() >= lim2;
      if (!free) continue;
      AppendParticle(s_, p, src.speed_m_per_s * d);
      budget -= 1.0;
      ++s_.source_emitted[k];
      ++total;
    }
  }
  s_.emitted_count += total;
  if (total > 0) w_->body_lb.clear();  // new particles: no bound yet
  return total;
}

// A particle past the lowest corner of every body's box along gravity, by spill_depth_m,
// has fallen off the phantom: nothing below could stop it or bring it back, and its free
// fall would set every later sub-step by CFL until it reads as a blow-up.
int64_t Solver::Spill() {
  const double g = g_.norm();
  const int nb = m_.body_count();
  if (nb == 0 || g == 0.0) return 0;
  const Eigen::Vector3d down = g_ / g;
  double floor_depth = -std::numeric_limits<double>::infinity();  // along `down`, m
  for (int b = 0; b < nb; ++b) {
    const Eigen::Isometry3d X = in_.bodies.empty() ? Eigen::Isometry3d::Identity() : in_.bodies[b].X_W_body;
    const BakedSdf& sdf = *m_.bodies_[b];
    double deepest = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner_B((c & 1) ? sdf.hi.x() : sdf.lo.x(), (c & 2) ? sdf.hi.y() : sdf.lo.y(),
                                     (c & 4) ? sdf.hi.z() : sdf.lo.z());
      deepest = std::max(deepest, down.dot(X * corner_B));
    }
    floor_depth = std::max(floor_depth, deepest);
  }
  const double limit = floor_depth + p_.spill_depth_m;
  std::vector<char> remove;
  int64_t count = 0;
  for (int64_t i = 0; i < N(); ++i) {
    if (down.x() * s_.x[i] + down.y() * s_.y[i] + down.z() * s_.z[i] <= limit) continue;
    if (remove.empty()) remove.assign(N(), 0);
    remove[i] = 1;
    ++count;
  }
  if (count == 0) return 0;
  ExchangeParticles(s_, remove, {});
  s_.spilled_count += count;
  return count;
}

// Throws std::invalid_argument naming the first enabled sink's or source's field outside
// its range (fluid.h, Step). Disabled ones are not read, so not checked.
void CheckSinksAndSources(const StepInputs& in) {
  char msg[300];
  const auto fail = [&](const char* what, size_t k, const char* field, const char* value,
                        const char* range) {
    std::snprintf(msg, sizeof msg, "StepInputs.%s[%zu].%s = %s must be %s", what, k, field,
                  value, range);
    throw std::invalid_argument(msg);
  };
  const auto vec = [](const Eigen::Vector3d& v) {
    char b[100];
    std::snprintf(b, sizeof b, "(%g, %g, %g)", v.x(), v.y(), v.z());
    return std::string(b);
  };
  const auto num = [](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto direction = [](const Eigen::Vector3d& v) { return v.allFinite() && !v.isZero(0.0); };
  for (size_t k = 0; k < in.sinks.size(); ++k) {
    const Sink& sk = in.sinks[k];
    if (!sk.enabled) continue;
    if (!sk.position_W.allFinite())
      fail("sinks", k, "position_W", vec(sk.position_W).c_str(), "finite (m)");
    if (!direction(sk.axis_W))
      fail("sinks", k, "axis_W", vec(sk.axis_W).c_str(), "finite and non-zero");
    if (!positive(sk.mouth_radius_m))
      fail("sinks", k, "mouth_radius_m", num(sk.mouth_radius_m).c_str(), "finite and > 0 (m)");
    if (!positive(sk.capture_radius_m))
      fail("sinks", k, "capture_radius_m", num(sk.capture_radius_m).c_str(), "finite and > 0 (m)");
    if (!non_negative(sk.flow_cap_m3_per_s))
      fail("sinks", k, "flow_cap_m3_per_s", num(sk.flow_cap_m3_per_s).c_str(),
           "finite and >= 0 (m^3/s)");
  }
  for (size_t k = 0; k < in.sources.size(); ++k) {
    const Source& src = in.sources[k];
    if (!src.enabled) continue;
    if (!src.position_W.allFinite())
      fail("sources", k, "position_W", vec(src.position_W).c_str(), "finite (m)");
    if (!direction(src.direction_W))
      fail("sources", k, "direction_W", vec(src.direction_W).c_str(), "finite and non-zero");
    if (!positive(src.radius_m))
      fail("sources", k, "radius_m", num(src.radius_m).c_str(), "finite and > 0 (m)");
    if (!non_negative(src.rate_m3_per_s))
      fail("sources", k, "rate_m3_per_s", num(src.rate_m3_per_s).c_str(), "finite and >= 0 (m^3/s)");
    if (!non_negative(src.speed_m_per_s))
      fail("sources", k, "speed_m_per_s", num(src.speed_m_per_s).c_str(), "finite and >= 0 (m/s)");
  }
}

}  // namespace ctcr::fluid::detail
