#include "spatialchain/control/coupled_mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/formulation/time_domain_problem.h"
#include "spatialchain/formulation/whole_body_kinematics.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// The `max_planes` rows of a region nearest to `centre` (smallest b_j − n_jᵀc), as the planes
// of sphere `sphere`.
SpherePlanes NearestPlanes(const Region& region, const Eigen::Vector3d& centre, int sphere,
                           int max_planes) {
  const int rows = static_cast<int>(region.b.size());
  std::vector<int> order(rows);
  std::iota(order.begin(), order.end(), 0);
  const Eigen::VectorXd gap = region.b - region.A * centre;
  std::sort(order.begin(), order.end(), [&](int i, int j) { return gap[i] < gap[j]; });
  const int m = std::min(rows, max_planes);
  SpherePlanes p;
  p.sphere = sphere;
  p.normals.resize(3, m);
  p.offsets.resize(m);
  for (int j = 0; j < m; ++j) {
    p.normals.col(j) = region.A.row(order[j]).transpose();
    p.offsets[j] = region.b[order[j]];
  }
  return p;
}

}  // namespace

bool CoupledMpcOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (first_count < 0 || rest_count < 0 || first_count + rest_count < 1 || !positive(first_dt) ||
      !positive(rest_dt)) {
    return fail("horizon: expected counts >= 0 (at least one stage) and dts > 0, got " +
                std::to_string(first_count) + " x " + std::to_string(first_dt) + ", " +
                std::to_string(rest_count) + " x " + std::to_string(rest_dt));
  }
  if (!solve.IsValid(why) || !reference.IsValid(why)) return false;
  for (double w : {lag_weight, contour_weight, yaw_weight, tool_position_weight,
                   tool_orientation_weight, posture_weight}) {
    if (!non_negative(w)) return fail("tracking weights must be finite and >= 0");
  }
  if (!positive(joint_control_weight) || !(base_control_weight.array() > 0.0).all() ||
      !base_control_weight.allFinite() || !positive(slack_weight)) {
    return fail("control and slack weights must be finite and > 0");
  }
  if (!non_negative(plane_margin) || max_planes < 1) {
    return fail("expected plane_margin >= 0 and max_planes >= 1, got " +
                std::to_string(plane_margin) + ", " + std::to_string(max_planes));
  }
  if (!non_negative(seed_length) || !(base_box > seed_length) || !(arm_box > seed_length) ||
      !std::isfinite(base_box) || !std::isfinite(arm_box)) {
    return fail("region boxes must be finite and longer than the seed (" +
                std::to_string(seed_length) + " m), got " + std::to_string(base_box) + ", " +
                std::to_string(arm_box));
  }
  return true;
}

std::vector<double> CoupledMpcOptions::Horizon() const {
  return NonUniformHorizon(first_count, first_dt, rest_count, rest_dt);
}

struct CoupledMpcController::Impl {
  std::shared_ptr<const RobotModel> robot;
  CoupledMpcOptions options;
  std::shared_ptr<const SphereSet> spheres;
  WholeBodyKinematics kinematics;
  RecedingHorizon horizon;
  RegionBuilder builder;
  KdTreeCloud tree;
  std::vector<LinkSeed> seeds;
  std::vector<Region> regions;
  TimeDomainTask task;  // costs and sphere set; references and planes set per tick
  ReferenceTracker tracker;
  std::unique_ptr<StagewiseProblem> problem;
  double max_slack = 0.0;

  Impl(const RobotModel& r, const ControllerSettings& s, const PerceptionSettings& p,
       const CoupledMpcOptions& o)
      : robot(std::make_shared<const RobotModel>(r)),
        options(o),
        spheres(std::make_shared<const SphereSet>(RoughSphereApproximation(r))),
        kinematics(*robot),
        horizon(s.backend, o.solve),
        builder(MakeRegionOptions(p)) {}

  static RegionOptions MakeRegionOptions(const PerceptionSettings& p) {
    RegionOptions ro;
    ro.method = RegionMethod::kEllipsoid;
    ro.resolution = p.resolution;  // planes shifted by resolution/√2; the rows add r + m
    ro.margin = 0.0;
    return ro;
  }
  void SetUpTask(const Task& t, const ChainConfiguration& start);
  int BuildPlanes();
  double MaxSlack(const SolveResult& r) const;
};

void CoupledMpcController::Impl::SetUpTask(const Task& t, const ChainConfiguration& start) {
  const int n = robot->num_joints();
  task = TimeDomainTask();
  task.dts = options.Horizon();
  task.integrator = TimeIntegrator::kRk4;
  task.weights.control.resize(3 + n);
  task.weights.control.head<3>() = options.base_control_weight;
  task.weights.control.tail(n).setConstant(options.joint_control_weight);
  task.weights.slack = options.slack_weight;
  task.weights.posture = options.posture_weight;
  task.posture = start.q;
  if (t.base_task()) {
    task.weights.base << options.lag_weight, options.contour_weight, options.yaw_weight;
  } else {
    task.weights.tool.resize(6);
    task.weights.tool << Eigen::Vector3d::Constant(options.tool_position_weight),
        Eigen::Vector3d::Constant(options.tool_orientation_weight);
  }
  task.plane_spheres = spheres;
  task.plane_margin = options.plane_margin;
  task.slack = true;
}

// One region per sphere from this tick's cloud (kinematics at the measured state); returns
// how many spheres got none.
int CoupledMpcController::Impl::BuildPlanes() {
  const auto& ss = spheres->spheres;
  seeds.resize(ss.size());
  std::vector<Eigen::Vector3d> centres(ss.size());
  for (std::size_t i = 0; i < ss.size(); ++i) {
    centres[i] = kinematics.body(ss[i].body) * ss[i].centre;
    const double box = 0.5 * (ss[i].body == 0 ? options.base_box : options.arm_box);
    const Eigen::Vector3d half(0.0, 0.0, 0.5 * options.seed_length);
    seeds[i].p1 = centres[i] - half;
    seeds[i].p2 = centres[i] + half;
    seeds[i].box = Eigen::Vector3d(box - half.z(), box, box);
  }
  builder.BuildAll(tree, seeds, &regions);
  task.planes.clear();
  int unusable = 0;
  for (std::size_t i = 0; i < ss.size(); ++i) {
    if (!regions[i].usable()) {
      ++unusable;
      continue;
    }
    task.planes.push_back(
        NearestPlanes(regions[i], centres[i], static_cast<int>(i), options.max_planes));
  }
  return unusable;
}

double CoupledMpcController::Impl::MaxSlack(const SolveResult& r) const {
  const int nq = 3 + robot->num_joints();
  double s = 0.0;
  for (int k = 0; k < problem->num_stages(); ++k) {
    if (problem->nu(k) > nq) s = std::max(s, r.us[problem->control_offset(k) + nq]);
  }
  return s;
}

CoupledMpcController::CoupledMpcController(const RobotModel& robot,
                                           const ControllerSettings& settings,
                                           const PerceptionSettings& perception,
                                           const CoupledMpcOptions& options)
    : Controller(robot, settings.dt) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("coupled-mpc: " + why);
  if (!settings.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  if (!perception.IsValid(&why)) throw std::invalid_argument("perception: " + why);
  impl_ = std::make_unique<Impl>(robot, settings, perception, options);
}

CoupledMpcController::~CoupledMpcController() = default;
const CoupledMpcOptions& CoupledMpcController::options() const { return impl_->options; }
const SphereSet& CoupledMpcController::spheres() const { return *impl_->spheres; }
const StagewiseProblem* CoupledMpcController::last_problem() const { return impl_->problem.get(); }
const Eigen::VectorXd& CoupledMpcController::last_guess() const {
  return impl_->horizon.last_guess();
}
const std::vector<SpherePlanes>& CoupledMpcController::last_planes() const {
  return impl_->task.planes;
}
double CoupledMpcController::last_max_slack() const { return impl_->max_slack; }

void CoupledMpcController::DoReset(const Task& task, const ChainConfiguration& start) {
  Impl& m = *impl_;
  m.kinematics.Update(TimeDomainState(start));
  m.tracker =
      ReferenceTracker(task, MpcTrackedPoint(task, start, m.kinematics.tool().translation()));
  m.SetUpTask(task, start);
  m.horizon.Reset();
  m.problem.reset();
  m.max_slack = 0.0;
}

ControlCommand CoupledMpcController::DoStep(const Observation& obs) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  ControlCommand cmd;
  cmd.u = Eigen::VectorXd::Zero(robot().num_stages());
  cmd.cloud_points = static_cast<int>(obs.cloud.cols());
  m.tree.Rebuild(obs.cloud);
  const auto t1 = Clock::now();
  cmd.timing.perception_us = Us(t0, t1);

  const Eigen::VectorXd s0 = TimeDomainState(obs.measured);
  m.kinematics.Update(s0);
  cmd.unusable_regions = m.BuildPlanes();
  const auto t2 = Clock::now();
  cmd.timing.regions_us = Us(t1, t2);

  SetMpcReferences(&m.tracker, task(), obs.stage,
                   MpcTrackedPoint(task(), obs.measured, m.kinematics.tool().translation()),
                   m.options.reference, &m.task, &cmd);
  m.problem = std::make_unique<StagewiseProblem>(BuildTimeDomainProblem(m.robot, s0, m.task));
  const auto t3 = Clock::now();
  cmd.timing.setup_us = Us(t2, t3);

  m.horizon.Solve(*m.problem, m.task.dts, robot().num_stages(), &cmd);
  m.max_slack = cmd.stopped ? 0.0 : m.MaxSlack(m.horizon.last_result());
  cmd.plan_slack = m.max_slack;
  cmd.timing.total_us = Us(t0, Clock::now());
  return cmd;
}

}  // namespace spatialchain
