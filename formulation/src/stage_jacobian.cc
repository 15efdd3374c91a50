#include "spatialchain/formulation/stage_jacobian.h"

#include <stdexcept>
#include <string>

namespace spatialchain {
namespace {

void Check(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses, int body,
           Eigen::Index rows, const Eigen::Ref<Eigen::MatrixXd>& J, const char* what) {
  if (poses.size() != robot.bodies.size()) {
    throw std::invalid_argument(std::string(what) + ": expected " +
                                std::to_string(robot.bodies.size()) + " body poses, got " +
                                std::to_string(poses.size()));
  }
  if (body < 0 || body >= static_cast<int>(robot.bodies.size())) {
    throw std::invalid_argument(std::string(what) + ": body " + std::to_string(body) +
                                " out of range [0, " + std::to_string(robot.bodies.size()) + ")");
  }
  if (J.rows() != rows || J.cols() != robot.num_stages()) {
    throw std::invalid_argument(std::string(what) + ": expected a " + std::to_string(rows) + "×" +
                                std::to_string(robot.num_stages()) + " Jacobian, got " +
                                std::to_string(J.rows()) + "×" + std::to_string(J.cols()));
  }
}

// World axis and origin of arm joint i (its motion does not move its own axis).
void JointAxis(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses, int i,
               Eigen::Vector3d* axis, Eigen::Vector3d* origin) {
  const Eigen::Isometry3d frame = poses[i] * robot.joints[i].origin;
  *axis = frame.linear() * robot.joints[i].axis;
  *origin = frame.translation();
}

}  // namespace

void StagePointJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses,
                        int body, const Eigen::Vector3d& point, Eigen::Ref<Eigen::MatrixXd> J) {
  Check(robot, poses, body, 3, J, "StagePointJacobian");
  J.setZero();
  // Base: body-frame v_x, v_y translate everything; ω turns it about the base's vertical axis.
  const Eigen::Matrix3d& Rb = poses[0].linear();
  J.col(0) = Rb.col(0);
  J.col(1) = Rb.col(1);
  const Eigen::Vector3d r = point - poses[0].translation();
  J.col(2) = Eigen::Vector3d::UnitZ().cross(r);
  for (int i = 0; i < body; ++i) {
    Eigen::Vector3d a, o;
    JointAxis(robot, poses, i, &a, &o);
    J.col(3 + i) = robot.joints[i].type == JointType::kPrismatic ? a : a.cross(point - o);
  }
}

void StageAngularJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses,
                          int body, Eigen::Ref<Eigen::MatrixXd> J) {
  Check(robot, poses, body, 3, J, "StageAngularJacobian");
  J.setZero();
  J.col(2) = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < body; ++i) {
    if (robot.joints[i].type == JointType::kPrismatic) continue;
    Eigen::Vector3d a, o;
    JointAxis(robot, poses, i, &a, &o);
    J.col(3 + i) = a;
  }
}

void StageFrameJacobian(const RobotModel& robot, const std::vector<Eigen::Isometry3d>& poses,
                        int body, const Eigen::Isometry3d& frame, Eigen::Ref<Eigen::MatrixXd> J) {
  Check(robot, poses, body, 6, J, "StageFrameJacobian");
  StagePointJacobian(robot, poses, body, frame.translation(), J.topRows(3));
  StageAngularJacobian(robot, poses, body, J.bottomRows(3));
  // dθ is in the frame's axes: ω_frame = Rᵀ ω_world.
  J.bottomRows(3) = (frame.linear().transpose() * J.bottomRows(3)).eval();
}

}  // namespace spatialchain
