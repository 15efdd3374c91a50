#include "spatialchain/formulation/spatial_chain.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/ocp/so3.h"

namespace spatialchain {

// ------------------------------------------------------------------------------ propagation
JointPropagation::JointPropagation(const Eigen::Isometry3d& fixed, const Eigen::Vector3d& axis,
                                   bool prismatic, double dt)
    : DynamicsModel(PoseSpaceInstance(), PoseSpaceInstance(), 1),
      fixed_(fixed),
      axis_(axis.normalized()),
      prismatic_(prismatic),
      dt_(dt) {
  if (!(axis.norm() > 1e-12)) throw std::invalid_argument("JointPropagation: zero axis");
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("JointPropagation: dt must be finite and > 0");
  }
}

void JointPropagation::Set(const Eigen::Isometry3d& fixed, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("JointPropagation: dt must be finite and > 0");
  }
  fixed_ = fixed;
  dt_ = dt;
}

void JointPropagation::Calc(DynamicsData* data, const ConstVectorRef& x,
                            const ConstVectorRef& u) const {
  const Eigen::Quaterniond q(x[6], x[3], x[4], x[5]);
  const double s = u[0] * dt_;
  Eigen::Vector3d c = fixed_.translation();
  Eigen::Quaterniond qn = q * Eigen::Quaterniond(fixed_.linear());
  if (prismatic_) {
    c.noalias() += fixed_.linear() * (s * axis_);
  } else {
    qn = qn * Eigen::Quaterniond(Eigen::AngleAxisd(s, axis_));
  }
  qn.normalize();
  data->xnext.head<3>() = x.head<3>() + q.toRotationMatrix() * c;
  data->xnext.tail<4>() = qn.coeffs();
}

void JointPropagation::CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                                const ConstVectorRef& u) const {
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
  const double s = u[0] * dt_;
  Eigen::Vector3d c = fixed_.translation();
  Eigen::Matrix3d Rm = fixed_.linear();
  if (prismatic_) {
    c.noalias() += fixed_.linear() * (s * axis_);
  } else {
    Rm = Rm * Eigen::AngleAxisd(s, axis_).toRotationMatrix();
  }
  data->Fx.setZero();
  data->Fx.topLeftCorner<3, 3>().setIdentity();
  data->Fx.topRightCorner<3, 3>() = -R * so3::Skew(c);
  data->Fx.bottomRightCorner<3, 3>() = Rm.transpose();
  data->Fu.setZero();
  if (prismatic_) {
    data->Fu.topRows<3>() = R * fixed_.linear() * axis_ * dt_;
  } else {
    data->Fu.bottomRows<3>() = axis_ * dt_;
  }
}

// ------------------------------------------------------------------------------ pose residual
const char* PoseComponentsName(PoseComponents c) {
  switch (c) {
    case PoseComponents::kPosition:
      return "position";
    case PoseComponents::kOrientation:
      return "orientation";
    case PoseComponents::kBoth:
      return "pose";
  }
  return "?";
}

namespace {
int ResidualSize(PoseComponents c) { return c == PoseComponents::kBoth ? 6 : 3; }
}  // namespace

PoseResidual::PoseResidual(const Eigen::Isometry3d& target, PoseComponents components, int nu,
                           const Eigen::Isometry3d& offset)
    : ResidualModel(PoseSpaceInstance(), ResidualSize(components), nu),
      target_p_(target.translation()),
      target_q_(Eigen::Quaterniond(target.rotation()).normalized()),
      components_(components),
      offset_(offset) {
  if (!target.matrix().allFinite()) throw std::invalid_argument("PoseResidual: target not finite");
}

void PoseResidual::set_target(const Eigen::Isometry3d& target) {
  if (!target.matrix().allFinite()) throw std::invalid_argument("PoseResidual: target not finite");
  target_p_ = target.translation();
  target_q_ = Eigen::Quaterniond(target.rotation()).normalized();
}

std::string PoseResidual::name() const { return PoseComponentsName(components_); }

void PoseResidual::Calc(ResidualData* data, const ConstVectorRef& x, const ConstVectorRef&) const {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
  int row = 0;
  if (components_ != PoseComponents::kOrientation) {
    data->r.head<3>() = x.head<3>() + q * offset_.translation() - target_p_;
    row = 3;
  }
  if (components_ != PoseComponents::kPosition) {
    const Eigen::Quaterniond r = q * Eigen::Quaterniond(offset_.linear());
    // e_r = r_w r̂_v − r̂_w r_v + r̂_v × r_v.
    data->r.segment<3>(row) =
        r.w() * target_q_.vec() - target_q_.w() * r.vec() + target_q_.vec().cross(r.vec());
  }
}

void PoseResidual::CalcDiff(ResidualData* data, const ConstVectorRef& x,
                            const ConstVectorRef&) const {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
  data->Rx.setZero();
  data->Ru.setZero();
  int row = 0;
  if (components_ != PoseComponents::kOrientation) {
    data->Rx.block<3, 3>(0, 0).setIdentity();
    data->Rx.block<3, 3>(0, 3) = -q.toRotationMatrix() * so3::Skew(offset_.translation());
    row = 3;
  }
  if (components_ != PoseComponents::kPosition) {
    const Eigen::Quaterniond r = q * Eigen::Quaterniond(offset_.linear());
    const Eigen::Quaterniond d = r.conjugate() * target_q_;
    // d e_r / d δθ_r = −½ (d_w I − [d_v]×); δθ_r = R_offsetᵀ δθ.
    const Eigen::Matrix3d de = -0.5 * (d.w() * Eigen::Matrix3d::Identity() - so3::Skew(d.vec()));
    data->Rx.block<3, 3>(row, 3) = de * offset_.linear().transpose();
  }
}

// ------------------------------------------------------------------------------ half-space
HalfSpaceConstraint::HalfSpaceConstraint(const Eigen::Vector3d& normal, double offset,
                                         const Eigen::Vector3d& point, int nu, std::string label)
    : ConstraintModel(PoseSpaceInstance(), 1, nu),
      normal_(normal),
      offset_(offset),
      point_(point),
      label_(std::move(label)) {
  if (!(normal.norm() > 0.0) || !normal.allFinite() || !std::isfinite(offset) ||
      !point.allFinite()) {
    throw std::invalid_argument("HalfSpaceConstraint: normal must be non-zero and all finite");
  }
}

void HalfSpaceConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                               const ConstVectorRef&) const {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized();
  data->c[0] = normal_.dot(x.head<3>() + q * point_) - offset_;
}

void HalfSpaceConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                                   const ConstVectorRef&) const {
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
  data->Cx.block<1, 3>(0, 0) = normal_.transpose();
  data->Cx.block<1, 3>(0, 3) = -normal_.transpose() * R * so3::Skew(point_);
  data->Cu.setZero();
}

// ------------------------------------------------------------------------------ problem
int ChainConstraintNu(const RobotModel& robot, int knot) {
  return knot < robot.num_stages() ? 1 : 0;
}

void ChainControlBounds(const RobotModel& robot, const ChainConfiguration& measured, double dt,
                        Eigen::VectorXd* lower, Eigen::VectorXd* upper) {
  const int n = robot.num_stages();
  lower->resize(n);
  upper->resize(n);
  const BaseLimits& b = robot.base_limits;
  *lower << -b.vx, -b.vy, -b.wz, Eigen::VectorXd::Zero(robot.num_joints());
  *upper << b.vx, b.vy, b.wz, Eigen::VectorXd::Zero(robot.num_joints());
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    double lo = -j.velocity, hi = j.velocity;
    if (j.type != JointType::kContinuous) {
      lo = std::max(lo, (j.lower - measured.q[i]) / dt);
      hi = std::min(hi, (j.upper - measured.q[i]) / dt);
      if (lo > hi) {  // beyond a limit: move back as fast as allowed
        if (measured.q[i] > j.upper) {
          hi = lo = -j.velocity;
        } else {
          lo = hi = j.velocity;
        }
      }
    }
    (*lower)[3 + i] = lo;
    (*upper)[3 + i] = hi;
  }
}

PoseVector ChainInitialKnot(const RobotModel& robot, const ChainConfiguration& measured) {
  return ToPoseVector(BasePose(robot, measured.x, measured.y, measured.yaw));
}

bool SpatialChainTask::IsValid(const RobotModel& robot, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const int n = robot.num_stages();
  if (!(dt > 0.0) || !std::isfinite(dt)) return fail("dt must be finite and > 0");
  if (static_cast<int>(knot_targets.size()) > n + 1) {
    return fail("knot_targets: expected at most " + std::to_string(n + 1) + " entries, got " +
                std::to_string(knot_targets.size()));
  }
  auto check_target = [&](const PoseTarget& t, const std::string& where) {
    const int expected = t.components == PoseComponents::kBoth ? 6 : 3;
    if (t.weights.size() != expected) {
      return fail(where + ": expected " + std::to_string(expected) + " weights, got " +
                  std::to_string(t.weights.size()));
    }
    if (!t.weights.allFinite() || (t.weights.array() < 0).any()) {
      return fail(where + ": weights must be finite and >= 0");
    }
    if (!t.pose.matrix().allFinite()) return fail(where + ": pose is not finite");
    return true;
  };
  for (std::size_t k = 0; k < knot_targets.size(); ++k) {
    if (!knot_targets[k]) continue;
    if (k == 0) return fail("knot_targets[0]: knot 0 is the measured base pose, it has no cost");
    if (!check_target(*knot_targets[k], "knot_targets[" + std::to_string(k) + "]")) return false;
  }
  if (tool_target && !check_target(*tool_target, "tool_target")) return false;
  if (control_reference.size() != 0 && control_reference.size() != n) {
    return fail("control_reference: expected " + std::to_string(n) + " entries, got " +
                std::to_string(control_reference.size()));
  }
  if (control_weights.size() != 0 && control_weights.size() != n) {
    return fail("control_weights: expected " + std::to_string(n) + " entries, got " +
                std::to_string(control_weights.size()));
  }
  if (!control_reference.allFinite()) return fail("control_reference is not finite");
  if (!control_weights.allFinite() || (control_weights.array() < 0).any()) {
    return fail("control_weights must be finite and >= 0");
  }
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    const auto& c = constraints[i];
    const std::string where = "constraints[" + std::to_string(i) + "]";
    if (!c.constraint) return fail(where + ": null constraint");
    if (c.knot < 1 || c.knot > n) {
      return fail(where + ": knot " + std::to_string(c.knot) + " out of range [1, " +
                  std::to_string(n) + "]");
    }
    if (c.constraint->nu() != ChainConstraintNu(robot, c.knot)) {
      return fail(where + " (" + c.constraint->name() + "): expected nu = " +
                  std::to_string(ChainConstraintNu(robot, c.knot)) + " for knot " +
                  std::to_string(c.knot) + ", got " + std::to_string(c.constraint->nu()));
    }
  }
  return true;
}

struct SpatialChainProblem::Models {
  std::vector<std::shared_ptr<JointPropagation>> propagation;  // per stage
  std::vector<std::shared_ptr<ControlResidual>> control;       // per stage: its cost term 0
  // Per knot 0 … N (null: no target): cost term 1 of stage k, or the terminal's term 0.
  std::vector<std::shared_ptr<PoseResidual>> knot;
  std::shared_ptr<PoseResidual> tool;                               // the terminal's last term
  std::vector<std::pair<int, const ConstraintModel*>> constraints;  // task.constraints
};

namespace {

Eigen::Isometry3d StageFixed(const RobotModel& robot, const ChainConfiguration& measured, int k) {
  const ChainJoint& j = robot.joints[k - 3];
  return j.origin * JointMotion(j, measured.q[k - 3]);
}

std::shared_ptr<JointPropagation> MakePropagation(const RobotModel& robot,
                                                  const ChainConfiguration& measured, int k,
                                                  double dt) {
  if (k < 3) {
    const Eigen::Vector3d axis = k == 0   ? Eigen::Vector3d::UnitX()
                                 : k == 1 ? Eigen::Vector3d::UnitY()
                                          : Eigen::Vector3d::UnitZ();
    return std::make_shared<JointPropagation>(Eigen::Isometry3d::Identity(), axis, k < 2, dt);
  }
  const ChainJoint& j = robot.joints[k - 3];
  return std::make_shared<JointPropagation>(StageFixed(robot, measured, k), j.axis,
                                            j.type == JointType::kPrismatic, dt);
}

// The problem of one tick; *models (optional) gets the models an update writes into.
StagewiseProblem BuildChainProblem(const RobotModel& robot, const ChainConfiguration& measured,
                                   const SpatialChainTask& task, SpatialChainProblem::Models* m) {
  measured.Validate(robot);
  std::string why;
  if (!task.IsValid(robot, &why)) throw std::invalid_argument("SpatialChainTask: " + why);
  const int n = robot.num_stages();
  const auto space = PoseSpaceInstance();
  Eigen::VectorXd lo, hi;
  ChainControlBounds(robot, measured, task.dt, &lo, &hi);
  const std::vector<std::string> names = robot.StageNames();
  SpatialChainProblem::Models models;
  models.knot.resize(n + 1);

  std::vector<StageModel> stages(n);
  for (int k = 0; k < n; ++k) {
    StageModel& s = stages[k];
    s.name = names[k];
    models.propagation.push_back(MakePropagation(robot, measured, k, task.dt));
    s.dynamics = models.propagation.back();
    const double uref = task.control_reference.size() ? task.control_reference[k] : 0.0;
    const double w = task.control_weights.size() ? task.control_weights[k] : 1e-3;
    models.control.push_back(
        std::make_shared<ControlResidual>(space, Eigen::VectorXd::Constant(1, uref)));
    s.costs.push_back({"control", models.control.back(), Eigen::VectorXd::Constant(1, w)});
    if (k >= 1 && k < static_cast<int>(task.knot_targets.size()) && task.knot_targets[k]) {
      const PoseTarget& t = *task.knot_targets[k];
      models.knot[k] = std::make_shared<PoseResidual>(t.pose, t.components, 1);
      s.costs.push_back({"track_" + names[k - 1], models.knot[k], t.weights});
    }
    s.u_lower = lo.segment(k, 1);
    s.u_upper = hi.segment(k, 1);
  }
  TerminalModel terminal;
  if (n < static_cast<int>(task.knot_targets.size()) && task.knot_targets[n]) {
    const PoseTarget& t = *task.knot_targets[n];
    models.knot[n] = std::make_shared<PoseResidual>(t.pose, t.components, 0);
    terminal.costs.push_back({"track_" + names[n - 1], models.knot[n], t.weights});
  }
  if (task.tool_target) {
    const PoseTarget& t = *task.tool_target;
    models.tool = std::make_shared<PoseResidual>(t.pose, t.components, 0, robot.tool);
    terminal.costs.push_back({"tool", models.tool, t.weights});
  }
  for (const auto& c : task.constraints) {
    if (c.knot < n) {
      stages[c.knot].constraints.push_back(c.constraint);
    } else {
      terminal.constraints.push_back(c.constraint);
    }
    models.constraints.emplace_back(c.knot, c.constraint.get());
  }
  if (m) *m = std::move(models);
  return StagewiseProblem(ChainInitialKnot(robot, measured), std::move(stages),
                          std::move(terminal));
}

// The target's residual exists exactly when the target does, with its components.
bool SameTarget(const std::optional<PoseTarget>& t, const std::shared_ptr<PoseResidual>& r) {
  return t ? r && r->components() == t->components : !r;
}

}  // namespace

StagewiseProblem BuildSpatialChainProblem(const RobotModel& robot,
                                          const ChainConfiguration& measured,
                                          const SpatialChainTask& task) {
  return BuildChainProblem(robot, measured, task, nullptr);
}

SpatialChainProblem::SpatialChainProblem(const RobotModel& robot,
                                         const ChainConfiguration& measured,
                                         const SpatialChainTask& task)
    : SpatialChainProblem(robot, measured, task, std::make_shared<Models>()) {}

SpatialChainProblem::SpatialChainProblem(const RobotModel& robot,
                                         const ChainConfiguration& measured,
                                         const SpatialChainTask& task,
                                         std::shared_ptr<Models> models)
    : robot_(robot),
      models_(std::move(models)),
      problem_(BuildChainProblem(robot, measured, task, models_.get())) {}

bool SpatialChainProblem::Fits(const SpatialChainTask& task) const {
  const Models& m = *models_;
  const int n = robot_.num_stages();
  if (static_cast<int>(task.knot_targets.size()) > n + 1) return false;
  static const std::optional<PoseTarget> kNone;
  for (int k = 0; k <= n; ++k) {
    const bool has = k < static_cast<int>(task.knot_targets.size());
    if (!SameTarget(has ? task.knot_targets[k] : kNone, m.knot[k])) return false;
  }
  if (!SameTarget(task.tool_target, m.tool)) return false;
  if (task.constraints.size() != m.constraints.size()) return false;
  for (std::size_t i = 0; i < task.constraints.size(); ++i) {
    if (task.constraints[i].knot != m.constraints[i].first ||
        task.constraints[i].constraint.get() != m.constraints[i].second) {
      return false;
    }
  }
  return true;
}

void SpatialChainProblem::Update(const ChainConfiguration& measured, const SpatialChainTask& task) {
  measured.Validate(robot_);
  std::string why;
  if (!task.IsValid(robot_, &why)) throw std::invalid_argument("SpatialChainTask: " + why);
  if (!Fits(task)) {
    throw std::invalid_argument("SpatialChainProblem::Update: the task's structure differs");
  }
  const Models& m = *models_;
  const int n = robot_.num_stages();
  ChainControlBounds(robot_, measured, task.dt, &lo_, &hi_);
  for (int k = 0; k < n; ++k) {
    m.propagation[k]->Set(k < 3 ? Eigen::Isometry3d::Identity() : StageFixed(robot_, measured, k),
                          task.dt);
    const Eigen::Matrix<double, 1, 1> uref(task.control_reference.size() ? task.control_reference[k]
                                                                         : 0.0);
    const Eigen::Matrix<double, 1, 1> w(task.control_weights.size() ? task.control_weights[k]
                                                                    : 1e-3);
    m.control[k]->set_reference(uref);
    problem_.SetCostWeights(k, 0, w);
    if (m.knot[k]) {
      m.knot[k]->set_target(task.knot_targets[k]->pose);
      problem_.SetCostWeights(k, 1, task.knot_targets[k]->weights);
    }
    problem_.SetControlBounds(k, lo_.segment(k, 1), hi_.segment(k, 1));
  }
  int term = 0;
  if (m.knot[n]) {
    m.knot[n]->set_target(task.knot_targets[n]->pose);
    problem_.SetCostWeights(n, term++, task.knot_targets[n]->weights);
  }
  if (m.tool) {
    m.tool->set_target(task.tool_target->pose);
    problem_.SetCostWeights(n, term, task.tool_target->weights);
  }
  problem_.set_x0(ChainInitialKnot(robot_, measured));
}

}  // namespace spatialchain
