// Forward kinematics and world-frame Jacobians of the mobile manipulator as a function of the
// time-domain state s = (x, y, yaw, q) ∈ R^(3+n), for the MPC baselines.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain {

// Evaluation buffers for one state; Update() does not allocate.
class WholeBodyKinematics {
 public:
  explicit WholeBodyKinematics(const RobotModel& robot);

  int nq() const { return 3 + static_cast<int>(joint_axes_.size()); }
  // Body and tool world poses and the world joint axes at state s (size nq()).
  void Update(const ConstVectorRef& s);

  const Eigen::Isometry3d& body(int b) const { return bodies_[b]; }
  const Eigen::Isometry3d& tool() const { return tool_; }
  int num_bodies() const { return static_cast<int>(bodies_.size()); }

  // d p / d s (3 x nq) of a world point p rigidly attached to body b. Columns of the joints
  // after body b are zero.
  void PointJacobian(int body, const Eigen::Vector3d& p, MatrixRef J) const;
  // Angular velocity Jacobian d ω_world / d ṡ (3 x nq) of body b.
  void AngularJacobian(int body, MatrixRef J) const;

 private:
  const RobotModel* robot_;
  std::vector<Eigen::Isometry3d> bodies_;
  Eigen::Isometry3d tool_;
  std::vector<Eigen::Vector3d> joint_axes_, joint_origins_;  // world, per arm joint
};

}  // namespace spatialchain
