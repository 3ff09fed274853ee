#include "engine/world.h"

#include <algorithm>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/actuators.h"
#include "engine/phantom_body.h"
#include "engine/plant.h"
#include "engine/suction.h"
#include "fluid/seeding.h"
#include "robot/joint_limits.h"
#include "scenes/fill.h"

namespace ctcr::engine {

namespace {
constexpr double kMm = 1e-3;
// Mesh cell for FCL, Bullet and the renderer: 0.5 mm resolves the 10 mm
// cavities' curvature to well under the tube radii (0.6-1.5 mm).
constexpr double kMeshCellM = 0.5e-3;
// The fluid's baked SDF box reaches this far beyond the cube so liquid at
// the rim still sees the wall.
constexpr double kSdfMarginM = 3e-3;
// An initial film starts this far below the phantom's top face: the face is no cavity wall.
constexpr double kFilmBelowTopFaceM = 0.5e-3;

double SpacingFor(const WorldConfig& c, const scenes::ScenarioSpec& s) {
  if (c.resolution == "spacing") return c.particle_spacing_mm * kMm;
  if (c.resolution == "default") return s.default_spacing_mm * kMm;
  if (c.resolution == "paper") return s.paper_spacing_mm * kMm;
  return s.ParticleSpacing();
}

std::shared_ptr<const render::TriMesh> ToRenderMesh(const scenes::TriangleMesh& m) {
  auto out = std::make_shared<render::TriMesh>();
  out->vertices_M.reserve(m.vertices.size());
  for (const auto& v : m.vertices) out->vertices_M.push_back(v.cast<float>());
  out->triangles.reserve(m.triangles.size());
  for (const auto& t : m.triangles)
    out->triangles.push_back({std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
  return out;
}
}  // namespace

struct World::Parts {
  robot::CtcrModel nominal;
  robot::CtcrModel plant;
  scenes::Phantom phantom;
  scenes::TriangleMesh mesh_P;
  std::shared_ptr<const render::TriMesh> render_mesh;
  std::unique_ptr<PhantomBody> bullet;
  std::unique_ptr<PhantomCollider> collider;
  std::unique_ptr<fluid::FluidModel> fluid_model;
  fluid::FluidState fluid_state;
  std::unique_ptr<fluid::WallFilmModel> film_model;  // null with the film off
  fluid::WallFilmState film_state;
};

World::World(const WorldConfig& config, const scenes::ScenarioSpec& scenario, int placement)
    : config_(config), scenario_(scenario), contacts_(config.dt_s) {
  if (placement < 0 || placement >= int(scenario.placements.size()))
    throw std::invalid_argument("World: placement " + std::to_string(placement) +
                                " is out of range [0, " +
                                std::to_string(int(scenario.placements.size()) - 1) +
                                "] for scenario '" + scenario.name + "'");
  const double spacing = SpacingFor(config, scenario);
  config_.fluid.particle_spacing_m = spacing;
  const BleedingConfig& bleed = config.bleeding;
  if (bleed.enabled) {
    // A plan checked this at load (the config layer runs Check()); a struct built in code
    // arrives here unchecked.
    if (const std::string err = bleed.Check(); !err.empty())
      throw std::invalid_argument("WorldConfig: bleeding: " + err);
    const Eigen::Vector3d d_P(bleed.direction.data());
    p_P_bleeding_ = Eigen::Vector3d(bleed.position_mm.data()) * kMm;
    d_P_bleeding_ = d_P.normalized();
    bleeding_.radius_m = bleed.radius_mm * kMm;
    bleeding_.speed_m_per_s = bleed.speed_mm_per_s * kMm;
    bleeding_.rate_m3_per_s = bleed.rate_mL_per_s * 1e-6;
  }

  parts_ = std::unique_ptr<Parts>(new Parts{
      robot::CtcrModel(config.tubes),
      robot::CtcrModel(PlantTubeSet(config.tubes, config.plant)),
      scenes::Phantom(scenario.phantom), {}, {}, {}, {}, {}, {}, {}, {}});
  Parts& p = *parts_;

  // Phantom: nominal pose at the world origin, shifted and turned by the placement.
  const Eigen::Isometry3d X_W_P0 = scenario.placements[placement].Pose();
  p.mesh_P = p.phantom.Mesh(kMeshCellM);
  p.render_mesh = ToRenderMesh(p.mesh_P);
  const auto& g = config.fluid.gravity_m_per_s2;
  p.bullet = std::make_unique<PhantomBody>(p.mesh_P, X_W_P0, config.phantom, config.phantom_motion,
                                           Eigen::Vector3d(g[0], g[1], g[2]), config.dt_s);
  const scenes::Phantom* sdf_owner = &p.phantom;
  p.collider = std::make_unique<PhantomCollider>(
      p.mesh_P, [sdf_owner](const Eigen::Vector3d& x) { return sdf_owner->SignedDistance(x); });
  p.collider->SetPose(p.bullet->X_W_P());

  // Fluid: the phantom's exact SDF baked once; liquid seeded in the cavity.
  const scenes::Phantom* phantom = &p.phantom;
  auto sdf = [phantom](const Eigen::Vector3d& x) { return phantom->SignedDistance(x); };
  const scenes::Aabb box = p.phantom.BodyAabb();
  fluid::RigidBoundaryDesc desc;
  desc.name = "phantom";
  desc.sdf_B = sdf;
  desc.aabb_min_B = box.lo - Eigen::Vector3d::Constant(kSdfMarginM);
  desc.aabb_max_B = box.hi + Eigen::Vector3d::Constant(kSdfMarginM);
  p.fluid_model = std::make_unique<fluid::FluidModel>(config_.fluid, std::vector{desc});

  const double level_P = scenes::FillLevelForVolume(p.phantom, scenario.LiquidVolume());
  const scenes::Aabb cav = p.phantom.CavityAabb();
  fluid::SeedRequest seed;
  seed.sdf_B = sdf;
  seed.aabb_min_B = cav.lo;
  seed.aabb_max_B = Eigen::Vector3d(cav.hi.x(), cav.hi.y(), std::min(cav.hi.z(), 0.0));
  seed.X_W_body = X_W_P0;
  seed.spacing_m = spacing;
  // Placements turn about the vertical only, so the level keeps its meaning.
  seed.fill_level_W_m = (X_W_P0 * Eigen::Vector3d(0, 0, level_P)).z() + 2.0 * spacing;
  seed.target_volume_m3 = scenario.LiquidVolume();
  if (bleed.enabled) {
    // Particles start at the mouth: it must lie in free space, a spacing off the walls.
    const double clear = p.phantom.SignedDistance(p_P_bleeding_);
    if (clear < spacing)
      throw std::invalid_argument(
          "WorldConfig: bleeding.position_mm lies " + std::to_string(clear / kMm) +
          " mm from the phantom's solid (negative: inside it); it needs at least one particle "
          "spacing (" + std::to_string(spacing / kMm) + " mm) of free space");
  }
  const fluid::SeedResult seeded = fluid::SeedLattice(seed);
  p.fluid_state = fluid::MakeState(*p.fluid_model, seeded.positions_W);
  RestSeededLiquidOnThePhantom(seeded.positions_W, X_W_P0);
  if (config.film.enabled) {
    p.film_model = std::make_unique<fluid::WallFilmModel>(*p.fluid_model, 0, config.film.params);
    if (config.film.initial_thickness_um > 0.0) {
      // On the cavity's walls above the pool and below the top face.
      double z_pool_W = -std::numeric_limits<double>::infinity();
      for (const auto& q : seeded.positions_W) z_pool_W = std::max(z_pool_W, q.z() + spacing);
      const auto above_pool = [&](const Eigen::Vector3d& q_P) {
        return q_P.z() < -kFilmBelowTopFaceM && (X_W_P0 * q_P).z() > z_pool_W;
      };
      fluid::SeedFilm(*p.film_model, *p.fluid_model, p.film_state, config.film.initial_thickness_um * 1e-6,
                      cav.lo - Eigen::Vector3d::Constant(kSdfMarginM), cav.hi + Eigen::Vector3d::Constant(kSdfMarginM),
                      above_pool);
    }
  }

  // Robot: nominal base from the mount; the plant's base carries the registration error.
  X_W_Bn_ = NominalBasePose(config.mount);
  X_W_B_ = PlantBasePose(X_W_Bn_, config.plant);
  q_ = p.plant.Home();
  q_target_ = q_;
  const double rot = config.actuators.rotation_speed_deg_per_s * std::numbers::pi / 180.0;
  const double trans = config.actuators.translation_speed_mm_per_s * kMm;
  max_speed_ << rot, rot, rot, trans, trans, trans;

  // Camera: looks at the nominal phantom centre, robot on the right of the image.
  const Eigen::Vector3d p_W_look(0.0, 0.0, -5.0 * kMm);
  camera_ = render::MakePaperCamera(config.camera, p_W_look, Eigen::Vector3d::UnitX());

  // Suction: Poiseuille flow through the inner tube's bore.
  const auto& inner = config.tubes.inner;
  const double length = config.suction.line_length_mm > 0 ? config.suction.line_length_mm * kMm
                                                          : inner.length_mm() * kMm;
  flow_cap_m3_per_s_ = config.suction.flow_cap_mL_per_s > 0
                           ? config.suction.flow_cap_mL_per_s * 1e-6
                           : PoiseuilleFlow(0.5 * inner.id_mm * kMm, config.suction.vacuum_kPa * 1e3,
                                            config_.fluid.dynamic_viscosity_pa_s, length);
  UpdateBody(q_);
  prev_body_ = body_;
}

World::~World() = default;

// The seeded pool was at rest in the phantom before the trial began: the mount is
// preloaded with its weight, the phantom starts asleep under it, and the first step
// hands it that weight (no fluid step before it to give one), so the pool's landing
// neither rings the phantom nor, by moving a boundary, keeps the pool from sleeping.
void World::RestSeededLiquidOnThePhantom(const std::vector<Eigen::Vector3d>& p_W,
                                         const Eigen::Isometry3d& X_W_P0) {
  if (p_W.empty()) return;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& q : p_W) centroid += q;
  centroid /= double(p_W.size());
  const auto& g = config_.fluid.gravity_m_per_s2;
  const double mass_kg = double(p_W.size()) * parts_->fluid_model->particle_mass_kg();
  const Eigen::Vector3d weight = mass_kg * Eigen::Vector3d(g[0], g[1], g[2]);
  phantom_load_ = {weight, (centroid - X_W_P0.translation()).cross(weight)};
  parts_->bullet->SetRestLoad(phantom_load_.force_W, phantom_load_.torque_W);
}

const robot::CtcrModel& World::nominal_model() const { return parts_->nominal; }
Eigen::Isometry3d World::X_W_phantom() const { return parts_->bullet->X_W_P(); }
const PhantomBody& World::phantom_body() const { return *parts_->bullet; }
double World::load_cell_N() const { return parts_->bullet->MountReaction_W().z(); }
const fluid::FluidState& World::fluid_state() const { return parts_->fluid_state; }
const fluid::FluidModel& World::fluid_model() const { return *parts_->fluid_model; }
const fluid::WallFilmState& World::film_state() const { return parts_->film_state; }

void World::SetJointTargets(const robot::Joints& q_target) {
  q_target_ = robot::ProjectToLimits(parts_->plant, q_target);
}

bool World::AtTarget(double tol) const { return (q_ - q_target_).cwiseAbs().maxCoeff() <= tol; }

bool World::Accepts(const TubeContactResult& r) const {
  return r.converged && -r.base_force_B.z() <= config_.actuators.translation_force_limit_N;
}

void World::UpdateBody(const robot::Joints& q_prev) {
  Parts& p = *parts_;
  // The same attempt from the same joints against the same phantom pose
  // fails as it did (a stage held against a snap can retry every step).
  const Eigen::Isometry3d& X_W_P = p.collider->pose();
  if (held_.valid && q_ == held_.q_try && q_prev == held_.q_prev && X_W_P.isApprox(held_.X_W_P, 0.0)) {
    info_.actuators_stalled = true;
    ++actuator_stalls_;
    q_ = q_prev;
    return;
  }
  held_.valid = false;
  const TubeContactState before = contact_state_;
  auto solve = [&](const robot::Joints& q) {
    contact_state_ = before;
    return SolveTubeContact(p.plant, config_.contact, q, X_W_B_, *p.collider, &contact_state_,
                            config_.actuators.translation_force_limit_N);
  };
  TubeContactResult r = solve(q_);
  info_.actuators_stalled = !Accepts(r) && !body_.p_W.empty();
  if (info_.actuators_stalled) {
    // Where the tube cannot go in one step, the stages slow down (a half and a
    // quarter of the step: the statics follows the load in smaller increments)
    // or stall: first the rotations (so a retraction can free a pressed tube),
    // then the translations, then all, and the last step's shape and contacts stand.
    ++actuator_stalls_;
    const robot::Joints q_half = q_prev + 0.5 * (q_ - q_prev), q_quarter = q_prev + 0.25 * (q_ - q_prev);
    robot::Joints q_rot_held = q_, q_trans_held = q_;
    q_rot_held.head<3>() = q_prev.head<3>();
    q_trans_held.tail<3>() = q_prev.tail<3>();
    bool moved = false;
    for (const robot::Joints& q_try : {q_half, q_quarter, q_rot_held, q_trans_held}) {
      if (q_try == q_prev) continue;
      r = solve(q_try);
      if ((moved = Accepts(r))) {
        q_ = q_try;
        break;
      }
    }
    if (!moved) {
      // Last, the contacts let go of what they held (their forces and the
      // points they stuck at) and are found afresh at the retreating joints.
      const robot::Joints q_try = q_rot_held;
      contact_state_ = before;
      contact_state_.contacts.clear();
      contact_state_.release_friction = true;
      r = SolveTubeContact(p.plant, config_.contact, q_try, X_W_B_, *p.collider, &contact_state_,
                           config_.actuators.translation_force_limit_N);
      if ((moved = Accepts(r))) q_ = q_try;
    }
    // Where every step would leave a free tube inside the phantom (a snap past
    // a fold, SolveTubeContact's catch), it is caught there rather than held
    // for good: tried last, since steps the world can take freely serve better.
    for (const robot::Joints& q_try : {q_, q_rot_held}) {
      if (moved || !before.contacts.empty()) break;
      if (q_try == q_prev) continue;
      contact_state_ = before;
      r = SolveTubeContact(p.plant, config_.contact, q_try, X_W_B_, *p.collider, &contact_state_,
                           config_.actuators.translation_force_limit_N, SnapCatch::kAlsoInto);
      if ((moved = Accepts(r))) q_ = q_try;
    }
    if (!moved) {
      held_ = {true, q_, q_prev, X_W_P};
      contact_state_ = before;
      q_ = q_prev;
      return;
    }
  }
  info_.fk_converged = !r.backbone.empty();
  info_.contact_iterations = r.outer_iterations;
  if (r.backbone.empty()) {  // the statics failed at the first shape: start unloaded
    ++fk_failures_;
    r.backbone = robot::SolveFk(p.plant, q_, nullptr).backbone;
  }
  body_ = MakeTubeBody(r.backbone, X_W_B_);
  info_.contacts = std::move(r.contacts);
  info_.collision = std::move(r.collision);
}

Eigen::Vector3d World::p_W_tip() const { return body_.p_W.empty() ? Eigen::Vector3d::Zero() : body_.p_W.back(); }

const WorldStepInfo& World::Step() {
  Parts& p = *parts_;
  const double dt = config_.dt_s;
  // 1. Actuators, 2. forward kinematics and the tube body.
  const robot::Joints q_prev = q_;
  q_ = StepActuators(q_, q_target_, max_speed_, dt);
  prev_body_ = body_;
  UpdateBody(q_prev);  // against the phantom where it is at the start of the step
  // 3. The phantom (Bullet) to the end of the step, under the fluid's loads of the step
  // before: the fluid needs the phantom's end-of-step pose, so one of the two must lag,
  // and the phantom's mode (~70 Hz) is slow against 4 ms while the liquid weighs a few
  // percent of it (no added-mass instability). The tube's contact reactions of this
  // step (AddForce) go with it.
  const double t_next = t_s_ + dt;
  p.bullet->AddWrench(phantom_load_.force_W, phantom_load_.torque_W);
  for (const TubeContact& c : info_.contacts) p.bullet->AddForce(c.p_W_surface, -c.f_W);
  p.bullet->StepTo(t_next);
  const Eigen::Isometry3d X_W_P = p.bullet->X_W_P();
  p.collider->SetPose(X_W_P);
  // 4. Fluid with the tube as a moving boundary and the sink at the tip.
  fluid::StepInputs in;
  in.dt_s = dt;
  fluid::BoundaryPose pose;
  pose.X_W_body = X_W_P;
  pose.v_W = p.bullet->v_W();
  pose.w_W = p.bullet->w_W();
  in.bodies = {pose};
  in.capsules = FluidCapsules(body_, &prev_body_, dt);
  if (config_.suction.enabled && body_.p_W.size() >= 2) {
    fluid::Sink sink;
    sink.position_W = body_.p_W.back();
    sink.axis_W = (body_.p_W.back() - body_.p_W[body_.p_W.size() - 2]).normalized();
    sink.mouth_radius_m = 0.5 * config_.tubes.inner.id_mm * kMm;
    // At least one support radius: a smaller zone holds only a few particles
    // at coarse spacing and the sink would be resolution-limited, not flow-limited.
    sink.capture_radius_m =
        std::max(config_.suction.capture_radius_mm * kMm, p.fluid_model->support_radius_m());
    sink.flow_cap_m3_per_s = flow_cap_m3_per_s_;
    in.sinks = {sink};
  }
  if (config_.bleeding.enabled) {  // the source's index stays fixed: it keeps its budget
    fluid::Source src = bleeding_;
    src.position_W = X_W_P * p_P_bleeding_;
    src.direction_W = X_W_P.linear() * d_P_bleeding_;
    src.enabled = t_s_ >= config_.bleeding.start_s && t_s_ < config_.bleeding.stop_s;
    in.sources = {src};
  }
  info_.fluid = fluid::Step(*p.fluid_model, p.fluid_state, in);
  if (info_.fluid.status == fluid::FluidStatus::kOk) phantom_load_ = info_.fluid.body_loads[0];
  if (p.film_model && info_.fluid.status == fluid::FluidStatus::kOk) {
    fluid::FilmStepInputs film_in;
    film_in.dt_s = dt;
    film_in.pose = pose;
    film_in.capsules = in.capsules;
    film_in.sinks = in.sinks;
    film_in.sink_particles_this_step = info_.fluid.removed_this_step;
    info_.film = fluid::StepFilm(*p.film_model, *p.fluid_model, p.film_state, p.fluid_state, film_in);
  }
  // 5. The contact log, from the contact solve's check of the shape it gave
  // (the clearance, an FCL distance of milliseconds, is left to ClearanceM:
  // only samples need it).
  t_s_ = t_next;
  contacts_.Add(t_s_, info_.collision);
  return info_;
}

double World::ClearanceM() const {
  // In contact, the step's check already holds the answer (a clearance check
  // would repeat it and stop there).
  if (info_.collision.in_contact) return -info_.collision.deepest.penetration_m;
  const CollisionResult r = parts_->collider->Check(CollisionCapsules(body_));
  return r.in_contact ? -r.deepest.penetration_m : r.min_clearance_m;
}

LiquidAccount World::liquid() const {
  const auto& s = parts_->fluid_state;
  LiquidAccount a;
  a.initial_particles = s.initial_count + s.emitted_count;
  a.present_particles = s.size();
  a.removed_particles = s.removed_count;
  a.spilled_particles = s.spilled_count;
  a.particle_volume_m3 = parts_->fluid_model->particle_volume_m3();
  if (parts_->film_model) {
    const fluid::WallFilmState& f = parts_->film_state;
    a.film_seeded_parcels = f.seeded_parcels;
    a.film_parcels = f.parcels() + f.pending_parcels;
    a.film_removed_parcels = f.removed_parcels;
    a.parcels_per_particle = parts_->film_model->params().parcels_per_particle;
  }
  return a;
}

render::RenderScene World::MakeRenderScene() const {
  const Parts& p = *parts_;
  render::RenderScene scene;
  render::MeshInstance phantom;
  phantom.mesh = p.render_mesh;
  phantom.X_W_mesh = p.bullet->X_W_P();
  phantom.label = render::Label::kPhantom;
  scene.meshes.push_back(phantom);
  render::LiquidParticles liquid;
  const auto& s = p.fluid_state;
  liquid.p_W.reserve(s.size());
  for (std::int64_t i = 0; i < s.size(); ++i)
    liquid.p_W.emplace_back(float(s.x[i]), float(s.y[i]), float(s.z[i]));
  liquid.radius_m = float(0.5 * config_.fluid.particle_spacing_m);
  scene.liquids.push_back(std::move(liquid));
  if (p.film_model) {  // drawn where thick enough to show; ground truth: liquid too
    render::LiquidParticles film;
    const Eigen::Isometry3d X_W_P = p.bullet->X_W_P();
    const double visible_m = config_.film.visible_thickness_um * 1e-6;
    for (std::size_t i = 0; i < p.film_state.p_B.size(); ++i)
      if (p.film_state.thickness_m[i] >= visible_m) film.p_W.push_back((X_W_P * p.film_state.p_B[i]).cast<float>());
    film.radius_m = float(config_.film.drawn_radius_mm * kMm);
    scene.liquids.push_back(std::move(film));
  }
  scene.tubes.push_back(RenderTubeBody(body_));
  return scene;
}

}  // namespace ctcr::engine
