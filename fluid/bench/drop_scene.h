#pragma once
// A free drop without gravity or walls, and its
// l = 2 oscillation read against Rayleigh (1879) and Lamb (1932). Shared by drop_probe and
// the surface tension test (tests/fluid/test_surface_tension.cpp).
//   Rayleigh: w0^2 = l (l - 1) (l + 2) sigma / (rho R^3) = 8 sigma / (rho R^3) for l = 2.
//   Lamb:     the amplitude decays at (l - 1) (2 l + 1) nu / R^2 = 5 nu / R^2.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <memory>
#include <vector>

#include "fluid/bench/damped_cosine_fit.h"
#include "fluid/fluid.h"
#include "fluid/shapes.h"

namespace ctcr::fluid::bench {

struct DropScene {
  std::unique_ptr<FluidModel> model;
  FluidState state;
};

/// Lattice points within radius_m of the origin (cell centres of a lattice of spacing_m).
inline std::vector<Eigen::Vector3d> LatticeBall(double radius_m, double spacing_m) {
  std::vector<Eigen::Vector3d> p;
  const int k = int(std::ceil(radius_m / spacing_m)) + 1;
  for (int a = -k; a <= k; ++a)
    for (int b = -k; b <= k; ++b)
      for (int e = -k; e <= k; ++e) {
        const Eigen::Vector3d q = spacing_m * Eigen::Vector3d(a + 0.5, b + 0.5, e + 0.5);
        if (q.norm() <= radius_m) p.push_back(q);
      }
  return p;
}

/// The drop scenes' world step: dt_s without gravity, so a drop keeps its own shape.
inline StepInputs DropStepInputs(double dt_s = 1e-3) {
  StepInputs in;
  in.dt_s = dt_s;
  in.gravity_scale = 0.0;
  return in;
}

/// A sphere of radius_m cut from the lattice about the origin; no walls at all.
inline DropScene MakeDropScene(const FluidParams& p, double radius_m) {
  DropScene d;
  d.model = std::make_unique<FluidModel>(p);
  d.state = MakeState(*d.model, LatticeBall(radius_m, p.particle_spacing_m));
  return d;
}

/// A sphere of radius_m cut from the lattice, resting on the floor z = 0 of a closed box
/// whose other walls are out of its reach; its lowest layer at s / 2.
inline DropScene MakeSessileScene(const FluidParams& p, double radius_m) {
  const double s = p.particle_spacing_m, L = 6.0 * radius_m + 8.0 * p.support_radius();
  const BoxCavitySdf box{Eigen::Vector3d(-L / 2, -L / 2, 0.0), Eigen::Vector3d(L / 2, L / 2, L), false};
  const double margin = 2.0 * p.support_radius();
  const RigidBoundaryDesc wall{"box", box, Eigen::Vector3d(-L / 2 - margin, -L / 2 - margin, -margin),
                               Eigen::Vector3d(L / 2 + margin, L / 2 + margin, L + margin), 0.0};
  DropScene d;
  d.model = std::make_unique<FluidModel>(p, std::vector<RigidBoundaryDesc>{wall});
  std::vector<Eigen::Vector3d> p_W = LatticeBall(radius_m, s);
  double zmin = 1e9;
  for (const auto& q : p_W) zmin = std::min(zmin, q.z());
  for (auto& q : p_W) q.z() += 0.5 * s - zmin;
  d.state = MakeState(*d.model, p_W);
  return d;
}

/// Contact angle (rad) of a spherical cap on the floor z = 0 from its volume V and
/// height H: V = pi H^3 (2 + c) / (3 (1 - c)) with c = cos(theta).
inline double CapContactAngle(double volume_m3, double height_m) {
  const double k = 3.0 * volume_m3 / (std::numbers::pi * height_m * height_m * height_m);
  return std::acos(std::clamp((k - 2.0) / (k + 1.0), -1.0, 1.0));
}

inline Eigen::Vector3d CentreOfMass(const FluidState& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < s.size(); ++i) c += s.position(i);
  return c / double(s.size());
}

/// The radius of the solid sphere with the particles' mean square distance from their
/// centre of mass (<r^2> = 3 R^2 / 5).
inline double RmsRadius(const FluidState& s) {
  const Eigen::Vector3d c = CentreOfMass(s);
  double r2 = 0.0;
  for (int64_t i = 0; i < s.size(); ++i) r2 += (s.position(i) - c).squaredNorm();
  return std::sqrt(5.0 / 3.0 * r2 / double(s.size()));
}

/// A drop on the floor z = 0 read as a spherical cap, its contact angle two ways: from
/// the height and the volume, and from the height and the wetted base radius. A cap
/// (uniform curvature, Laplace) makes them agree.
struct Cap {
  double height_m = 0.0;       // the highest particle within a spacing of the axis, + s / 2
  double base_radius_m = 0.0;  // the farthest particle of the first layer from the axis, + s / 2
  double theta_volume_rad = 0.0, theta_base_rad = 0.0;
};

inline Cap MeasureCap(const FluidState& s, double spacing_m) {
  const Eigen::Vector3d c = CentreOfMass(s);
  double top = 0.0, base = 0.0;
  for (int64_t i = 0; i < s.size(); ++i) {
    const double rxy = std::hypot(s.x[i] - c.x(), s.y[i] - c.y());
    if (rxy < spacing_m) top = std::max(top, s.z[i]);
    if (s.z[i] < spacing_m) base = std::max(base, rxy);
  }
  Cap cap;
  cap.height_m = top + 0.5 * spacing_m;
  cap.base_radius_m = base + 0.5 * spacing_m;
  cap.theta_volume_rad = CapContactAngle(double(s.size()) * spacing_m * spacing_m * spacing_m, cap.height_m);
  cap.theta_base_rad = 2.0 * std::atan(cap.height_m / cap.base_radius_m);
  return cap;
}

/// Mean of 2 z^2 - x^2 - y^2 about the centre of mass (m^2): the l = 2 mode's amplitude.
inline double Quadrupole(const FluidState& s) {
  const Eigen::Vector3d cm = CentreOfMass(s);
  double q = 0.0;
  for (int64_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d d = s.position(i) - cm;
    q += 2.0 * d.z() * d.z() - d.x() * d.x() - d.y() * d.y();
  }
  return q / double(s.size());
}

inline void ZeroVelocities(FluidState& s) {
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.vz.begin(), s.vz.end(), 0.0);
}

/// Lets the cut lattice round itself under surface tension, damped by zeroing the
/// velocities every 5 steps, and ends at rest.
inline void SettleDrop(const FluidModel& m, FluidState& s, const StepInputs& in, int steps) {
  for (int t = 0; t < steps; ++t) {
    Step(m, s, in);
    if (t % 5 == 4) ZeroVelocities(s);
  }
  ZeroVelocities(s);
}

/// Starts the l = 2 mode with the divergence-free velocity a (-x, -y, 2 z) about the centre.
inline void StartQuadrupoleMode(FluidState& s, double strain_rate_per_s) {
  const Eigen::Vector3d c = CentreOfMass(s);
  for (int64_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d r = s.position(i) - c;
    s.vx[i] = -strain_rate_per_s * r.x();
    s.vy[i] = -strain_rate_per_s * r.y();
    s.vz[i] = 2.0 * strain_rate_per_s * r.z();
  }
}

struct Oscillation {
  DampedCosine fit;           // of the quadrupole moment, t = 0 at the start of the mode
  double rayleigh_omega = 0;  // rad/s, for the sigma set
  double lamb_lambda = 0;     // 1/s, for the viscosity set
  std::vector<double> t_s, quadrupole_m2;
  /// sigma that Rayleigh's law gives for the fitted natural frequency.
  double effective_sigma(const FluidParams& p, double radius_m) const {
    const double w = fit.natural_omega();
    return w * w * p.rest_density_kg_per_m3 * radius_m * radius_m * radius_m / 8.0;
  }
};

/// Settles a drop (settle_steps world steps of dt_s), starts its l = 2 mode, records the
/// quadrupole each world step for `seconds` and fits it. The mode starts with the
/// strain rate that swings the quadrupole to relative_amplitude times the mean square
/// radius, were the drop to ring at Rayleigh's frequency: q' = 4 a <r^2> = w q_max.
/// Gravity off. A failed step ends the record early (`t_s` says how many samples).
inline Oscillation MeasureQuadrupoleOscillation(const FluidParams& p, double radius_m,
                                                double relative_amplitude, double seconds,
                                                double dt_s = 1e-3, int settle_steps = 100) {
  DropScene d = MakeDropScene(p, radius_m);
  const StepInputs in = DropStepInputs(dt_s);
  SettleDrop(*d.model, d.state, in, settle_steps);
  Oscillation o;
  const double rho = p.rest_density_kg_per_m3, R = radius_m;
  o.rayleigh_omega = std::sqrt(8.0 * p.surface_tension_n_per_m / (rho * R * R * R));
  o.lamb_lambda = 5.0 * p.kinematic_viscosity() / (R * R);
  StartQuadrupoleMode(d.state, relative_amplitude * o.rayleigh_omega / 4.0);
  const int steps = int(std::lround(seconds / dt_s));
  for (int t = 0; t < steps; ++t) {
    if (Step(*d.model, d.state, in).status != FluidStatus::kOk) break;
    o.t_s.push_back((t + 1) * dt_s);
    o.quadrupole_m2.push_back(Quadrupole(d.state));
  }
  o.fit = FitDampedCosine(o.t_s, o.quadrupole_m2, 0.25 * o.rayleigh_omega, 4.0 * o.rayleigh_omega,
                          o.rayleigh_omega);
  return o;
}

}  // namespace ctcr::fluid::bench
