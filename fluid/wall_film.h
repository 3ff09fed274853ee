#pragma once
// A liquid film thinner than the particle lattice, on the wall of one rigid body.
//
// The particles cannot hold a layer thinner than a spacing (0.5 mm): one layer of blood
// drains down a wall at rho g s^2 / (3 mu) = 0.25 m/s, where a real film of 50 um
// drains at 2.5 mm/s and clings for minutes. The film holds that liquid as parcels of
// fixed volume on the body's surface (body frame, so it rides with the phantom). Each
// parcel moves at the film's mean lubrication (Nusselt) speed u = g_t h^2 / (3 nu), the
// thickness h being the parcels' areal density (a 2D Wendland kernel), so the film obeys
// h_t + div(h u) = 0: it drains as Jeffreys' film on a wall, h = sqrt(nu x / (g t)).
//
// Exchange with the particles, once per world step (StepFilm):
// - a particle on the wall with few neighbours (a stranded droplet; not one beside a
//   capsule, whose body takes its neighbours' place) spreads into parcels_per_particle
//   parcels around its foot point;
// - a parcel that reaches the pool (a particle within one spacing) leaves the film, and
//   each parcels_per_particle of them give back one particle at the pool's edge;
// - where the film grows thicker than max_thickness_m (a puddle), parcels_per_particle
//   parcels turn into a particle on the spot;
// - a sink whose capture zone touches the film draws parcels, within its flow cap less
//   what it took as particles in the step.
// Accounting is exact in parcels (FilmAccount): a particle is parcels_per_particle parcels.
// Its per-parcel and per-particle loops run on the fluid's workers in fixed chunks (each
// writes its own entries), the rest in a fixed order: bit-identical for any thread count.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fluid/fluid.h"
#include "fluid/wall_film_params.h"

namespace ctcr::fluid {

/// Fixed data: the body the film lies on and its parameters.
class WallFilmModel {
 public:
  /// @throws std::invalid_argument on a body index out of range or a bad parameter.
  WallFilmModel(const FluidModel& fluid, int body, const WallFilmParams& params);
  const WallFilmParams& params() const { return params_; }
  int body() const { return body_; }
  double parcel_volume_m3() const { return parcel_volume_m3_; }
  double kinematic_viscosity() const { return nu_; }

 private:
  WallFilmParams params_;
  int body_ = 0;
  double parcel_volume_m3_ = 0.0;
  double nu_ = 0.0;  // m^2/s
};

/// Changing data.
struct WallFilmState {
  std::vector<Eigen::Vector3d> p_B;   // m, parcels on the body's surface, body frame
  std::vector<double> thickness_m;    // m, film thickness at each parcel (last estimate)
  int64_t seeded_parcels = 0;         // parcels SeedFilm made
  int64_t absorbed_particles = 0;     // particles the film took in
  int64_t returned_particles = 0;     // particles it gave back to the pool
  int64_t removed_parcels = 0;        // parcels sinks drew
  int64_t pending_parcels = 0;        // parcels in the pool, not yet a whole particle
  Eigen::Vector3d p_B_pending = Eigen::Vector3d::Zero();  // m, where the last one joined
  int64_t parcels() const { return static_cast<int64_t>(p_B.size()); }
};

/// The film's volume now, m^3: its parcels and those waiting to rejoin the pool.
double FilmVolumeM3(const WallFilmModel& film, const WallFilmState& state);

/// Parcels of a uniform film of thickness_m on the body's surface where region(p_B) holds,
/// from the nodes of a cubic lattice inside the body-frame box [lo_B, hi_B] that lie within
/// half a node step of the surface, each projected onto it (so along the surface's normal
/// a parcel may lie up to half a step outside the box). @throws std::invalid_argument on
/// thickness <= 0.
void SeedFilm(const WallFilmModel& film, const FluidModel& fluid, WallFilmState& state,
              double thickness_m, const Eigen::Vector3d& lo_B, const Eigen::Vector3d& hi_B,
              const std::function<bool(const Eigen::Vector3d& p_B)>& region = {});

struct FilmStepInputs {
  double dt_s = 0.004;                // s, the world step just taken by the fluid
  BoundaryPose pose;                  // the body at the end of the step
  std::vector<Capsule> capsules;      // the fluid step's moving capsules (no particle returns inside)
  std::vector<Sink> sinks;            // the fluid step's sinks
  int64_t sink_particles_this_step = 0;  // particles they removed in it (StepResult)
  double gravity_scale = 1.0;
};

struct FilmStepResult {
  int64_t parcels = 0;
  int64_t absorbed_particles = 0;     // this step
  int64_t returned_particles = 0;     // this step
  int64_t removed_parcels = 0;        // this step
  int substeps = 0;
  double max_thickness_m = 0.0;
  double max_speed_m_per_s = 0.0;
};

/// Advances the film by inputs.dt_s and exchanges liquid with the particles (removes
/// stranded ones from `liquid`, appends returned ones at rest). Call after fluid::Step.
FilmStepResult StepFilm(const WallFilmModel& film, const FluidModel& fluid, WallFilmState& state,
                        FluidState& liquid, const FilmStepInputs& inputs);

/// The liquid account in parcels (exact integers): what entered equals what is held.
struct FilmAccount {
  int64_t entered = 0;  // M (initial + emitted particles) + seeded parcels
  int64_t held = 0;     // M (present + sink-removed particles) + parcels + pending + removed parcels
  int64_t removed = 0;  // M sink-removed particles + removed parcels
};
FilmAccount Account(const WallFilmModel& film, const WallFilmState& state, const FluidState& liquid);

}  // namespace ctcr::fluid
