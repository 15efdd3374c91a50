#include "spatialchain/formulation/time_domain_residuals.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "spatialchain/formulation/whole_body_kinematics.h"
#include "spatialchain/ocp/so3.h"

namespace spatialchain {
namespace {

std::shared_ptr<const StateSpace> StateOf(int num_joints) {
  return std::make_shared<EuclideanSpace>(3 + num_joints);
}

struct ToolData final : ResidualData {
  ToolData(const RobotModel& robot, int nu)
      : ResidualData(6, 3 + robot.num_joints(), nu),
        kin(robot),
        jp(3, 3 + robot.num_joints()),
        jw(3, 3 + robot.num_joints()) {}
  WholeBodyKinematics kin;
  Eigen::MatrixXd jp, jw;
};

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

ToolPoseResidual::ToolPoseResidual(std::shared_ptr<const RobotModel> robot,
                                   const Eigen::Isometry3d& target, int nu)
    : ResidualModel(StateOf(robot ? robot->num_joints() : 0), 6, nu),
      robot_(std::move(robot)),
      target_p_(target.translation()),
      target_q_(Eigen::Quaterniond(target.rotation()).normalized()) {
  if (!robot_) throw std::invalid_argument("ToolPoseResidual: robot must be set");
  if (!target.matrix().allFinite()) {
    throw std::invalid_argument("ToolPoseResidual: target not finite");
  }
}

std::unique_ptr<ResidualData> ToolPoseResidual::CreateData() const {
  return std::make_unique<ToolData>(*robot_, nu());
}

void ToolPoseResidual::Calc(ResidualData* data, const ConstVectorRef& x,
                            const ConstVectorRef&) const {
  auto* d = static_cast<ToolData*>(data);
  d->kin.Update(x);
  const Eigen::Quaterniond r(d->kin.tool().rotation());
  d->r.head<3>() = d->kin.tool().translation() - target_p_;
  d->r.tail<3>() =
      r.w() * target_q_.vec() - target_q_.w() * r.vec() + target_q_.vec().cross(r.vec());
}

void ToolPoseResidual::CalcDiff(ResidualData* data, const ConstVectorRef& x,
                                const ConstVectorRef& u) const {
  auto* d = static_cast<ToolData*>(data);
  Calc(data, x, u);
  const int body = d->kin.num_bodies() - 1;
  d->kin.PointJacobian(body, d->kin.tool().translation(), d->jp);
  d->kin.AngularJacobian(body, d->jw);
  const Eigen::Quaterniond r(d->kin.tool().rotation());
  const Eigen::Quaterniond q = r.conjugate() * target_q_;
  // d e_r / d δθ (tool frame) = −½ (q_w I − [q_v]×), δθ = R_toolᵀ ω_world.
  const Eigen::Matrix3d de = -0.5 * (q.w() * Eigen::Matrix3d::Identity() - so3::Skew(q.vec()));
  d->Rx.topRows<3>() = d->jp;
  d->Rx.bottomRows<3>().noalias() = de * d->kin.tool().linear().transpose() * d->jw;
  d->Ru.setZero();
}

BasePoseResidual::BasePoseResidual(int num_joints, const Eigen::Vector3d& target,
                                   double path_heading, int nu)
    : ResidualModel(StateOf(num_joints), 3, nu), target_(target) {
  if (!target.allFinite() || !std::isfinite(path_heading)) {
    throw std::invalid_argument("BasePoseResidual: target and heading must be finite");
  }
  const double c = std::cos(path_heading), s = std::sin(path_heading);
  rt_ << c, s, -s, c;
}

void BasePoseResidual::Calc(ResidualData* data, const ConstVectorRef& x,
                            const ConstVectorRef&) const {
  data->r.head<2>() = rt_ * (x.head<2>() - target_.head<2>());
  data->r[2] = Wrap(x[2] - target_[2]);
}

void BasePoseResidual::CalcDiff(ResidualData* data, const ConstVectorRef& x,
                                const ConstVectorRef& u) const {
  Calc(data, x, u);
  data->Rx.setZero();
  data->Rx.topLeftCorner<2, 2>() = rt_;
  data->Rx(2, 2) = 1.0;
  data->Ru.setZero();
}

ArmPostureResidual::ArmPostureResidual(Eigen::VectorXd posture, int nu)
    : ResidualModel(StateOf(static_cast<int>(posture.size())), static_cast<int>(posture.size()),
                    nu),
      posture_(std::move(posture)) {
  if (!posture_.allFinite()) throw std::invalid_argument("ArmPostureResidual: posture not finite");
}

void ArmPostureResidual::Calc(ResidualData* data, const ConstVectorRef& x,
                              const ConstVectorRef&) const {
  data->r = x.tail(posture_.size()) - posture_;
}

void ArmPostureResidual::CalcDiff(ResidualData* data, const ConstVectorRef& x,
                                  const ConstVectorRef& u) const {
  Calc(data, x, u);
  data->Rx.setZero();
  data->Rx.rightCols(posture_.size()).setIdentity();
  data->Ru.setZero();
}

}  // namespace spatialchain
