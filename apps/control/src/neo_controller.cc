#include "spatialchain/control/neo_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/manipulability.h"
#include "spatialchain/formulation/stage_jacobian.h"
#include "spatialchain/solvers/goldfarb_idnani.h"

namespace spatialchain {
namespace {

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

SolveStatus ToSolveStatus(QpStatus s) {
  switch (s) {
    case QpStatus::kSolved:
      return SolveStatus::kSolved;
    case QpStatus::kInfeasible:
      return SolveStatus::kInfeasible;
    case QpStatus::kMaxIterations:
      return SolveStatus::kIterationLimit;
    case QpStatus::kInvalidInput:
      return SolveStatus::kInvalidInput;
    case QpStatus::kNonConvex:
      break;
  }
  return SolveStatus::kNumericalFailure;
}

}  // namespace

bool NeoOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(gain)) return fail("gain must be finite and > 0, got " + std::to_string(gain));
  if (!(arrived >= 0.0)) return fail("arrived must be >= 0, got " + std::to_string(arrived));
  if (!positive(control_weight)) {
    return fail("control_weight must be finite and > 0, got " + std::to_string(control_weight));
  }
  if (!positive(error_floor)) {
    return fail("error_floor must be finite and > 0, got " + std::to_string(error_floor));
  }
  if (!positive(slack_bound)) {
    return fail("slack_bound must be finite and > 0, got " + std::to_string(slack_bound));
  }
  if (!(manipulability_weight >= 0.0) || !std::isfinite(manipulability_weight)) {
    return fail("manipulability_weight must be finite and >= 0, got " +
                std::to_string(manipulability_weight));
  }
  if (!dampers.IsValid(why)) return false;
  if (!(joint_stop >= 0.0) || !(joint_influence > joint_stop) || !std::isfinite(joint_influence)) {
    return fail("joint dampers: expected 0 <= stop < influence < inf, got stop " +
                std::to_string(joint_stop) + ", influence " + std::to_string(joint_influence));
  }
  if (!positive(joint_gain)) {
    return fail("joint_gain must be finite and > 0, got " + std::to_string(joint_gain));
  }
  if (max_iterations < 1) {
    return fail("max_iterations must be >= 1, got " + std::to_string(max_iterations));
  }
  return true;
}

struct NeoController::Impl {
  const RobotModel& robot;
  NeoOptions options;
  double resolution;
  VelocityDampers dampers;
  GoldfarbIdnaniSolver solver;
  QpOptions qp_options;
  QpProblem qp;
  QpResult result;
  ReferenceTracker tracker;
  Eigen::VectorXd posture;
  double start_yaw = 0.0;
  KdTreeCloud tree;
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  Eigen::MatrixXd task_jacobian;  // ns × nu
  Eigen::VectorXd error;          // ns
  Eigen::VectorXd manipulability_gradient;
  int capacity = 0;  // damper rows in qp.A_in (unused ones are zero rows, dropped by the solver)
  // The last solution's active set by meaning, for the next warm start.
  struct ActiveDamper {
    int shape;
    Eigen::Vector3d point;
  };
  std::vector<int> active_equalities, active_bounds;  // bound: j (lower) or nx + j (upper)
  std::vector<ActiveDamper> active_dampers;
  std::vector<int> warm;
  bool warm_started = false;
  int active_rows = 0;

  Impl(const RobotModel& r, const NeoOptions& o, double res)
      : robot(r), options(o), resolution(res), dampers(r, o.dampers) {
    qp_options.max_iterations = o.max_iterations;
    qp_options.warm_start = o.warm_start;
  }
  int nu() const { return robot.num_stages(); }

  void TaskRows(const Task& task, const Observation& obs, ControlCommand* cmd);
  void BuildQp(double error_sum);
  void VelocityBounds(const ChainConfiguration& measured);
  void WarmSet();
  void KeepActiveSet();
};

NeoController::NeoController(const RobotModel& robot, const ControllerSettings& settings,
                             const PerceptionSettings& perception, const NeoOptions& options)
    : Controller(robot, settings.dt) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("neo: " + why);
  if (!perception.IsValid(&why)) throw std::invalid_argument("perception: " + why);
  impl_ = std::make_unique<Impl>(robot, options, perception.resolution);
}

NeoController::~NeoController() = default;
const NeoOptions& NeoController::options() const { return impl_->options; }
const VelocityDampers& NeoController::dampers() const { return impl_->dampers; }
const Eigen::VectorXd& NeoController::last_solution() const { return impl_->result.x; }
int NeoController::last_active_rows() const { return impl_->active_rows; }
bool NeoController::last_warm_started() const { return impl_->warm_started; }

void NeoController::DoReset(const Task& task, const ChainConfiguration& start) {
  Impl& m = *impl_;
  ForwardKinematics(robot(), start, &m.bodies, &m.tool);
  m.tracker = ReferenceTracker(
      task, task.base_task() ? Eigen::Vector3d(start.x, start.y, 0.0) : m.tool.translation());
  m.posture = start.q;
  m.start_yaw = start.yaw;
  m.active_equalities.clear();
  m.active_bounds.clear();
  m.active_dampers.clear();
}

// The servo task of this tick: J u = error (world base rates and posture, or the tool pose in
// the toolkit's tangent [dp world; dθ tool axes]).
void NeoController::Impl::TaskRows(const Task& task, const Observation& obs, ControlCommand* cmd) {
  const ChainConfiguration& c = obs.measured;
  const int n = robot.num_joints();
  if (task.base_task()) {
    const TrackingTarget t = tracker.Next(Eigen::Vector3d(c.x, c.y, 0.0), obs.stage, 0.0);
    cmd->carrot = *t.base_xy;
    task_jacobian.setZero(3 + n, nu());
    error.resize(3 + n);
    const double cy = std::cos(c.yaw), sy = std::sin(c.yaw);
    task_jacobian.topLeftCorner<3, 3>() << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
    task_jacobian.bottomRightCorner(n, n).setIdentity();
    error.head<2>() = *t.base_xy - Eigen::Vector2d(c.x, c.y);
    error[2] = WrapAngle(start_yaw - c.yaw);
    for (int i = 0; i < n; ++i) {
      const double d = posture[i] - c.q[i];
      error[3 + i] = robot.joints[i].type == JointType::kContinuous ? WrapAngle(d) : d;
    }
    return;
  }
  const TrackingTarget t = tracker.Next(tool.translation(), obs.stage, 0.0);
  const Eigen::Isometry3d& goal = *t.tool_pose;
  cmd->tool_carrot = goal.translation();
  task_jacobian.resize(6, nu());
  StageFrameJacobian(robot, bodies, n, tool, task_jacobian);
  const Eigen::AngleAxisd r(tool.linear().transpose() * goal.linear());
  error.resize(6);
  error << goal.translation() - tool.translation(), r.angle() * r.axis();
}

// Velocity limits, tightened by the joint-limit dampers: within `influence` of a limit the
// joint may approach it at most at gain · (distance − stop) / (influence − stop).
void NeoController::Impl::VelocityBounds(const ChainConfiguration& c) {
  const int nx = static_cast<int>(qp.c.size());
  const BaseLimits& b = robot.base_limits;
  qp.lower.resize(nx);
  qp.upper.resize(nx);
  qp.upper.head<3>() << b.vx, b.vy, b.wz;
  const double pi = options.joint_influence, ps = options.joint_stop, k = options.joint_gain;
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    qp.upper[3 + i] = j.velocity;
    qp.lower[3 + i] = -j.velocity;
    if (std::isfinite(j.lower) && c.q[i] - j.lower <= pi) {
      qp.lower[3 + i] = std::max(qp.lower[3 + i], -k * (c.q[i] - j.lower - ps) / (pi - ps));
    }
    if (std::isfinite(j.upper) && j.upper - c.q[i] <= pi) {
      qp.upper[3 + i] = std::min(qp.upper[3 + i], k * (j.upper - c.q[i] - ps) / (pi - ps));
    }
  }
  qp.lower.head<3>() = -qp.upper.head<3>();
  qp.lower.tail(nx - nu()).setConstant(-options.slack_bound);
  qp.upper.tail(nx - nu()).setConstant(options.slack_bound);
}

void NeoController::Impl::BuildQp(double error_sum) {
  const int ns = static_cast<int>(error.size()), nx = nu() + ns;
  const double e = std::max(error_sum, options.error_floor);
  qp.Q.setZero(nx, nx);
  qp.Q.diagonal().head(nu()).setConstant(options.control_weight);
  qp.Q.diagonal().tail(ns).setConstant(1.0 / e);
  qp.c.setZero(nx);
  if (options.manipulability_weight > 0.0 && robot.num_joints() > 0) {
    qp.c.segment(3, robot.num_joints()) = -options.manipulability_weight * manipulability_gradient;
  }
  qp.A_eq.resize(ns, nx);
  qp.A_eq << task_jacobian, Eigen::MatrixXd::Identity(ns, ns);
  qp.b_eq = options.gain * error;
  // Damper rows; the QP keeps `capacity` rows (zero rows beyond this tick's are dropped by the
  // solver), so the matrix is not reallocated every tick.
  const int rows = dampers.rows();
  if (rows > capacity || qp.A_in.cols() != nx) {
    capacity = std::max(rows, std::max(64, 2 * capacity));
    qp.A_in.resize(capacity, nx);
    qp.b_in.resize(capacity);
  }
  qp.A_in.setZero();
  qp.b_in.setOnes();
  qp.A_in.topLeftCorner(rows, nu()) = dampers.A().topRows(rows);
  qp.b_in.head(rows) = dampers.b().head(rows);
}

// The last active set, renumbered for this tick's QP.
void NeoController::Impl::WarmSet() {
  warm.clear();
  const int ns = static_cast<int>(error.size()), nx = nu() + ns;
  for (int i : active_equalities) {
    if (i < ns) warm.push_back(i);
  }
  const double match = 0.5 * resolution;
  for (const ActiveDamper& a : active_dampers) {
    int best = -1;
    double best_d = match;
    for (int r = 0; r < dampers.rows(); ++r) {
      const DamperRow& row = dampers.info()[r];
      if (row.shape != a.shape) continue;
      const double d = (row.point_xyz - a.point).norm();
      if (d <= best_d) {
        best_d = d;
        best = r;
      }
    }
    if (best >= 0 && std::find(warm.begin(), warm.end(), ns + best) == warm.end()) {
      warm.push_back(ns + best);
    }
  }
  for (int j : active_bounds) {
    if (j < 2 * nx) warm.push_back(ns + capacity + j);
  }
}

void NeoController::Impl::KeepActiveSet() {
  active_equalities.clear();
  active_bounds.clear();
  active_dampers.clear();
  const int ns = static_cast<int>(error.size());
  for (int i : result.active_set) {
    if (i < ns) {
      active_equalities.push_back(i);
    } else if (i < ns + dampers.rows()) {
      const DamperRow& row = dampers.info()[i - ns];
      active_dampers.push_back({row.shape, row.point_xyz});
    } else if (i >= ns + capacity) {
      active_bounds.push_back(i - ns - capacity);
    }
  }
  active_rows = static_cast<int>(result.active_set.size());
}

ControlCommand NeoController::DoStep(const Observation& obs) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  ControlCommand cmd;
  cmd.u = Eigen::VectorXd::Zero(m.nu());
  cmd.solver_id = kSolverId;
  cmd.cloud_points = static_cast<int>(obs.cloud.cols());
  m.tree.Rebuild(obs.cloud);
  const auto t1 = Clock::now();
  cmd.timing.perception_us = Us(t0, t1);

  // --- the QP of this tick.
  ForwardKinematics(robot(), obs.measured, &m.bodies, &m.tool);
  m.TaskRows(task(), obs, &cmd);
  const double error_sum = m.error.cwiseAbs().sum();
  if (error_sum < m.options.arrived) {  // NEO's "arrived": the servo asks for no motion
    cmd.status = SolveStatus::kSolved;
    cmd.reason = "arrived (servo error below threshold)";
    cmd.timing.total_us = Us(t0, Clock::now());
    return cmd;
  }
  if (m.options.manipulability_weight > 0.0) {
    Manipulability(robot(), obs.measured, &m.manipulability_gradient);
  }
  m.dampers.Build(m.bodies, m.tree);
  m.BuildQp(error_sum);
  m.VelocityBounds(obs.measured);
  m.WarmSet();
  const auto t2 = Clock::now();
  cmd.timing.setup_us = Us(t1, t2);

  // --- solve; a failure stops the robot for this tick.
  m.solver.Solve(m.qp, m.qp_options, m.warm, &m.result);
  const auto t3 = Clock::now();
  cmd.timing.solve_us = Us(t2, t3);
  m.warm_started = m.result.warm_started;
  cmd.status = ToSolveStatus(m.result.status);
  cmd.iterations = m.result.iterations;
  if (!m.result.solved()) {
    double closest = std::numeric_limits<double>::infinity();
    for (int r = 0; r < m.dampers.rows(); ++r) {
      closest = std::min(closest, m.dampers.info()[r].distance);
    }
    MakeStop(&cmd, "qp " + std::string(ToString(m.result.status)) + " (" +
                       std::to_string(m.dampers.rows()) + " damper rows, closest point " +
                       std::to_string(closest) + " m)" +
                       (m.result.message.empty() ? "" : ": " + m.result.message));
    cmd.timing.total_us = Us(t0, Clock::now());
    m.active_equalities.clear();
    m.active_bounds.clear();
    m.active_dampers.clear();
    return cmd;
  }
  m.KeepActiveSet();
  cmd.u = m.result.x.head(m.nu());
  cmd.cost = m.result.objective;
  const int rows = m.dampers.rows();
  if (rows > 0) {
    cmd.max_violation =
        std::max(0.0, (m.dampers.A().topRows(rows) * cmd.u - m.dampers.b().head(rows)).maxCoeff());
  }
  cmd.timing.total_us = Us(t0, Clock::now());
  return cmd;
}

}  // namespace spatialchain
