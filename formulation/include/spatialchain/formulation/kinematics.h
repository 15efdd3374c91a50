// Forward kinematics of the mobile manipulator (free functions over RobotModel).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

// Transform of a joint's motion by `value` (rotation about / translation along its axis).
Eigen::Isometry3d JointMotion(const ChainJoint& joint, double value);

// World pose of the base frame: (x, y, base_height), yaw about world z.
Eigen::Isometry3d BasePose(const RobotModel& robot, double x, double y, double yaw);

// World poses of every body frame (bodies[0] = base) and of the tool frame.
void ForwardKinematics(const RobotModel& robot, const ChainConfiguration& config,
                       std::vector<Eigen::Isometry3d>* body_poses, Eigen::Isometry3d* tool_pose);

// World pose of every URDF link on the robot (chain order, fixed children after their body).
std::vector<std::pair<std::string, Eigen::Isometry3d>> LinkPoses(const RobotModel& robot,
                                                                 const ChainConfiguration& config);

// Configuration after applying the stacked controls u (base body velocities v_x, v_y, ω, then
// joint velocities) for dt, in the spatial chain's order: translate along body x, then body y,
// then rotate about z; joints θ + u Δt.
ChainConfiguration StepConfiguration(const RobotModel& robot, const ChainConfiguration& config,
                                     const Eigen::VectorXd& u, double dt);

}  // namespace spatialchain
