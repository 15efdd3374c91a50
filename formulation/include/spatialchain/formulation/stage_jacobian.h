// Velocity Jacobians of the mobile manipulator with respect to the stacked stage velocities
// u = (base body v_x, v_y, ω, then q̇) — the controls StepConfiguration integrates — for the
// reactive baselines (NEO). Frames and points rigidly attached to a body: columns of the
// joints after that body are zero.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

// World velocity of `point` (world frame) moving with body `body` per unit stage velocity:
// 3 × num_stages. `body_poses` as ForwardKinematics computes them.
void StagePointJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& body_poses,
                        int body, const Eigen::Vector3d& point, Eigen::Ref<Eigen::MatrixXd> J);

// World angular velocity of body `body` per unit stage velocity: 3 × num_stages.
void StageAngularJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& body_poses,
                          int body, Eigen::Ref<Eigen::MatrixXd> J);

// A frame moving with body `body`, at world pose `frame`, in the toolkit's pose tangent
// [dp (world); dθ (frame's own axes)] (README "Conventions"): 6 × num_stages. This is what
// closest_point.h's d_pose multiplies: ḋ = d_pose · J u.
void StageFrameJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& body_poses,
                        int body, const Eigen::Isometry3d& frame, Eigen::Ref<Eigen::MatrixXd> J);

}  // namespace spatialchain
