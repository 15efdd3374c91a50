// Whole-body inverse kinematics of the tool pose (base x, y, yaw and the arm joints): damped
// least squares (Levenberg–Marquardt) on the formulation's forward kinematics, with random
// restarts, joint limits by projection. The RRT baseline's goals of the multifaceted stages.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/control/map_clearance.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct IkOptions {
  int solutions = 8;         // wanted (distinct, collision-free)
  int max_restarts = 400;    // random seeds tried at most
  int max_iterations = 150;  // per seed
  double damping = 1e-3;     // initial λ (adapted)
  double tolerance = 1e-5;   // on ‖position error‖ [m] and the rotation angle [rad]
  double base_radius = 1.0;  // seeds: base xy uniform in this disc about the target's xy [m]
  double min_clearance = 0.01;
  double distinct = 0.2;  // solutions closer than this (max-norm over coordinates) are one
  unsigned seed = 1;
  bool IsValid(std::string* why) const;
};

// e = [p − p̂ ; θ] with θ the rotation vector of R R̂ᵀ (world frame): zero at the target.
Vector6d ToolPoseError(const RobotModel& robot, const ChainConfiguration& config,
                       const Eigen::Isometry3d& target);
// d(tool position, tool rotation) / d(x, y, yaw, q): 6 × (3 + n), world frame, the angular
// rows as the world angular velocity per unit coordinate rate.
Eigen::MatrixXd ToolJacobian(const RobotModel& robot, const ChainConfiguration& config);

// One DLS descent from `*config` (overwritten). True when both errors are below tolerance.
bool SolveIkFrom(const RobotModel& robot, const Eigen::Isometry3d& target, const IkOptions& options,
                 ChainConfiguration* config);

// Up to options.solutions distinct solutions with clearance ≥ min_clearance from the map.
// Continuous joints are wrapped into [near.q_i − π, near.q_i + π]; bases outside
// [base_lower, base_upper] (xy) are rejected. Throws std::invalid_argument for bad options.
std::vector<ChainConfiguration> CollisionFreeIk(
    const RobotModel& robot, const Eigen::Isometry3d& target, const MapClearance& map,
    const ChainConfiguration& near, const Eigen::Vector2d& base_lower,
    const Eigen::Vector2d& base_upper, const IkOptions& options);

}  // namespace spatialchain
