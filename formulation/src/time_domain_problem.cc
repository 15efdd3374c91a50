#include "spatialchain/formulation/time_domain_problem.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "spatialchain/formulation/time_domain_residuals.h"

namespace spatialchain {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool Fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}

bool NonNegative(const Eigen::VectorXd& v) { return v.allFinite() && (v.array() >= 0.0).all(); }

const TimeDomainReference& ReferenceAt(const TimeDomainTask& task, int knot) {
  return task.references.size() == 1 ? task.references[0] : task.references[knot];
}

// Residual and scalar costs of knot `knot` (≥ 1) scaled by `dt`, for a stage with nu controls.
void AddStateCosts(const std::shared_ptr<const RobotModel>& robot, const TimeDomainTask& task,
                   int knot, double dt, int nu, std::vector<CostTerm>* costs,
                   std::vector<std::shared_ptr<const ScalarCostModel>>* scalars) {
  const int n = robot->num_joints();
  const TimeDomainWeights& w = task.weights;
  const TimeDomainReference& ref = ReferenceAt(task, knot);
  if (ref.tool && w.tool.size() == 6 && w.tool.any()) {
    costs->push_back(
        {"tool_pose", std::make_shared<ToolPoseResidual>(robot, *ref.tool, nu), dt * w.tool});
  }
  if (ref.base && w.base.any()) {
    costs->push_back({"base_pose",
                      std::make_shared<BasePoseResidual>(n, *ref.base, ref.path_heading, nu),
                      dt * Eigen::VectorXd(w.base)});
  }
  if (w.posture > 0.0) {
    costs->push_back({"arm_posture", std::make_shared<ArmPostureResidual>(task.posture, nu),
                      Eigen::VectorXd::Constant(n, dt * w.posture)});
  }
  if (task.barrier_spheres && task.distance_field) {
    SphereBarrierOptions o = task.sphere_barrier;
    o.weight = dt;
    scalars->push_back(std::make_shared<SphereBarrierCost>(robot, *task.barrier_spheres,
                                                           task.distance_field, o, nu));
  }
  if (task.joint_barrier) {
    JointLimitBarrierOptions o = *task.joint_barrier;
    o.weight = dt;
    scalars->push_back(std::make_shared<JointLimitBarrierCost>(*robot, o, nu));
  }
}

}  // namespace

bool TimeDomainTask::IsValid(const RobotModel& robot, std::string* why) const {
  const int n = robot.num_joints();
  if (dts.empty()) return Fail(why, "dts: the horizon needs at least one stage");
  for (std::size_t k = 0; k < dts.size(); ++k) {
    if (!(dts[k] > 0.0) || !std::isfinite(dts[k])) {
      return Fail(why, "dts[" + std::to_string(k) + "] must be finite and > 0, got " +
                           std::to_string(dts[k]));
    }
  }
  if (references.size() != 1 && references.size() != dts.size() + 1) {
    return Fail(why, "references: expected 1 or " + std::to_string(dts.size() + 1) +
                         " entries, got " + std::to_string(references.size()));
  }
  if (weights.tool.size() != 0 && (weights.tool.size() != 6 || !NonNegative(weights.tool))) {
    return Fail(why, "weights.tool: expected 6 finite weights >= 0, got " +
                         std::to_string(weights.tool.size()));
  }
  if (!NonNegative(weights.base)) return Fail(why, "weights.base must be finite and >= 0");
  if (!(weights.posture >= 0.0) || !std::isfinite(weights.posture)) {
    return Fail(why, "weights.posture must be finite and >= 0");
  }
  if (weights.control.size() != 0 &&
      (weights.control.size() != 3 + n || !NonNegative(weights.control))) {
    return Fail(why, "weights.control: expected " + std::to_string(3 + n) +
                         " finite weights >= 0, got " + std::to_string(weights.control.size()));
  }
  if (!(weights.slack > 0.0) || !std::isfinite(weights.slack)) {
    return Fail(why, "weights.slack must be finite and > 0");
  }
  if (weights.posture > 0.0 && (posture.size() != n || !posture.allFinite())) {
    return Fail(why, "posture: expected " + std::to_string(n) + " finite joint values, got " +
                         std::to_string(posture.size()));
  }
  if (!planes.empty() && !plane_spheres) return Fail(why, "planes given without plane_spheres");
  if (!std::isfinite(plane_margin)) return Fail(why, "plane_margin must be finite");
  if (barrier_spheres && !distance_field) {
    return Fail(why, "barrier_spheres given without a distance_field");
  }
  if (barrier_spheres && !sphere_barrier.IsValid(why)) return false;
  if (joint_barrier && !joint_barrier->IsValid(why)) return false;
  for (const TimeDomainReference& r : references) {
    if (r.tool && !r.tool->matrix().allFinite()) return Fail(why, "a tool reference is not finite");
    if (r.base && !r.base->allFinite()) return Fail(why, "a base reference is not finite");
    if (!std::isfinite(r.path_heading)) return Fail(why, "a path heading is not finite");
  }
  return true;
}

std::vector<double> NonUniformHorizon(int first_count, double first_dt, int rest_count,
                                      double rest_dt) {
  if (first_count < 0 || rest_count < 0) {
    throw std::invalid_argument("NonUniformHorizon: counts must be >= 0");
  }
  std::vector<double> dts(first_count, first_dt);
  dts.insert(dts.end(), rest_count, rest_dt);
  return dts;
}

Eigen::VectorXd TimeDomainState(const ChainConfiguration& config) {
  Eigen::VectorXd s(3 + config.q.size());
  s << config.x, config.y, config.yaw, config.q;
  return s;
}

ChainConfiguration TimeDomainConfiguration(const ConstVectorRef& state) {
  if (state.size() < 3) throw std::invalid_argument("TimeDomainConfiguration: state too short");
  ChainConfiguration c;
  c.x = state[0];
  c.y = state[1];
  c.yaw = state[2];
  c.q = state.tail(state.size() - 3);
  return c;
}

StagewiseProblem BuildTimeDomainProblem(std::shared_ptr<const RobotModel> robot,
                                        const Eigen::VectorXd& x0, const TimeDomainTask& task) {
  if (!robot) throw std::invalid_argument("BuildTimeDomainProblem: robot must be set");
  std::string why;
  if (!task.IsValid(*robot, &why)) throw std::invalid_argument("BuildTimeDomainProblem: " + why);
  const int n = robot->num_joints(), nq = 3 + n, ns = task.slack ? 1 : 0, nu = nq + ns;
  if (x0.size() != nq || !x0.allFinite()) {
    std::ostringstream os;
    os << "BuildTimeDomainProblem: x0 must have " << nq << " finite entries, got " << x0.size();
    throw std::invalid_argument(os.str());
  }
  Eigen::VectorXd lo(nu), hi(nu), control_w(nu);
  const BaseLimits& bl = robot->base_limits;
  hi.head<3>() << bl.vx, bl.vy, bl.wz;
  for (int j = 0; j < n; ++j) hi[3 + j] = robot->joints[j].velocity;
  lo.head(nq) = -hi.head(nq);
  if (ns) {
    lo[nq] = 0.0;
    hi[nq] = kInf;
  }
  control_w.head(nq) =
      task.weights.control.size() ? task.weights.control : Eigen::VectorXd::Constant(nq, 1e-3);
  if (ns) control_w[nq] = task.weights.slack;

  std::shared_ptr<const SpherePlaneConstraint> planes;
  if (task.plane_spheres && !task.planes.empty()) {
    planes = std::make_shared<SpherePlaneConstraint>(robot, *task.plane_spheres, task.planes,
                                                     task.plane_margin, nu, ns ? nq : -1);
  }
  const int horizon = static_cast<int>(task.dts.size());
  std::vector<StageModel> stages(horizon);
  for (int k = 0; k < horizon; ++k) {
    StageModel& s = stages[k];
    const double dt = task.dts[k];
    s.name = "t" + std::to_string(k);
    auto f = std::make_shared<BaseArmPropagation>(n, dt, task.integrator, ns);
    s.dynamics = f;
    Eigen::VectorXd w = dt * control_w;
    if (ns) w[nq] = task.weights.slack;  // a price per violation, not per second
    s.costs.push_back({"control",
                       std::make_shared<ControlResidual>(f->state_ptr(), Eigen::VectorXd::Zero(nu)),
                       w});
    if (k >= 1) AddStateCosts(robot, task, k, task.dts[k - 1], nu, &s.costs, &s.scalar_costs);
    if (planes) s.constraints.push_back(std::make_shared<PropagatedConstraint>(f, planes));
    s.u_lower = lo;
    s.u_upper = hi;
  }
  TerminalModel terminal;
  AddStateCosts(robot, task, horizon, task.dts.back(), 0, &terminal.costs, &terminal.scalar_costs);
  return StagewiseProblem(x0, std::move(stages), std::move(terminal));
}

Eigen::VectorXd ShiftControls(const StagewiseProblem& problem, const std::vector<double>& dts,
                              const Eigen::VectorXd& us, double shift_s) {
  const int n = problem.num_stages();
  if (static_cast<int>(dts.size()) != n || us.size() != problem.nu_total()) {
    throw std::invalid_argument("ShiftControls: expected " + std::to_string(n) + " dts and " +
                                std::to_string(problem.nu_total()) + " controls, got " +
                                std::to_string(dts.size()) + " and " + std::to_string(us.size()));
  }
  Eigen::VectorXd out(us.size());
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    // Old stage containing t_k + shift (the last one beyond the horizon).
    double start = 0.0;
    int j = 0;
    while (j + 1 < n && start + dts[j] <= t + shift_s + 1e-12) start += dts[j++];
    out.segment(problem.control_offset(k), problem.nu(k)) =
        us.segment(problem.control_offset(j), problem.nu(j));
    t += dts[k];
  }
  return out;
}

}  // namespace spatialchain
