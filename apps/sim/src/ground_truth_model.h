// The ground truth's robot (internal to apps/sim): the URDF collision geometry
// (formulation/urdf_collision.h, shared with the RRT planner's validity checker) with the
// constants of the motion bound of each piece.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/urdf_collision.h"

namespace spatialchain::gt {

// Motion bound of a piece: |ṗ| ≤ base_speed + yaw_rate·yaw_lever + Σ_j |q̇_j|·levers[j] for
// every point of it.
struct Levers {
  double yaw_lever = 0.0;
  Eigen::VectorXd levers;
};

struct TruthModel : UrdfCollision {
  std::vector<Levers> motion;  // per piece
};

// Reads the URDF's collision geometry; pairs within `tolerance` at the neutral configuration
// are allowed (see GroundTruth). Throws std::invalid_argument for a prismatic joint without
// finite limits (its motion bound is undefined).
TruthModel BuildTruthModel(const RobotModel& robot, const std::string& urdf_xml, double tolerance);

}  // namespace spatialchain::gt
