// Stage residuals of the time-domain MPC problems on the state s = (x, y, yaw, q) (see
// time_domain_dynamics.h). Controls are not used (nu is only the stage's control size); control
// effort is the generic ControlResidual.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/ocp/models.h"

namespace spatialchain {

// Tool (tip) pose tracking: r = [p − p̂ ; e_r] with the quaternion error of PoseResidual
// (spatial_chain.h): e_r = r_w r̂_v − r̂_w r_v + r̂_v × r_v, r the tool quaternion. Size 6.
class ToolPoseResidual final : public ResidualModel {
 public:
  ToolPoseResidual(std::shared_ptr<const RobotModel> robot, const Eigen::Isometry3d& target,
                   int nu);
  std::string name() const override { return "tool_pose"; }
  std::unique_ptr<ResidualData> CreateData() const override;
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  std::shared_ptr<const RobotModel> robot_;
  Eigen::Vector3d target_p_;
  Eigen::Quaterniond target_q_;
};

// Planar base pose tracking against (x̂, ŷ, ψ̂) along a path heading θ:
//   r = [lag, contour, yaw] = [R(θ)ᵀ (p − p̂) ; wrap(ψ − ψ̂)],
// lag along the path, contour across it (θ = 0: plain x/y errors). wrap maps into (−π, π].
class BasePoseResidual final : public ResidualModel {
 public:
  BasePoseResidual(int num_joints, const Eigen::Vector3d& target, double path_heading, int nu);
  std::string name() const override { return "base_pose"; }
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::Vector3d target_;
  Eigen::Matrix2d rt_;  // R(θ)ᵀ
};

// Arm posture: r = q − q̂ (size n).
class ArmPostureResidual final : public ResidualModel {
 public:
  ArmPostureResidual(Eigen::VectorXd posture, int nu);
  std::string name() const override { return "arm_posture"; }
  void Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ResidualData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::VectorXd posture_;
};

}  // namespace spatialchain
