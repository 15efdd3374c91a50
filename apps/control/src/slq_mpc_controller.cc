#include "spatialchain/control/slq_mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "spatialchain/control/mpc_bounds.h"
#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/formulation/time_domain_problem.h"
#include "spatialchain/formulation/whole_body_kinematics.h"
#include "spatialchain/regions/esdf.h"

namespace spatialchain {
namespace {

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

}  // namespace

bool SlqMpcOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!positive(horizon_s) || !positive(stage_dt) || stage_dt > horizon_s) {
    return fail("expected 0 < stage_dt <= horizon_s, got stage_dt " + std::to_string(stage_dt) +
                ", horizon_s " + std::to_string(horizon_s));
  }
  if (!solve.IsValid(why) || !reference.IsValid(why)) return false;
  if (!non_negative(tool_weight) || !non_negative(base_weight) || !non_negative(posture_weight)) {
    return fail("tracking weights must be finite and >= 0");
  }
  if (!positive(base_control_weight) || !positive(joint_control_weight)) {
    return fail("control weights must be finite and > 0, got " +
                std::to_string(base_control_weight) + ", " + std::to_string(joint_control_weight));
  }
  if (!barrier.IsValid(why) || !joint_barrier.IsValid(why) || !spheres.IsValid(why)) return false;
  if (!positive(max_distance) || !non_negative(clearance)) {
    return fail("expected max_distance > 0 and clearance >= 0, got " +
                std::to_string(max_distance) + ", " + std::to_string(clearance));
  }
  if (!positive(esdf_resolution) || !non_negative(esdf_margin) || !(esdf_z_max > esdf_z_min) ||
      !std::isfinite(esdf_z_min) || !std::isfinite(esdf_z_max)) {
    return fail("ESDF grid: expected resolution > 0, margin >= 0, z_min < z_max");
  }
  return true;
}

struct SlqMpcController::Impl {
  std::shared_ptr<const RobotModel> robot;
  SlqMpcOptions options;
  double sensing_radius;
  std::shared_ptr<const SphereSet> spheres;
  WholeBodyKinematics kinematics;
  RecedingHorizon horizon;
  TimeDomainTask task;  // costs and barriers; references and the field set per tick
  std::optional<Esdf> esdf;
  ReferenceTracker tracker;
  std::unique_ptr<StagewiseProblem> problem;
  Eigen::VectorXd problem_state;  // the measured state the problem starts from
  double min_clearance = std::numeric_limits<double>::infinity();

  Impl(const RobotModel& r, const ControllerSettings& s, const PerceptionSettings& p,
       const SlqMpcOptions& o)
      : robot(std::make_shared<const RobotModel>(r)),
        options(o),
        sensing_radius(p.radius),
        spheres(std::make_shared<const SphereSet>(Ocs2SphereApproximation(r, o.spheres))),
        kinematics(*robot),
        horizon(s.backend, o.solve) {}

  double MapMargin() const {
    return 0.5 * std::sqrt(3.0) * options.esdf_resolution + options.clearance;
  }
  void SetUpTask(const Task& t, const ChainConfiguration& start);
  void UpdateMap(const Observation& obs);
  double MinClearance(const Eigen::VectorXd& state);
};

// The tick-independent part of the problem: horizon, weights, barriers.
void SlqMpcController::Impl::SetUpTask(const Task& t, const ChainConfiguration& start) {
  const int n = robot->num_joints();
  const int stages =
      std::max(1, static_cast<int>(std::lround(options.horizon_s / options.stage_dt)));
  task = TimeDomainTask();
  task.dts.assign(stages, options.stage_dt);
  task.integrator = TimeIntegrator::kExact;
  task.weights.control.resize(3 + n);
  task.weights.control.head<3>().setConstant(options.base_control_weight);
  task.weights.control.tail(n).setConstant(options.joint_control_weight);
  if (t.base_task()) {
    task.weights.base.setConstant(options.base_weight);
    task.weights.posture = options.posture_weight;
    task.posture = start.q;
  } else {
    task.weights.tool = Eigen::VectorXd::Constant(6, options.tool_weight);
  }
  task.barrier_spheres = spheres;
  task.sphere_barrier.barrier = options.barrier;
  task.sphere_barrier.map_margin = MapMargin();
  task.sphere_barrier.max_distance = options.max_distance;
  task.joint_barrier = options.joint_barrier;
  const Esdf* map = &*esdf;
  task.distance_field = [map](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    return map->Distance(p, g);
  };
}

// The ESDF sees only the observation's cloud, from its first sensor origin (else the base).
void SlqMpcController::Impl::UpdateMap(const Observation& obs) {
  const Eigen::Vector3d sensor = obs.sensor_origins.empty()
                                     ? Eigen::Vector3d(obs.measured.x, obs.measured.y, 0.0)
                                     : obs.sensor_origins.front();
  esdf->Update(obs.cloud, sensor);
}

double SlqMpcController::Impl::MinClearance(const Eigen::VectorXd& state) {
  kinematics.Update(state);
  double h = std::numeric_limits<double>::infinity();
  for (const BodySphere& s : spheres->spheres) {
    const double d = esdf->Distance(kinematics.body(s.body) * s.centre);
    h = std::min(h, std::min(d, options.max_distance) - s.radius - MapMargin());
  }
  return h;
}

SlqMpcController::SlqMpcController(const RobotModel& robot, const ControllerSettings& settings,
                                   const PerceptionSettings& perception,
                                   const SlqMpcOptions& options)
    : Controller(robot, settings.dt) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("slq-mpc: " + why);
  if (!settings.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  if (!perception.IsValid(&why)) throw std::invalid_argument("perception: " + why);
  impl_ = std::make_unique<Impl>(robot, settings, perception, options);
}

SlqMpcController::~SlqMpcController() = default;
const SlqMpcOptions& SlqMpcController::options() const { return impl_->options; }
const SphereSet& SlqMpcController::spheres() const { return *impl_->spheres; }
const StagewiseProblem* SlqMpcController::last_problem() const { return impl_->problem.get(); }

std::shared_ptr<const StagewiseProblem> SlqMpcController::SnapshotProblem() const {
  const Impl& m = *impl_;
  if (!m.problem) return nullptr;
  TimeDomainTask frozen = m.task;
  std::shared_ptr<const EsdfSnapshot> map = m.esdf->Snapshot();
  frozen.distance_field = [map](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    return map->Distance(p, g);
  };
  return std::make_shared<const StagewiseProblem>(
      BuildTimeDomainProblem(m.robot, m.problem_state, frozen));
}
const Eigen::VectorXd& SlqMpcController::last_guess() const { return impl_->horizon.last_guess(); }
double SlqMpcController::last_min_clearance() const { return impl_->min_clearance; }

void SlqMpcController::DoReset(const Task& task, const ChainConfiguration& start) {
  Impl& m = *impl_;
  const Eigen::VectorXd s0 = TimeDomainState(start);
  m.kinematics.Update(s0);
  EsdfOptions eo;
  eo.resolution = m.options.esdf_resolution;
  eo.max_distance = m.options.max_distance;
  eo.sensing_radius = m.sensing_radius;
  TaskBox(task, m.kinematics.tool().translation(), m.options.esdf_margin, m.options.esdf_z_min,
          m.options.esdf_z_max, &eo.lower, &eo.upper);
  m.esdf.emplace(eo);
  m.tracker =
      ReferenceTracker(task, MpcTrackedPoint(task, start, m.kinematics.tool().translation()));
  m.SetUpTask(task, start);
  m.horizon.Reset();
  m.problem.reset();
  m.min_clearance = std::numeric_limits<double>::infinity();
}

ControlCommand SlqMpcController::DoStep(const Observation& obs) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  ControlCommand cmd;
  cmd.u = Eigen::VectorXd::Zero(robot().num_stages());
  cmd.cloud_points = static_cast<int>(obs.cloud.cols());
  m.UpdateMap(obs);
  const auto t1 = Clock::now();
  cmd.timing.perception_us = Us(t0, t1);

  const Eigen::VectorXd s0 = TimeDomainState(obs.measured);
  m.min_clearance = m.MinClearance(s0);  // also leaves the kinematics at s0
  SetMpcReferences(&m.tracker, task(), obs.stage,
                   MpcTrackedPoint(task(), obs.measured, m.kinematics.tool().translation()),
                   m.options.reference, &m.task, &cmd);
  m.problem = std::make_unique<StagewiseProblem>(BuildTimeDomainProblem(m.robot, s0, m.task));
  m.problem_state = s0;
  const auto t2 = Clock::now();
  cmd.timing.setup_us = Us(t1, t2);

  m.horizon.Solve(*m.problem, m.task.dts, robot().num_stages(), &cmd);
  cmd.region_clearance = m.min_clearance;
  cmd.timing.total_us = Us(t0, Clock::now());
  return cmd;
}

}  // namespace spatialchain
