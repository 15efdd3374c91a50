#include "spatialchain/formulation/kinematics.h"

#include <cmath>
#include <stdexcept>

namespace spatialchain {

Eigen::Isometry3d JointMotion(const ChainJoint& joint, double value) {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  if (joint.type == JointType::kPrismatic) {
    M.translation() = value * joint.axis;
  } else {
    M.linear() = Eigen::AngleAxisd(value, joint.axis).toRotationMatrix();
  }
  return M;
}

Eigen::Isometry3d BasePose(const RobotModel& robot, double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, robot.base_height);
  return T;
}

void ForwardKinematics(const RobotModel& robot, const ChainConfiguration& config,
                       std::vector<Eigen::Isometry3d>* body_poses, Eigen::Isometry3d* tool_pose) {
  config.Validate(robot);
  std::vector<Eigen::Isometry3d>& poses = *body_poses;
  poses.resize(robot.bodies.size());
  poses[0] = BasePose(robot, config.x, config.y, config.yaw);
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    poses[i + 1] = poses[i] * j.origin * JointMotion(j, config.q[i]);
  }
  if (tool_pose) *tool_pose = poses.back() * robot.tool;
}

std::vector<std::pair<std::string, Eigen::Isometry3d>> LinkPoses(const RobotModel& robot,
                                                                 const ChainConfiguration& config) {
  std::vector<Eigen::Isometry3d> bodies;
  ForwardKinematics(robot, config, &bodies, nullptr);
  std::vector<std::pair<std::string, Eigen::Isometry3d>> out;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const auto& lf : robot.bodies[b].links) out.emplace_back(lf.link, bodies[b] * lf.offset);
  }
  return out;
}

ChainConfiguration StepConfiguration(const RobotModel& robot, const ChainConfiguration& config,
                                     const Eigen::VectorXd& u, double dt) {
  if (u.size() != robot.num_stages()) {
    throw std::invalid_argument("StepConfiguration: expected " +
                                std::to_string(robot.num_stages()) + " controls, got " +
                                std::to_string(u.size()));
  }
  ChainConfiguration next = config;
  const double c = std::cos(config.yaw), s = std::sin(config.yaw);
  next.x += (c * u[0] - s * u[1]) * dt;
  next.y += (s * u[0] + c * u[1]) * dt;
  next.yaw += u[2] * dt;
  next.q += u.tail(robot.num_joints()) * dt;
  return next;
}

}  // namespace spatialchain
