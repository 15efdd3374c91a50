// The task a controller is given at Reset (SPEC §5): where the base must go, or the tool poses
// to reach in order, along a rough (possibly unsafe) reference path.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialchain {

struct TaskTarget {
  std::string name;
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();
  double position_tolerance = 0.05;
  double orientation_tolerance = 0.1;
};

// Base reference: straight segment start → goal (forest). End-effector reference: waypoints
// through the stage targets (multifaceted).
struct Task {
  enum class Kind { kBaseGoal, kToolTargets } kind = Kind::kBaseGoal;
  // Start: base (x, y, yaw) and joints (empty: the robot's neutral configuration).
  Eigen::Vector3d start_base = Eigen::Vector3d::Zero();
  Eigen::VectorXd start_joints;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // kBaseGoal
  double goal_tolerance = 0.2;
  std::vector<Eigen::Vector3d> reference;  // rough path (base xy+0 or tool xyz)
  std::vector<TaskTarget> targets;         // kToolTargets, in order
  double lookahead = 0.6;                  // carrot distance along the reference [m]
  double time_limit = 120.0;               // s

  bool base_task() const { return kind == Kind::kBaseGoal; }
};

}  // namespace spatialchain
