#include "spatialchain/control/rrt_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Base xy box of the map, the start and the task's goal / targets, grown by `margin`.
void PlanningBounds(const PriorMap& map, const Task& task, const ChainConfiguration& start,
                    double margin, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(start.x, start.y);
  *hi = *lo;
  auto add = [&](const Eigen::Vector2d& p) {
    *lo = lo->cwiseMin(p);
    *hi = hi->cwiseMax(p);
  };
  for (const auto& b : map.boxes) {
    const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
    const Eigen::Vector2d h(c * b.half_extents.x() + s * b.half_extents.y(),
                            s * b.half_extents.x() + c * b.half_extents.y());
    add(b.center.head<2>() - h);
    add(b.center.head<2>() + h);
  }
  if (task.base_task()) add(task.goal);
  for (const auto& t : task.targets) add(t.tool_pose.translation().head<2>());
  *lo -= Eigen::Vector2d::Constant(margin);
  *hi += Eigen::Vector2d::Constant(margin);
}

Eigen::VectorXd Stack(const ChainConfiguration& c) {
  Eigen::VectorXd z(3 + c.q.size());
  z << c.x, c.y, c.yaw, c.q;
  return z;
}

}  // namespace

bool RrtOptions::IsValid(std::string* why) const {
  if (!planner.IsValid(why) || !ik.IsValid(why)) return false;
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    return fail("rrt.speed_fraction must be in (0, 1], got " + std::to_string(speed_fraction));
  }
  if (!(feedback_gain >= 0.0)) return fail("rrt.feedback_gain must be >= 0");
  if (!(stage_hold >= 0.0)) return fail("rrt.stage_hold must be >= 0");
  return true;
}

ChainConfiguration TimedPath::At(double t) const {
  if (vertices.empty()) throw std::logic_error("TimedPath::At on an empty path");
  if (t <= times.front()) return vertices.front();
  if (t >= times.back()) return vertices.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times.begin());  // times[k-1] ≤ t < times[k]
  const double span = times[k] - times[k - 1];
  const double s = span > 0.0 ? (t - times[k - 1]) / span : 1.0;
  const ChainConfiguration& a = vertices[k - 1];
  const ChainConfiguration& b = vertices[k];
  ChainConfiguration c = a;
  c.x += s * (b.x - a.x);
  c.y += s * (b.y - a.y);
  c.yaw += s * (b.yaw - a.yaw);
  c.q += s * (b.q - a.q);
  return c;
}

TimedPath TimePath(const RobotModel& robot, const std::vector<ChainConfiguration>& vertices,
                   double speed_fraction, const std::vector<double>& holds) {
  TimedPath out;
  const double f = speed_fraction;
  const double v_xy = f * std::min(robot.base_limits.vx, robot.base_limits.vy);
  double t = 0.0;
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (k > 0) {
      const ChainConfiguration& a = vertices[k - 1];
      const ChainConfiguration& b = vertices[k];
      double dt = std::hypot(b.x - a.x, b.y - a.y) / v_xy;
      dt = std::max(dt, std::abs(b.yaw - a.yaw) / (f * robot.base_limits.wz));
      for (int i = 0; i < robot.num_joints(); ++i) {
        const double v = robot.joints[static_cast<std::size_t>(i)].velocity;
        if (std::isfinite(v)) dt = std::max(dt, std::abs(b.q[i] - a.q[i]) / (f * v));
      }
      t += dt;
    }
    out.vertices.push_back(vertices[k]);
    out.times.push_back(t);
    if (k < holds.size() && holds[k] > 0.0) {
      t += holds[k];
      out.vertices.push_back(vertices[k]);
      out.times.push_back(t);
    }
  }
  return out;
}

struct RrtController::Impl {
  RrtOptions options;
  std::optional<PriorMap> map;
  PlanningReport report;
  TimedPath path;
  bool started = false;
  double t0 = 0.0;  // observation time of the first step
  double max_error = 0.0;
  std::vector<Eigen::Isometry3d> bodies_a, bodies_b;  // scratch

  // Plans the task; fills `path` or returns the failure reason.
  std::string Plan(const RobotModel& robot, const Task& task, const ChainConfiguration& start);
  double TrackingError(const RobotModel& robot, const ChainConfiguration& measured,
                       const ChainConfiguration& ref);
};

std::string RrtController::Impl::Plan(const RobotModel& robot, const Task& task,
                                      const ChainConfiguration& start) {
  Eigen::Vector2d lo, hi;
  PlanningBounds(*map, task, start, options.planner.bounds_margin, &lo, &hi);
  RrtPlanner planner(robot, *map, lo, hi, start.q, options.planner);
  std::vector<ChainConfiguration> vertices{start};
  std::vector<double> holds{0.0};
  const int stages = task.base_task() ? 1 : static_cast<int>(task.targets.size());
  ChainConfiguration from = start;
  for (int s = 0; s < stages; ++s) {
    std::vector<ChainConfiguration> goals;
    if (task.base_task()) {
      // The goal base pose with the start arm posture, facing the direction of travel (ours).
      ChainConfiguration g = start;
      g.x = task.goal.x();
      g.y = task.goal.y();
      g.yaw = std::atan2(task.goal.y() - start.y, task.goal.x() - start.x);
      goals.push_back(g);
    } else {
      IkOptions ik = options.ik;
      ik.min_clearance = options.planner.min_clearance;
      ik.seed = options.ik.seed + 7919u * static_cast<unsigned>(s);
      // Continuous joints wrap about the start posture, as the planner's bounds do.
      goals = CollisionFreeIk(robot, task.targets[static_cast<std::size_t>(s)].tool_pose,
                              planner.clearance(), start, lo, hi, ik);
      if (goals.empty()) return "stage " + std::to_string(s) + ": no collision-free IK solution";
    }
    const PlanResult r = planner.Plan(from, goals);
    if (!r.success) return (stages > 1 ? "stage " + std::to_string(s) + ": " : "") + r.reason;
    for (std::size_t k = 1; k < r.path.size(); ++k) {
      vertices.push_back(r.path[k]);
      holds.push_back(0.0);
    }
    if (!task.base_task()) holds.back() = options.stage_hold;
    from = r.path.back();
  }
  path = TimePath(robot, vertices, options.speed_fraction, holds);
  return "";
}

double RrtController::Impl::TrackingError(const RobotModel& robot,
                                          const ChainConfiguration& measured,
                                          const ChainConfiguration& ref) {
  Eigen::Isometry3d tool_a, tool_b;
  ForwardKinematics(robot, measured, &bodies_a, &tool_a);
  ForwardKinematics(robot, ref, &bodies_b, &tool_b);
  double e = (tool_a.translation() - tool_b.translation()).norm();
  for (std::size_t b = 0; b < bodies_a.size(); ++b) {
    e = std::max(e, (bodies_a[b].translation() - bodies_b[b].translation()).norm());
  }
  return e;
}

RrtController::RrtController(const RobotModel& robot, double dt, const RrtOptions& options)
    : Controller(robot, dt), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("rrt controller: " + why);
  impl_->options = options;
}

RrtController::~RrtController() = default;

void RrtController::SetPriorMap(const PriorMap& map) { impl_->map = map; }
PlanningReport RrtController::planning() const { return impl_->report; }
const TimedPath& RrtController::reference() const { return impl_->path; }
double RrtController::max_tracking_error() const { return impl_->max_error; }

void RrtController::DoReset(const Task& task, const ChainConfiguration& start) {
  Impl& m = *impl_;
  m.path = TimedPath{};
  m.started = false;
  m.max_error = 0.0;
  m.report = PlanningReport{};
  m.report.planned = true;
  const auto t0 = Clock::now();
  std::string failure;
  if (!m.map) {
    failure = "no prior map given (the RRT baseline plans offline with the full map)";
  } else {
    try {
      failure = m.Plan(robot(), task, start);
    } catch (const std::exception& e) {
      failure = std::string("planner failed: ") + e.what();
    }
  }
  m.report.ms = MsSince(t0);
  m.report.success = failure.empty();
  if (!failure.empty()) m.report.reason = "plan_fail: " + failure;
}

ControlCommand RrtController::DoStep(const Observation& obs) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  if (!m.report.success) return Stop(m.report.reason);
  if (!m.started) {
    m.started = true;
    m.t0 = obs.time;
  }
  const double t = obs.time - m.t0;
  const ChainConfiguration ref = m.path.At(t);
  const ChainConfiguration next = m.path.At(t + dt());
  const ChainConfiguration& q = obs.measured;
  m.max_error = std::max(m.max_error, m.TrackingError(robot(), q, ref));
  // The reference's mean rate over this period plus the pull towards it (world frame).
  const Eigen::VectorXd z = Stack(q);
  Eigen::VectorXd error = Stack(ref) - z;
  error[2] = std::remainder(error[2], 2.0 * 3.14159265358979323846);
  const Eigen::VectorXd u_world =
      (Stack(next) - Stack(ref)) / dt() + m.options.feedback_gain * error;
  ControlCommand cmd;
  cmd.u = u_world;
  // Base velocities into the body frame of the measured yaw (the plant translates first).
  const double c = std::cos(q.yaw), s = std::sin(q.yaw);
  cmd.u[0] = c * u_world[0] + s * u_world[1];
  cmd.u[1] = -s * u_world[0] + c * u_world[1];
  const BaseLimits& lim = robot().base_limits;
  cmd.u[0] = std::clamp(cmd.u[0], -lim.vx, lim.vx);
  cmd.u[1] = std::clamp(cmd.u[1], -lim.vy, lim.vy);
  cmd.u[2] = std::clamp(cmd.u[2], -lim.wz, lim.wz);
  for (int i = 0; i < robot().num_joints(); ++i) {
    const double v = robot().joints[static_cast<std::size_t>(i)].velocity;
    if (std::isfinite(v)) cmd.u[3 + i] = std::clamp(cmd.u[3 + i], -v, v);
  }
  cmd.status = SolveStatus::kSolved;
  cmd.solver_id = "rrtconnect";
  cmd.timing.total_us = 1e3 * MsSince(t0);
  return cmd;
}

}  // namespace spatialchain
