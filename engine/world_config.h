#pragma once
// Everything that fixes a world: time step, robot mount and plant, actuators,
// suction, phantom motion, fluid, camera and renderer. Keys speak their units.

#include <array>
#include <sstream>
#include <string>

#include "engine/render/paper_camera.h"
#include "engine/render/render_config.h"
#include "engine/tube_contact.h"
#include "fluid/fluid_params.h"
#include "fluid/wall_film_params.h"
#include "robot/tube_set.h"

namespace ctcr::engine {

/// Where the robot's base plate sits relative to the nominal phantom position
/// (the centre of the phantom's top face, world origin). The tubes point down
/// along the base +z, tilted about the world y axis so that the base lies on
/// the world +x side.
struct RobotMountConfig {
  double tilt_deg = 15.0;              ///< angle of base +z from straight down, deg
  double plate_distance_mm = 115.0;    ///< plate centre to the aim point along base +z, mm (home tip ~1 cm above the top face)
  std::array<double, 3> aim_point_mm{0.0, 0.0, -6.0};  ///< world point on the base axis, mm

  template <class A>
  void Serialize(A& a) {
    a("tilt_deg", tilt_deg, 0.0, 60.0, "Tilt of the insertion axis from vertical, deg");
    a("plate_distance_mm", plate_distance_mm, 20.0, 400.0,
      "Front plate to the aim point along the insertion axis, mm");
    a("aim_point_mm", aim_point_mm, -100.0, 100.0, "World point the insertion axis passes, mm");
  }
};

/// How the simulated robot (the plant) differs from the controller's nominal
/// model: a real robot is never its model.
struct PlantPerturbation {
  double stiffness_scale = 1.0;     ///< multiplies every tube's Young's modulus
  double precurvature_scale = 1.0;  ///< multiplies every tube's precurvature
  std::array<double, 3> base_offset_mm{0.0, 0.0, 0.0};  ///< true base minus nominal, base frame, mm
  double base_yaw_deg = 0.0;        ///< true base rotation about its z axis, deg

  template <class A>
  void Serialize(A& a) {
    a("stiffness_scale", stiffness_scale, 0.5, 2.0, "Plant Young's modulus / nominal");
    a("precurvature_scale", precurvature_scale, 0.5, 2.0, "Plant precurvature / nominal");
    a("base_offset_mm", base_offset_mm, -10.0, 10.0, "Base registration error, mm");
    a("base_yaw_deg", base_yaw_deg, -10.0, 10.0, "Base registration error about base z, deg");
  }
};

/// Joint targets are approached at bounded speed.
struct ActuatorConfig {
  double rotation_speed_deg_per_s = 180.0;
  double translation_speed_mm_per_s = 20.0;
  // The translation stages stall when the tubes push back harder than this
  // along the insertion axis (a stage's thrust, or the slip of its collet):
  // the joint readings then stay. Well below the loads at which the pressed
  // tubes snap in the model (the curved tip on the terrains' floors: about
  // 2 N; the inner tube's Euler load over its longest free length,
  // clamped-free, 57 mm: 3.6 N), so that a tube pressed into bone bends and
  // holds rather than buckling.
  double translation_force_limit_N = 1.0;

  template <class A>
  void Serialize(A& a) {
    a("rotation_speed_deg_per_s", rotation_speed_deg_per_s, 1.0, 3600.0, "Max tube rotation speed");
    a("translation_speed_mm_per_s", translation_speed_mm_per_s, 0.1, 1000.0,
      "Max tube translation speed");
    a("translation_force_limit_N", translation_force_limit_N, 0.01, 1000.0,
      "The translation stages stall when the tubes push back harder along the insertion axis, N");
  }
};

/// Suction through the inner tube: Poiseuille flow for a vacuum, a viscosity
/// and the tube's bore and length, removed in a capture zone at the mouth.
struct SuctionConfig {
  bool enabled = true;
  double vacuum_kPa = 20.0;          ///< pressure difference driving the flow, kPa
  double line_length_mm = 0.0;       ///< flow length; 0 = the inner tube's length, mm
  double capture_radius_mm = 1.0;    ///< particles inside are removed (budget permitting), mm
  double flow_cap_mL_per_s = 0.0;    ///< > 0 overrides the Poiseuille flow, mL/s

  template <class A>
  void Serialize(A& a) {
    a("enabled", enabled, "Suction on");
    a("vacuum_kPa", vacuum_kPa, 0.0, 100.0, "Vacuum at the pump, kPa");
    a("line_length_mm", line_length_mm, 0.0, 5000.0, "Flow length, 0 = inner tube length, mm");
    a("capture_radius_mm", capture_radius_mm, 0.1, 10.0, "Capture radius at the mouth (at least one fluid support radius), mm");
    a("flow_cap_mL_per_s", flow_cap_mL_per_s, 0.0, 100.0,
      "Fixed flow cap, 0 = from Poiseuille flow, mL/s");
  }
};

/// Optional scripted motion of the phantom's anchor (a breathing patient: a driven mount):
/// a slow sinusoidal shift. With mount: table there is no anchor and it must stay 0.
struct PhantomMotionConfig {
  std::array<double, 3> amplitude_mm{0.0, 0.0, 0.0};
  double period_s = 10.0;

  template <class A>
  void Serialize(A& a) {
    a("amplitude_mm", amplitude_mm, -20.0, 20.0, "Sinusoidal shift amplitude per world axis, mm");
    a("period_s", period_s, 0.1, 1000.0, "Period of the shift, s");
  }
  bool moving() const { return amplitude_mm[0] != 0 || amplitude_mm[1] != 0 || amplitude_mm[2] != 0; }
};

/// The phantom as a rigid body (engine/README.md, "The phantom's mount"): its density, and
/// either a compliant clamp to an anchor (which phantom_motion drives) or a free block on a
/// table. Stiffness and damping are per world axis about the centre of mass.
struct PhantomBodyConfig {
  /// `clamped`: spring-damper to an anchor; `table`: resting on a horizontal plane.
  std::string mount = "clamped";
  /// Cortical-bone-like, as the bone phantoms the paper printed (1.8-2.0 g/cm^3).
  double density_kg_per_m3 = 1850.0;
  /// A bench vice or clamp holding a 30 mm block: 1e4-1e5 N/m. The softer end keeps the
  /// mount's mode (Bowl phantom, 46 g: 74 Hz) within a few Bullet sub-steps per 4 ms step
  /// (PhantomBody picks them from the frequency), and its sag under a gram of liquid at
  /// 1 um, far below the fluid's 0.25-1 mm spacing.
  double mount_stiffness_N_per_m = 1.0e4;
  /// The linear stiffness times the square of a ~10 mm lever (the clamp's jaws).
  double mount_angular_stiffness_N_m_per_rad = 1.0;
  /// Fraction of critical damping: a clamped block rings down within a few periods. A
  /// ratio, not N s/m, so that any phantom's mass gets the same decay.
  double mount_damping_ratio = 0.5;
  double mount_angular_damping_ratio = 0.5;
  /// Coulomb friction of the phantom on the table (both surfaces' product in Bullet):
  /// a printed block on a steel or plastic bench, 0.3-0.6.
  double table_friction = 0.5;
  /// Below this speed of its centre of mass for sleep_after_s, under steady loads, the
  /// phantom is held still (as the fluid sleeps): a moving boundary would keep the pool
  /// awake. A settled clamped phantom jitters at ~10 um/s under the pool's loads.
  double sleep_speed_mm_per_s = 0.1;
  double sleep_after_s = 0.1;
  /// A sleeping phantom wakes when its applied loads, averaged over sleep_after_s, stray by
  /// more than this (or by this times its size in torque): at the default stiffness, a 1 um
  /// move. 0.1 s averages the seeded pool's landing out (its loads' impulse is its weight's).
  double wake_load_N = 0.01;

  template <class A>
  void Serialize(A& a) {
    a.Choice("mount", mount, {"clamped", "table"}, "Clamped to an anchor (spring-damper) or free on a table");
    a("density_kg_per_m3", density_kg_per_m3, 100.0, 20000.0, "Density of the phantom's material, kg/m^3");
    a("mount_stiffness_N_per_m", mount_stiffness_N_per_m, 10.0, 1.0e7, "Clamp stiffness per axis, N/m");
    a("mount_angular_stiffness_N_m_per_rad", mount_angular_stiffness_N_m_per_rad, 1e-4, 1.0e4,
      "Clamp angular stiffness per axis, N m/rad");
    a("mount_damping_ratio", mount_damping_ratio, 0.0, 2.0, "Clamp damping, fraction of critical");
    a("mount_angular_damping_ratio", mount_angular_damping_ratio, 0.0, 2.0,
      "Clamp angular damping, fraction of critical");
    a("table_friction", table_friction, 0.0, 2.0, "Friction coefficient on the table (mount: table)");
    a("sleep_speed_mm_per_s", sleep_speed_mm_per_s, 0.0, 100.0,
      "The phantom sleeps below this speed under steady loads, mm/s (0 = never)");
    a("sleep_after_s", sleep_after_s, 0.0, 10.0, "Time below the sleep speed before it sleeps, s");
    a("wake_load_N", wake_load_N, 0.0, 100.0, "A change of load that wakes a sleeping phantom, N");
  }
};

/// Optional bleeding point, for dynamic scenes: liquid leaves a disk fixed to the phantom
/// at a rate while start_s <= t < stop_s (fluid::Source: its particles start at the mouth
/// with the given speed, and it waits while a particle sits at its mouth, so place it
/// where it can pour, not inside the pool).
struct BleedingConfig {
  bool enabled = false;
  std::array<double, 3> position_mm{0.0, 0.0, -5.0};  ///< mouth centre, phantom frame (top face centre, z up), mm
  std::array<double, 3> direction{0.0, 0.0, -1.0};    ///< out of the mouth, phantom frame
  double radius_mm = 0.75;                             ///< mouth radius, mm
  double speed_mm_per_s = 20.0;                        ///< speed at the mouth, mm/s
  double rate_mL_per_s = 0.02;                         ///< volume flow, mL/s
  double start_s = 0.0;                                ///< s, simulated time
  double stop_s = 5.0;                                 ///< s, simulated time

  template <class A>
  void Serialize(A& a) {
    a("enabled", enabled, "Bleeding point on");
    a("position_mm", position_mm, -100.0, 100.0, "Mouth centre in the phantom frame, mm");
    a("direction", direction, -1.0, 1.0, "Flow direction in the phantom frame (normalised)");
    a("radius_mm", radius_mm, 0.05, 10.0, "Mouth radius, mm");
    a("speed_mm_per_s", speed_mm_per_s, 0.0, 1000.0, "Speed of the liquid at the mouth, mm/s");
    a("rate_mL_per_s", rate_mL_per_s, 0.0, 10.0, "Volume flow, mL/s");
    a("start_s", start_s, 0.0, 1e5, "Bleeding starts, simulated s");
    a("stop_s", stop_s, 0.0, 1e5, "Bleeding stops, simulated s");
  }
  /// Empty when consistent (or off), else a message naming the keys. The ranges above
  /// already refuse a negative radius, speed or rate.
  std::string Check() const {
    if (!enabled) return "";
    constexpr double kMinNorm = 1e-9;  // a shorter direction has no meaningful normalisation
    const double norm2 = direction[0] * direction[0] + direction[1] * direction[1] +
                         direction[2] * direction[2];
    if (norm2 < kMinNorm * kMinNorm)
      return "direction is zero; give the flow's direction";
    if (stop_s < start_s)
      return "stop_s (" + std::to_string(stop_s) + ") is before start_s (" +
             std::to_string(start_s) + ")";
    return "";
  }
};

/// Optional wall film on the phantom (fluid/wall_film.h): liquid thinner than a particle
/// spacing that clings to the walls and drains by lubrication. Stranded particles spread
/// into it, it drains back into the pool, the sink draws it where the tip touches it, and
/// what it holds counts as liquid left. Off: every reference record is without it.
struct FilmConfig {
  bool enabled = false;
  fluid::WallFilmParams params;          ///< keys at this level: parcels_per_particle, ...
  /// A film this thick at the start on the cavity's walls above the pool (the phantom wetted
  /// as it was filled), um; 0 = none (the film then holds only what strands).
  double initial_thickness_um = 0.0;
  double visible_thickness_um = 20.0;    ///< thinner film is not drawn, um
  double drawn_radius_mm = 0.2;          ///< each parcel drawn as a sphere of this radius, mm

  template <class A>
  void Serialize(A& a) {
    a("enabled", enabled, "Wall film on");
    params.Serialize(a);
    a("initial_thickness_um", initial_thickness_um, 0.0, 1.0e3, "Film on the cavity walls above the pool at the start, um (0 = none)");
    a("visible_thickness_um", visible_thickness_um, 0.0, 1.0e4, "Film thinner than this is not drawn, um");
    a("drawn_radius_mm", drawn_radius_mm, 0.01, 2.0, "Radius of the sphere drawn per film parcel, mm");
  }
  std::string Check() const { return params.Check(); }
};

/// The paper camera tilted 20 deg toward the robot (renderer convention: positive
/// tilt places the camera away from the robot).
inline render::PaperCameraConfig FacingTheRobot() {
  render::PaperCameraConfig c;
  c.tilt_deg = 20.0;
  return c;
}

/// A world's fluid sleeps, as Bullet deactivates a body at rest: the seeded pool, once its
/// fastest particle stays under 20 mm/s (a settled pool jitters at 3-13 mm/s), is held
/// still until the tube, the sink's draw or a source first comes near. Table II at 0.5 mm
/// ran 11-30% fewer particle-steps with the same results as samples (fluid/MEASUREMENTS.md).
/// The fluid library's own default never sleeps.
inline fluid::FluidParams SleepsWhenStill() {
  fluid::FluidParams p;
  p.sleep_speed_m_per_s = 0.02;
  return p;
}

struct WorldConfig {
  double dt_s = 0.004;  ///< fixed world step, s (the fluid sub-steps inside)
  std::string resolution = "scenario";  ///< particle spacing: scenario preset or `spacing`
  double particle_spacing_mm = 0.5;     ///< used when resolution = spacing
  RobotMountConfig mount;
  robot::TubeSet tubes;  ///< the nominal tube set (controller's model); the plant perturbs it
  PlantPerturbation plant;
  ActuatorConfig actuators;
  SuctionConfig suction;
  PhantomMotionConfig phantom_motion;
  TubeContactConfig contact;
  PhantomBodyConfig phantom;
  BleedingConfig bleeding;
  fluid::FluidParams fluid = SleepsWhenStill();
  FilmConfig film;
  /// The camera looks at the phantom from the side opposite the robot, so the
  /// tubes come into view from the right (a camera on the robot's side sits
  /// under the tubes, which then cross its image plane and enter from the left).
  render::PaperCameraConfig camera = FacingTheRobot();
  render::RenderConfig render;
  double camera_rate_hz = 30.0;

  template <class A>
  void Serialize(A& a) {
    a("dt_s", dt_s, 1e-4, 0.02, "Fixed world time step, s");
    a.Choice("resolution", resolution, {"scenario", "default", "paper", "spacing"},
             "Particle spacing: the scenario's preset, a named preset, or particle_spacing_mm");
    a("particle_spacing_mm", particle_spacing_mm, 0.1, 3.0, "Particle spacing when resolution = spacing");
    a("mount", mount, "Robot mount");
    a("tubes", tubes, "Nominal tube set");
    a("plant", plant, "Plant perturbation");
    a("actuators", actuators, "Actuator speed limits");
    a("suction", suction, "Suction");
    a("phantom_motion", phantom_motion, "Scripted motion of the phantom's anchor (mount: clamped)");
    a("phantom", phantom, "The phantom as a rigid body: density, mount, load cell");
    a("contact", contact, "Contact forces between the tube and the phantom");
    a("bleeding", bleeding, "Bleeding point (dynamic scene)");
    a("fluid", fluid, "Fluid parameters (particle_spacing_m is set from resolution)");
    a("film", film, "Wall film on the phantom (below the particles' resolution)");
    a("camera", camera, "Camera");
    a("render", render, "Renderer");
    a("camera_rate_hz", camera_rate_hz, 1.0, 240.0, "Camera frame rate (sim time), Hz");
  }
  /// Empty when consistent, else a message naming the keys. fluid.particle_spacing_m is
  /// no setting here: the World replaces it with the spacing that `resolution` picks.
  std::string Check() const {
    if (fluid.particle_spacing_m != SleepsWhenStill().particle_spacing_m) {
      std::ostringstream msg;
      msg << "fluid.particle_spacing_m (" << fluid.particle_spacing_m
          << ") is replaced by the spacing that resolution picks (scenario | default | paper "
             "presets, or particle_spacing_mm with resolution: spacing); set those instead";
      return msg.str();
    }
    if (phantom.mount == "table" && phantom_motion.moving())
      return "phantom_motion.amplitude_mm moves the clamp's anchor; with phantom.mount: table "
             "there is none (set it to 0 or use mount: clamped)";
    return "";
  }
};

}  // namespace ctcr::engine
