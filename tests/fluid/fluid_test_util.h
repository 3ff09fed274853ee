#pragma once
// Shared scene builders and measurements for the fluid physics tests.

#include <memory>
#include <vector>

#include "fluid/fluid.h"
#include "fluid/seeding.h"
#include "fluid/shapes.h"

namespace ctcr::fluid::testing {

struct BoxScene {
  std::unique_ptr<FluidModel> model;
  FluidState state;
  BoxCavitySdf box;
};

/// Box cavity [0, size] (open top unless closed), liquid block [0, fill] seeded on the lattice.
inline BoxScene MakeBoxScene(const FluidParams& p, const Eigen::Vector3d& size,
                             const Eigen::Vector3d& fill, bool open_top = true) {
  BoxScene s;
  s.box = BoxCavitySdf{Eigen::Vector3d::Zero(), size, open_top};
  const double m = 2.0 * p.support_radius();  // solid margin baked around the cavity
  RigidBoundaryDesc d{"box", s.box, Eigen::Vector3d::Constant(-m), size + Eigen::Vector3d::Constant(m), 0.0};
  s.model = std::make_unique<FluidModel>(p, std::vector<RigidBoundaryDesc>{d});
  SeedRequest r{s.box, Eigen::Vector3d::Zero(), fill};
  r.spacing_m = p.particle_spacing_m;
  s.state = MakeState(*s.model, SeedLattice(r).positions_W);
  return s;
}

inline double KineticEnergy(const FluidModel& m, const FluidState& s) {
  double e = 0.0;
  for (int64_t i = 0; i < s.size(); ++i) e += 0.5 * m.particle_mass_kg() * s.velocity(i).squaredNorm();
  return e;
}

inline double PotentialEnergy(const FluidModel& m, const FluidState& s) {
  const auto& g = m.params().gravity_m_per_s2;
  double e = 0.0;
  for (int64_t i = 0; i < s.size(); ++i)
    e -= m.particle_mass_kg() * (g[0] * s.x[i] + g[1] * s.y[i] + g[2] * s.z[i]);
  return e;
}

}  // namespace ctcr::fluid::testing
