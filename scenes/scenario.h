#pragma once
// A scenario of the paper: phantom, liquid amount, placements and resolution,
// loaded from scenes/data/<name>.yaml (bowl, two_spheres, terrain_flat,
// terrain_curved).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scenes/phantom.h"

namespace ctcr::scenes {

/// Where the phantom sits relative to its nominal world pose (the world puts
/// the top face centre at a nominal point; a placement shifts and turns it).
struct PlacementSpec {
  std::array<double, 3> offset_mm{0.0, 0.0, 0.0};  ///< in the world frame, mm
  double yaw_deg = 0.0;                             ///< about the vertical, deg

  template <class A>
  void Serialize(A& a) {
    a("offset_mm", offset_mm, -5.0, 5.0,
      "Shift from the nominal phantom position (kept within the workspace and view), mm");
    a("yaw_deg", yaw_deg, -360.0, 360.0, "Rotation about the vertical axis, deg");
  }
  /// Pose of the phantom frame P relative to the nominal pose N: X_N_P.
  Eigen::Isometry3d Pose() const;
};

struct ScenarioSpec {
  std::string name = "bowl";
  std::string description;
  PhantomSpec phantom;
  double liquid_volume_mL = 1.5;
  std::vector<PlacementSpec> placements;
  int trials_per_placement = 2;
  std::string resolution = "default";
  double default_spacing_mm = 0.5;
  double paper_spacing_mm = 0.32;

  template <class A>
  void Serialize(A& a) {
    a("name", name, "Scenario name");
    a("description", description, "What the scenario tests");
    a("phantom", phantom, "Phantom geometry");
    a("liquid_volume_mL", liquid_volume_mL, 0.01, 20.0, "Liquid filled in at the start, mL");
    a("placements", placements, "Phantom placements, one per trial group");
    a("trials_per_placement", trials_per_placement, 1, 100, "Trials run at each placement");
    a.Choice("resolution", resolution, {"default", "paper"},
             "Particle spacing preset: default (0.5 mm) or paper (close to the paper's counts)");
    a("default_spacing_mm", default_spacing_mm, 0.05, 5.0, "Spacing of the `default` preset, mm");
    a("paper_spacing_mm", paper_spacing_mm, 0.05, 5.0, "Spacing of the `paper` preset, mm");
  }
  std::string Check() const;

  /// Particle spacing of the chosen preset, m.
  double ParticleSpacing() const;
  /// Liquid volume, m^3.
  double LiquidVolume() const { return liquid_volume_mL * 1e-6; }
};

/// Names of the scenario files shipped in scenes/data/.
std::vector<std::string> ScenarioNames();
/// Directory of the shipped scenario files (compiled in).
std::string ScenarioDataDir();

/// Loads a scenario by name ("bowl") from scenes/data/, or from a path (anything
/// containing '/' or ending in .yaml). Also checks that the liquid fits the
/// phantom below its top face.
/// @throws std::invalid_argument naming the file, key, value and range.
ScenarioSpec LoadScenario(const std::string& name_or_path);

/// LoadScenario without the one check that needs the geometry (the liquid fits the
/// cavity): every key and range is checked, no phantom is built. For callers that need
/// only the file's settings, such as a plan counting placements (building the phantom
/// took 50-350 ms a plan, most of the plan loader's time).
/// @throws std::invalid_argument naming the file, key, value and range.
ScenarioSpec LoadScenarioSettings(const std::string& name_or_path);

/// The content hash of the file LoadScenario reads for `name_or_path` (the scenario's
/// whole scene: phantom, fill and placements), "fnv1a64:<16 hex digits>" of its bytes.
/// Records keep it, so that `run --resume` sees an edited scene file.
/// @throws std::invalid_argument if the file cannot be read.
std::string ScenarioContentHash(const std::string& name_or_path);

}  // namespace ctcr::scenes
