#pragma once
// The world a trial runs in (DESIGN.md steps 2-3): the phantom as a Bullet
// body, the fluid filled into its cavities, the robot plant and its
// actuators, the tube body as a moving boundary and a collision geometry, the
// suction sink at the inner tube's tip, FCL contact logging, and the camera.
// Fixed step, deterministic: the same config and scenario give bit-identical
// worlds.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/collision.h"
#include "engine/render/paper_camera.h"
#include "engine/render/render_types.h"
#include "engine/tube_body.h"
#include "engine/tube_contact.h"
#include "engine/world_config.h"
#include "fluid/fluid.h"
#include "fluid/wall_film.h"
#include "robot/kinematics.h"
#include "scenes/scenario.h"

namespace ctcr::engine {

class PhantomBody;

/// What one step did.
struct WorldStepInfo {
  fluid::StepResult fluid;
  fluid::FilmStepResult film;  ///< empty with the film off
  /// Contacts of this step; its clearance is not computed (World::ClearanceM).
  CollisionResult collision;
  /// The contact forces that shaped the tube this step (none with contact off).
  std::vector<TubeContact> contacts;
  int contact_iterations = 0;  ///< outer iterations of the contact solve
  /// The actuators could not go where they were driven this step (the tube
  /// pushed back past the stages' force limit, or no contact solution there).
  bool actuators_stalled = false;
  bool fk_converged = true;    ///< the (loaded) statics converged; else the tube kept its last shape
};

/// Liquid accounting in particles, and with the wall film on in parcels (M =
/// parcels_per_particle to a particle): M initial + film seeded == M present + film +
/// M removed + M spilled + film removed, always. With the film off every film count is 0 and M is 1.
struct LiquidAccount {
  std::int64_t initial_particles = 0;     ///< the fill and what a bleeding point added
  std::int64_t present_particles = 0;
  std::int64_t removed_particles = 0;
  std::int64_t spilled_particles = 0;     ///< splashed out of the phantom and fell off it
  std::int64_t film_seeded_parcels = 0;   ///< the film the walls started with
  std::int64_t film_parcels = 0;          ///< on the walls and waiting to rejoin the pool
  std::int64_t film_removed_parcels = 0;  ///< drawn by the sink
  std::int64_t parcels_per_particle = 1;
  double particle_volume_m3 = 0.0;
  std::int64_t initial_parcels() const { return parcels_per_particle * initial_particles + film_seeded_parcels; }
  /// All the liquid there was, the initial film included.
  double initial_mL() const { return double(initial_parcels()) * particle_volume_m3 / parcels_per_particle * 1e6; }
  double spilled_mL() const { return double(spilled_particles) * particle_volume_m3 * 1e6; }
  double film_mL() const { return double(film_parcels) * particle_volume_m3 / parcels_per_particle * 1e6; }
  double removed_fraction() const {
    const std::int64_t entered = initial_parcels();
    return entered ? double(parcels_per_particle * removed_particles + film_removed_parcels) / double(entered) : 0.0;
  }
};

class World {
 public:
  /// @throws std::invalid_argument on a bad config or placement index.
  World(const WorldConfig& config, const scenes::ScenarioSpec& scenario, int placement);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// New joint targets (projected onto the plant's limits); the actuators
  /// approach them at bounded speed.
  void SetJointTargets(const robot::Joints& q_target);
  /// One fixed step of config.dt_s.
  const WorldStepInfo& Step();

  double time_s() const { return t_s_; }
  double dt_s() const { return config_.dt_s; }
  /// Sum of the contact forces the phantom exerts on the tube this step, N (world).
  Eigen::Vector3d contact_force_W() const { return TotalForceW(info_.contacts); }
  /// Joint readings (the actuators' positions).
  const robot::Joints& joints() const { return q_; }
  const robot::Joints& joint_targets() const { return q_target_; }
  /// True when every joint is within tol of its target.
  bool AtTarget(double tol = 1e-9) const;

  const WorldConfig& config() const { return config_; }
  const scenes::ScenarioSpec& scenario() const { return scenario_; }
  /// The controller's model: nominal tube set, never the plant's.
  const robot::CtcrModel& nominal_model() const;
  /// Nominal base pose (what calibration says) and the plant's true one.
  const Eigen::Isometry3d& X_W_B_nominal() const { return X_W_Bn_; }
  const Eigen::Isometry3d& X_W_B_plant() const { return X_W_B_; }
  Eigen::Isometry3d X_W_phantom() const;
  /// The phantom as a rigid body: mass, velocity, mount reaction (phantom_body.h).
  const PhantomBody& phantom_body() const;
  /// The virtual load cell under the phantom's mount, N: the vertical (world +z) force the
  /// clamp or table exerts on the phantom, averaged over the last step; it weighs phantom
  /// plus liquid (positive). The fluid's wall loads reach it one step late (Step).
  double load_cell_N() const;
  const render::CameraModel& camera() const { return camera_; }
  /// Camera pose in the nominal base frame: the controller's calibration.
  Eigen::Isometry3d X_B_camera() const { return X_W_Bn_.inverse() * camera_.X_W_camera; }

  /// Tip of the inner tube in the world (plant), m.
  Eigen::Vector3d p_W_tip() const;
  const TubeBodyState& tube_body() const { return body_; }
  const WorldStepInfo& last_step() const { return info_; }
  /// Tube-phantom clearance now, m: the least distance when apart, minus the
  /// deepest penetration when touching. An FCL distance query (milliseconds).
  double ClearanceM() const;
  LiquidAccount liquid() const;
  double flow_cap_m3_per_s() const { return flow_cap_m3_per_s_; }
  const fluid::FluidState& fluid_state() const;
  const fluid::FluidModel& fluid_model() const;
  /// The wall film; parcels() is 0 with it off.
  const fluid::WallFilmState& film_state() const;
  const ContactEventLog& contact_log() const { return contacts_; }
  /// Closes open contact events (end of trial).
  void FinishContacts() { contacts_.Finish(); }
  std::int64_t fk_failures() const { return fk_failures_; }
  /// Steps in which the actuators stalled (WorldStepInfo::actuators_stalled).
  std::int64_t actuator_stalls() const { return actuator_stalls_; }

  /// The current state as the renderer draws it.
  render::RenderScene MakeRenderScene() const;

 private:
  /// The tube's shape at the actuators' new joints against the phantom; where
  /// it cannot go, the stages stall (translations back to q_prev, then all).
  void UpdateBody(const robot::Joints& q_prev);
  bool Accepts(const TubeContactResult& r) const;
  void RestSeededLiquidOnThePhantom(const std::vector<Eigen::Vector3d>& p_W,
                                    const Eigen::Isometry3d& X_W_P0);

  WorldConfig config_;
  scenes::ScenarioSpec scenario_;
  struct Parts;
  std::unique_ptr<Parts> parts_;
  Eigen::Isometry3d X_W_Bn_, X_W_B_;
  render::CameraModel camera_;
  robot::Joints q_, q_target_;
  robot::Joints max_speed_;
  TubeContactState contact_state_;
  TubeBodyState body_, prev_body_;
  ContactEventLog contacts_;
  WorldStepInfo info_;
  double flow_cap_m3_per_s_ = 0.0;
  /// The bleeding point in SI (config.bleeding converted once): its mouth and direction
  /// in the phantom frame, which Step poses in the world.
  fluid::Source bleeding_;
  Eigen::Vector3d p_P_bleeding_ = Eigen::Vector3d::Zero(), d_P_bleeding_ = Eigen::Vector3d::UnitZ();
  /// The fluid's wall load on the phantom that the next step applies (Step: one step late).
  fluid::BodyLoad phantom_load_;
  double t_s_ = 0.0;
  std::int64_t fk_failures_ = 0;
  std::int64_t actuator_stalls_ = 0;
  /// The last attempt on which every stage held: the joints tried, those held, the phantom's pose.
  struct Held {
    bool valid = false;
    robot::Joints q_try, q_prev;
    Eigen::Isometry3d X_W_P;
  } held_;
};

}  // namespace ctcr::engine
