#pragma once
// The robot plant: the simulated robot, which may differ from the nominal
// model the controller uses (stiffness, precurvature, base registration).

#include <Eigen/Geometry>

#include "engine/world_config.h"
#include "robot/tube_set.h"

namespace ctcr::engine {

/// Nominal pose of the base frame B in the world from the mount.
Eigen::Isometry3d NominalBasePose(const RobotMountConfig& mount);

/// The plant's tube set: nominal with the perturbation's scales applied.
robot::TubeSet PlantTubeSet(const robot::TubeSet& nominal, const PlantPerturbation& p);

/// True base pose: nominal base composed with the registration error.
Eigen::Isometry3d PlantBasePose(const Eigen::Isometry3d& X_W_B_nominal, const PlantPerturbation& p);

}  // namespace ctcr::engine
