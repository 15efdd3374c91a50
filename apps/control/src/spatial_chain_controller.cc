#include "spatialchain/control/spatial_chain_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "spatial_chain_impl.h"
#include "spatial_chain_test_hooks.h"
#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {
namespace internal {
SpatialChainTestHooks spatial_chain_test_hooks;
const char* ToString(StepPhase phase) {
  static const char* const kNames[] = {"command", "perception", "regions", "guide",
                                       "problem", "solve",      "safety",  "done"};
  return kNames[static_cast<int>(phase)];
}
}  // namespace internal

namespace {

void EnterPhase(internal::StepPhase phase) {
  if (internal::spatial_chain_test_hooks.phase) internal::spatial_chain_test_hooks.phase(phase);
}

// Clears a command of an earlier tick to the defaults with n zero controls, keeping the storage
// of its controls and strings.
void ResetCommand(ControlCommand* cmd, int n) {
  ControlCommand fresh;
  fresh.u.swap(cmd->u);  // swaps the buffers: nothing is freed or allocated
  fresh.reason.swap(cmd->reason);
  fresh.solver_id.swap(cmd->solver_id);
  fresh.u.setZero(n);
  fresh.reason.clear();
  fresh.solver_id.clear();
  std::swap(*cmd, fresh);
}

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// Statuses whose controls may be applied (after the safety check).
bool Usable(SolveStatus s) {
  return s == SolveStatus::kSolved || s == SolveStatus::kIterationLimit ||
         s == SolveStatus::kTimeLimit;
}

RegionOptions MakeRegionOptions(const ControllerSettings& c, const PerceptionSettings& p) {
  RegionOptions o;
  o.method = c.region_method;
  o.band = c.region_band_policy;
  o.resolution = p.resolution;
  // Moving obstacles: what an obstacle can cover before the next command takes effect.
  o.margin = c.region_margin + p.max_obstacle_speed * c.dt * (1 + c.command_delay_steps);
  return o;
}

// Invalid settings give no memory here; the constructor then reports them by name.
CloudMemoryOptions MemoryOptions(const PerceptionSettings& p) {
  CloudMemoryOptions o;
  if (p.memory > 0.0 && std::isfinite(p.memory)) o.duration = p.memory;
  if (p.resolution > 0.0 && std::isfinite(p.resolution)) o.resolution = p.resolution;
  return o;
}

StuckMonitorOptions MonitorOptions(const ControllerSettings& c) {
  StuckMonitorOptions o;
  o.window = c.stuck_time;
  o.progress = c.stuck_progress;
  return o;
}

}  // namespace

SpatialChainController::Impl::Impl(const RobotModel& r, const ControllerSettings& c,
                                   const PerceptionSettings& p)
    : robot(r),
      settings(c),
      perception(p),
      builder(MakeRegionOptions(c, p)),
      memory(MemoryOptions(p)),
      monitor(MonitorOptions(c)) {}

SpatialChainController::SpatialChainController(const RobotModel& robot, const ControllerSettings& c,
                                               const PerceptionSettings& p)
    : Controller(robot, c.dt), impl_(std::make_unique<Impl>(robot, c, p)) {
  std::string why;
  if (!c.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  if (!p.IsValid(&why)) throw std::invalid_argument("perception: " + why);
  impl_->solver = MakeSolver(c.backend);
  if (!impl_->solver->available()) {
    throw std::invalid_argument("backend '" + c.backend + "' is not available in this build");
  }
  impl_->solver_options.max_iterations = c.max_iterations;
  impl_->solver_options.constraint_tolerance = 1e-5;
  impl_->solver_options.stationarity_tolerance = 1e-5;
  impl_->collision.form = c.collision_form;
  impl_->collision.margin = c.alpha_margin;
  impl_->collision.smoothing = c.collision_smoothing;
  if (!impl_->collision.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  if (c.tool_guide && !Impl::MakeToolGuideOptions(c).IsValid(&why)) {
    throw std::invalid_argument("controller: " + why);
  }
  if (c.guide_distance > 0.0) {
    LocalGuideOptions g;
    g.resolution = c.guide_resolution;
    g.radius = p.radius;
    if (!g.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  }
  impl_->PrepareBodies();
}

SpatialChainController::~SpatialChainController() = default;

const StagewiseProblem* SpatialChainController::last_problem() const {
  return impl_->has_problem ? &impl_->chain->problem() : nullptr;
}
const Eigen::VectorXd& SpatialChainController::last_guess() const {
  static const Eigen::VectorXd kNone;
  return impl_->has_problem ? impl_->guess : kNone;
}

std::shared_ptr<const StagewiseProblem> SpatialChainController::SnapshotProblem() const {
  const Impl& m = *impl_;
  if (!m.has_problem) return nullptr;
  SpatialChainTask task = m.task;
  for (std::size_t s = 0; s < task.constraints.size(); ++s) {
    task.constraints[s].constraint = m.links[s].model->Unpadded();
  }
  return std::make_shared<const StagewiseProblem>(
      BuildSpatialChainProblem(robot(), m.measured, task));
}
const std::vector<Region>& SpatialChainController::last_regions() const { return impl_->regions; }
const std::vector<int>& SpatialChainController::last_region_bodies() const {
  return impl_->seed_body;
}

void SpatialChainController::DoReset(const Task& task, const ChainConfiguration& start) {
  Impl& m = *impl_;
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot(), start, &bodies, &tool);
  m.tracker = ReferenceTracker(
      task, task.base_task() ? Eigen::Vector3d(start.x, start.y, 0.0) : tool.translation());
  m.posture = start.q;
  m.warm.Reset();
  m.has_problem = false;
  m.seen.clear();
  m.memory.Clear();
  m.guide = LocalGuideWorkspace{};
  m.tool_guide = ToolGuideWorkspace{};
  m.monitor.Reset();
  m.pockets.clear();
  m.obstacles.Reset();
  m.recover_until = -1e300;
  m.has_heading = false;
  m.last_moving = false;
}

// Safety: apply only a command whose knots satisfy the collision constraints (or do not make
// the violation of standing still worse), scaled down if needed, else stop.
void SpatialChainController::Impl::ApplySafeCommand(const SolveResult& res, ControlCommand* cmd) {
  const int n = robot.num_stages();
  ProblemData& data = *this->data;  // made with the problem (BuildProblem), as collision_rows
  const StagewiseProblem& problem = chain->problem();
  zero.setZero(n);
  Evaluate(problem, zero, &data, false);
  const double tol = 10 * solver_options.constraint_tolerance;
  const double standing = internal::CollisionViolation(collision_rows, data);
  problem.StackedBounds(&lo, &hi);
  const bool usable_status = Usable(res.status);
  auto stop = [&](const std::string& reason) { MakeStop(cmd, reason); };
  if (!usable_status || res.us.size() != n || !res.us.allFinite()) {
    stop(std::string("solver: ") + ToString(res.status) +
         (res.message.empty() ? "" : " (" + res.message + ")"));
    return;
  }
  for (double scale : {1.0, 0.5, 0.25, 0.125}) {
    u = (scale * res.us).cwiseMax(lo.cwiseMin(zero)).cwiseMin(hi.cwiseMax(zero));
    Evaluate(problem, u, &data, false);
    if (internal::CollisionViolation(collision_rows, data) <= std::max(tol, standing)) {
      cmd->u = u;
      cmd->scale = scale;
      if (scale < 1.0) cmd->reason = "command scaled to stay inside the free regions";
      return;
    }
  }
  stop("solver answer violates the collision constraints");
}

// Solves this tick's problem into m.result (its storage reused).
void SpatialChainController::Solve(std::chrono::steady_clock::time_point start) {
  Impl& m = *impl_;
  const int n = robot().num_stages();
  SolveResult& res = m.result;
  if (force_failure_) {
    res = SolveResult{};
    res.status = SolveStatus::kNumericalFailure;
    res.message = "forced failure (test hook)";
    res.us = Eigen::VectorXd::Constant(n, 10.0);  // a wild command that must not be applied
    return;
  }
  // Not a copy of the options: their map of backend options would allocate per tick.
  const double time_limit = m.solver_options.time_limit_s;
  if (m.settings.enforce_period) {
    const double left = m.settings.dt - m.settings.period_reserve - Us(start, Clock::now()) * 1e-6;
    m.solver_options.time_limit_s = std::max(left, 1e-3);
  }
  const WarmStart* warm = m.warm.Prepare(m.active_rows);
  m.solver->Solve(m.chain->problem(), m.guess, m.solver_options, warm, &res);
  m.solver_options.time_limit_s = time_limit;
  m.warm.Restore();
}

ControlCommand SpatialChainController::DoStep(const Observation& obs) {
  ControlCommand cmd;
  DoStepInto(obs, &cmd);
  return cmd;
}

void SpatialChainController::DoStepInto(const Observation& obs, ControlCommand* out) {
  using internal::StepPhase;
  Impl& m = *impl_;
  const int n = robot().num_stages();
  const auto t0 = Clock::now();
  EnterPhase(StepPhase::kCommand);
  ControlCommand& cmd = *out;
  ResetCommand(&cmd, n);
  cmd.solver_id = m.settings.backend;
  auto stopped = [&](ControlCommand& c) {
    MakeStop(&c, c.reason);
    m.last_moving = false;
    c.timing.total_us = Us(t0, Clock::now());
    EnterPhase(StepPhase::kDone);
  };
  m.has_problem = false;

  // --- perception: this tick's cloud (with perception.memory, and what was seen before) into
  // the k-d tree.
  EnterPhase(StepPhase::kPerception);
  cmd.cloud_points = static_cast<int>(obs.cloud.cols());
  m.UpdatePerception(obs);
  const auto t1 = Clock::now();
  cmd.timing.perception_us = Us(t0, t1);

  EnterPhase(StepPhase::kRegions);
  if (!m.BuildRegions(obs.measured, &cmd)) return stopped(cmd);
  const auto t2 = Clock::now();
  cmd.timing.regions_us = Us(t1, t2);

  // --- the spatial-chain problem of this tick.
  EnterPhase(StepPhase::kGuide);
  m.EffortTask(obs);
  m.TrackCarrot(obs, this->task(), &cmd);
  EnterPhase(StepPhase::kProblem);
  m.measured = obs.measured;
  if (!m.AddCollisionConstraints(&cmd)) return stopped(cmd);
  if (!m.BuildProblem(&cmd, m.settings.recovery_fraction)) return stopped(cmd);
  const auto t3 = Clock::now();
  cmd.timing.setup_us = Us(t2, t3);

  // --- solve, warm-started from the previous tick, within what is left of the period.
  EnterPhase(StepPhase::kSolve);
  m.warm.Guess(n, &m.guess);
  Solve(t0);
  SolveResult& res = m.result;
  if (!Usable(res.status) && cmd.relaxed_links > 0 && m.settings.recovery_fraction > 0.0 &&
      !force_failure_) {
    // Recovery asked for more than the robot can do this tick: hold instead (rows at their
    // present values), which standing still satisfies.
    if (!m.BuildProblem(&cmd, 0.0)) return stopped(cmd);
    Solve(t0);
  }
  const auto t4 = Clock::now();
  cmd.timing.solve_us = Us(t3, t4);
  EnterPhase(StepPhase::kSafety);
  cmd.solver_id = m.solver->id();
  cmd.status = res.status;
  cmd.iterations = res.iterations;
  cmd.max_violation = res.max_violation;
  cmd.cost = res.cost;
  m.ApplySafeCommand(res, &cmd);
  m.warm.Keep(&res, n, m.settings.cut_short_resume, m.active_rows);
  m.last_moving = !cmd.stopped;
  cmd.timing.total_us = Us(t0, Clock::now());
  EnterPhase(StepPhase::kDone);
}

}  // namespace spatialchain
