#include "spatialchain/formulation/whole_body_kinematics.h"

#include <stdexcept>
#include <string>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

WholeBodyKinematics::WholeBodyKinematics(const RobotModel& robot)
    : robot_(&robot),
      bodies_(robot.bodies.size(), Eigen::Isometry3d::Identity()),
      tool_(Eigen::Isometry3d::Identity()),
      joint_axes_(robot.joints.size(), Eigen::Vector3d::Zero()),
      joint_origins_(robot.joints.size(), Eigen::Vector3d::Zero()) {
  if (robot.bodies.size() != robot.joints.size() + 1) {
    throw std::invalid_argument("WholeBodyKinematics: expected " +
                                std::to_string(robot.joints.size() + 1) + " bodies, got " +
                                std::to_string(robot.bodies.size()));
  }
}

void WholeBodyKinematics::Update(const ConstVectorRef& s) {
  if (s.size() != nq()) {
    throw std::invalid_argument("WholeBodyKinematics: state has " + std::to_string(s.size()) +
                                " entries, expected " + std::to_string(nq()));
  }
  bodies_[0] = BasePose(*robot_, s[0], s[1], s[2]);
  for (int i = 0; i < robot_->num_joints(); ++i) {
    const ChainJoint& j = robot_->joints[i];
    const Eigen::Isometry3d frame = bodies_[i] * j.origin;
    joint_axes_[i] = frame.linear() * j.axis;
    joint_origins_[i] = frame.translation();
    bodies_[i + 1] = frame * JointMotion(j, s[3 + i]);
  }
  tool_ = bodies_.back() * robot_->tool;
}

void WholeBodyKinematics::PointJacobian(int body, const Eigen::Vector3d& p, MatrixRef J) const {
  J.setZero();
  J(0, 0) = 1.0;
  J(1, 1) = 1.0;
  const Eigen::Vector3d r = p - bodies_[0].translation();
  J.col(2) << -r.y(), r.x(), 0.0;  // e_z × r
  for (int i = 0; i < body; ++i) {
    if (robot_->joints[i].type == JointType::kPrismatic) {
      J.col(3 + i) = joint_axes_[i];
    } else {
      J.col(3 + i) = joint_axes_[i].cross(p - joint_origins_[i]);
    }
  }
}

void WholeBodyKinematics::AngularJacobian(int body, MatrixRef J) const {
  J.setZero();
  J(2, 2) = 1.0;
  for (int i = 0; i < body; ++i) {
    if (robot_->joints[i].type != JointType::kPrismatic) J.col(3 + i) = joint_axes_[i];
  }
}

}  // namespace spatialchain
