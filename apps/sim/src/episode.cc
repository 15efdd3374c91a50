#include "spatialchain/sim/episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/report/replay.h"
#include "spatialchain/report/replay_robot.h"
#include "spatialchain/report/report.h"
#include "spatialchain/sim/ground_truth.h"
#include "spatialchain/sim/plant.h"
#include "spatialchain/sim/sensor.h"
#include "spatialchain/sim/statistics.h"

namespace spatialchain {
namespace {

double RotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

ChainConfiguration StartConfiguration(const Scenario& sc, const RobotModel& robot) {
  ChainConfiguration config = ChainConfiguration::Neutral(robot);
  config.x = sc.task.start_base.x();
  config.y = sc.task.start_base.y();
  config.yaw = sc.task.start_base.z();
  if (sc.task.start_joints.size() > 0) {
    if (sc.task.start_joints.size() != robot.num_joints()) {
      throw std::invalid_argument(sc.source + ": task.start.joints: expected " +
                                  std::to_string(robot.num_joints()) + " values, got " +
                                  std::to_string(sc.task.start_joints.size()));
    }
    config.q = sc.task.start_joints;
  }
  config.Validate(robot);
  return config;
}

RobotModel LoadScenarioRobot(const Scenario& sc) {
  RobotLoadOptions lo;
  lo.tip = sc.robot_tip;
  lo.sidecar = sc.robot_sidecar;
  return LoadRobotModel(sc.robot_urdf, lo);
}

std::string DescribeContact(const std::string& kind, const std::string& link,
                            const std::string& other) {
  if (kind == "floor") return link + " touches the floor";
  if (kind == "self") return link + " touches link '" + other + "'";
  return link + " touches obstacle '" + other + "'";
}

PlantSettings MakePlantSettings(const SimulationSettings& s) {
  PlantSettings p;
  p.command_noise = s.command_noise;
  p.delay_steps = s.delay_steps;
  p.seed = s.seed;
  return p;
}

// The full map an offline controller may ask for: the static obstacles (moving ones are not
// known in advance).
PriorMap StaticMap(const std::vector<WorldBox>& obstacles) {
  PriorMap map;
  for (const auto& o : obstacles) {
    if (!o.velocity.isZero()) continue;
    map.boxes.push_back(PriorBox{o.center, o.half_extents, o.yaw, o.label});
  }
  return map;
}

// The state of one running episode; each phase of a tick is one method.
class EpisodeRun {
 public:
  EpisodeRun(const Scenario& sc, const EpisodeOptions& options)
      : sc_(sc), options_(options), robot_(LoadScenarioRobot(sc)) {
    settings_ = sc.controller;
    if (options.controller) settings_.id = *options.controller;
    if (options.backend) settings_.backend = *options.backend;
    controller_ = MakeController(settings_.id, robot_, settings_, sc.perception);
    if (options.force_solver_failure) {
      auto* ours = dynamic_cast<SpatialChainController*>(controller_.get());
      if (ours == nullptr) throw std::invalid_argument("force_solver_failure needs spatial-chain");
      ours->set_force_failure(true);
    }
    sensor_ = MakeSensor(sc.sensor, robot_, sc.perception.radius, sc.perception.resolution);
    plant_.emplace(robot_, MakePlantSettings(sc.simulation), settings_.dt);
    GroundTruthOptions gto;
    gto.min_samples = sc.simulation.substeps;
    truth_.emplace(robot_, gto);
    config_ = StartConfiguration(sc, robot_);
    const ClearanceReport start = truth_->Check(config_, sc.obstacles, 0.0);
    if (start.contact) {
      throw std::invalid_argument(sc.source + ": the start pose is in collision (" +
                                  DescribeContact(start.kind, start.link, start.obstacle) + ")");
    }
    if (controller_->wants_prior_map()) controller_->SetPriorMap(StaticMap(sc.obstacles));
    controller_->Reset(sc.task, config_);
    const PlanningReport plan = controller_->planning();
    r_.planning_ms = plan.ms;
    if (!plan.success) r_.termination = plan.reason;  // the controller stops from here on
    r_.scenario = sc.name;
    r_.controller = controller_->id();
    r_.backend = settings_.backend;
    r_.min_clearance = start.min_clearance;
    tool_ = ToolPose(config_);
    if (options.record_replay) StartReplay();
  }

  EpisodeResult Run();

 private:
  Eigen::Isometry3d ToolPose(const ChainConfiguration& c) {
    Eigen::Isometry3d tool;
    ForwardKinematics(robot_, c, &bodies_, &tool);
    return tool;
  }
  bool TaskDone();
  Observation Observe();
  void StartReplay();
  void RecordReplay(const Observation& obs, const ControlCommand& cmd, double clearance);
  double CheckPeriod(const Eigen::VectorXd& u);
  void Act(const ControlCommand& cmd);
  void Finish();

  const Scenario& sc_;
  const EpisodeOptions& options_;
  RobotModel robot_;
  ControllerSettings settings_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Sensor> sensor_;
  std::optional<Plant> plant_;
  std::optional<GroundTruth> truth_;
  ChainConfiguration config_;
  Eigen::Isometry3d tool_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> bodies_;
  SensorReading reading_;
  int stage_ = 0;
  double t_ = 0.0;
  EpisodeResult r_;
  std::vector<double> step_ms_, solve_ms_;
  Observation last_obs_;
  ControlCommand cmd_;  // reused every tick (Controller::Step into it)
};

void EpisodeRun::StartReplay() {
  auto replay = std::make_shared<report::ReplayData>();
  replay->scenario = sc_.name;
  replay->robot = robot_.name;
  replay->dt = settings_.dt;
  replay->margin = settings_.region_margin;
  replay->links = report::ReplayLinks(robot_);
  for (const WorldBox& b : sc_.obstacles) {
    report::ReplayObstacle o;
    o.center = {b.center.x(), b.center.y(), b.center.z()};
    o.half_extents = {b.half_extents.x(), b.half_extents.y(), b.half_extents.z()};
    o.yaw = b.yaw;
    o.velocity = {b.velocity.x(), b.velocity.y(), b.velocity.z()};
    o.label = b.label;
    replay->obstacles.push_back(o);
  }
  for (const Eigen::Vector3d& p : sc_.task.reference)
    replay->reference.push_back({p.x(), p.y(), p.z()});
  r_.replay = std::move(replay);
}

// One replay frame of the tick that just ran (before the plant moved the robot).
void EpisodeRun::RecordReplay(const Observation& obs, const ControlCommand& cmd, double clearance) {
  report::ReplayFrame f;
  f.t = obs.time;
  f.link_poses = report::ReplayLinkPoses(robot_, obs.measured);
  const Eigen::Vector3d carrot =
      sc_.task.base_task() ? Eigen::Vector3d(cmd.carrot.x(), cmd.carrot.y(), 0.0) : cmd.tool_carrot;
  f.carrot = {carrot.x(), carrot.y(), carrot.z()};
  const Eigen::Index n = obs.cloud.cols();
  const Eigen::Index stride =
      std::max<Eigen::Index>(1, n / std::max(1, options_.replay_cloud_points));
  for (Eigen::Index i = 0; i < n; i += stride) {
    f.cloud.push_back({obs.cloud(0, i), obs.cloud(1, i), obs.cloud(2, i)});
  }
  if (const auto* ours = dynamic_cast<const SpatialChainController*>(controller_.get())) {
    f.regions.resize(robot_.bodies.size());
    const auto& regions = ours->last_regions();
    const auto& bodies = ours->last_region_bodies();
    for (std::size_t k = 0; k < regions.size() && k < bodies.size(); ++k) {
      report::ReplayPolytope& poly = f.regions[bodies[k]];
      for (int c = 0; c < regions[k].vertices.cols(); ++c) {
        const Eigen::Vector3d v = regions[k].vertices.col(c);
        poly.vertices.push_back({v.x(), v.y(), v.z()});
      }
      poly.faces = regions[k].faces;
    }
  }
  f.clearance = clearance;
  f.contact = r_.contact;
  r_.replay->frames.push_back(std::move(f));
}

// Goal / stage checks at the start of a step (the simulator's, on the true configuration).
bool EpisodeRun::TaskDone() {
  const Task& task = sc_.task;
  if (task.base_task()) {
    if ((Eigen::Vector2d(config_.x, config_.y) - task.goal).norm() > task.goal_tolerance)
      return false;
    r_.success = true;
    r_.termination = "goal reached";
    return true;
  }
  while (stage_ < static_cast<int>(task.targets.size())) {
    const TaskTarget& tg = task.targets[stage_];
    if ((tool_.translation() - tg.tool_pose.translation()).norm() > tg.position_tolerance ||
        RotationDistance(tool_.linear(), tg.tool_pose.linear()) > tg.orientation_tolerance) {
      break;
    }
    r_.stages_reached = ++stage_;
  }
  if (stage_ < static_cast<int>(task.targets.size())) return false;
  r_.success = true;
  r_.termination = "all stages reached";
  return true;
}

Observation EpisodeRun::Observe() {
  sensor_->Sense(sc_.obstacles, config_, t_, &reading_);
  Observation obs;
  obs.time = t_;
  obs.measured = config_;
  obs.cloud = reading_.cloud;
  obs.sensor_origins = reading_.origins;
  obs.stage = stage_;
  return obs;
}

// The ground truth over the period [t, t + dt] under the applied command (continuous, on the
// plant's own motion); records the first contact. Returns the period's minimum clearance.
double EpisodeRun::CheckPeriod(const Eigen::VectorXd& u) {
  Motion m;
  m.t0 = t_;
  m.t1 = t_ + settings_.dt;
  m.at = [this, &u](double t, ChainConfiguration* out) {
    *out = plant_->Advance(config_, u, t - t_);
  };
  // Advance moves the base along its heading at the start of the period (StepConfiguration).
  m.base_speed = std::hypot(u[0], u[1]);
  m.yaw_rate = std::abs(u[2]);
  m.joint_rates = u.tail(robot_.num_joints()).cwiseAbs();
  const auto start = std::chrono::steady_clock::now();
  const ClearanceReport gt = truth_->CheckMotion(m, sc_.obstacles);
  r_.ground_truth_ms +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  r_.checked_intervals += gt.intervals;
  if (gt.contact && !r_.contact) {
    r_.contact = true;
    r_.contact_body = gt.body;
    r_.contact_link = gt.link;
    r_.contact_obstacle = gt.obstacle;
    r_.contact_kind = gt.kind;
    r_.contact_time = gt.time;
  }
  r_.min_clearance = std::min(r_.min_clearance, gt.min_clearance);
  return gt.min_clearance;
}

// The plant applies the command for one period; the ground truth checks the motion.
void EpisodeRun::Act(const ControlCommand& cmd) {
  const AppliedCommand applied = plant_->Apply(cmd.u, cmd.stopped, config_);
  const double dt = settings_.dt;
  const ChainConfiguration next = plant_->Advance(config_, applied.u, dt);
  const double clearance = CheckPeriod(applied.u);
  if (r_.replay) RecordReplay(last_obs_, cmd, clearance);
  if (options_.record_steps) {
    StepRecord rec;
    rec.t = t_;
    rec.config = config_;
    rec.u = applied.u;
    rec.stopped = cmd.stopped;
    rec.scale = cmd.scale;
    rec.status = cmd.stopped ? "stopped: " + cmd.reason : ToString(cmd.status);
    rec.solver_id = cmd.solver_id;
    rec.iterations = cmd.iterations;
    rec.timing = cmd.timing;
    rec.overrun = cmd.overrun;
    rec.stuck = cmd.stuck;
    rec.recovering = cmd.recovering;
    rec.clipped = applied.velocity_clipped || applied.position_clipped;
    rec.clearance = clearance;
    rec.stage = stage_;
    rec.relaxed_links = cmd.relaxed_links;
    rec.cloud_points = cmd.cloud_points;
    rec.clamped_planes = cmd.clamped_planes;
    rec.region_clearance = cmd.region_clearance;
    rec.detour_deg = cmd.detour_deg;
    rec.plan_slack = cmd.plan_slack;
    r_.log.push_back(std::move(rec));
  }
  const Eigen::Isometry3d next_tool = ToolPose(next);
  r_.path_length += sc_.task.base_task() ? std::hypot(next.x - config_.x, next.y - config_.y)
                                         : (next_tool.translation() - tool_.translation()).norm();
  config_ = next;
  tool_ = next_tool;
  t_ += dt;
  ++r_.steps;
}

void EpisodeRun::Finish() {
  if (r_.termination.empty()) r_.termination = "time limit";
  if (r_.contact) r_.success = false;
  r_.time = t_;
  r_.final_config = config_;
  const Task& task = sc_.task;
  if (task.base_task()) {
    r_.goal_distance = (Eigen::Vector2d(config_.x, config_.y) - task.goal).norm();
  } else if (stage_ < static_cast<int>(task.targets.size())) {
    r_.goal_distance = (tool_.translation() - task.targets[stage_].tool_pose.translation()).norm();
  }
  r_.velocity_clips = plant_->velocity_clips();
  r_.position_clips = plant_->position_clips();
  // An episode without steps (a step limit of 0) reports zero times.
  auto quantile = [](const std::vector<double>& v, double q) {
    return v.empty() ? 0.0 : Quantile(v, q);
  };
  r_.step_p50_ms = quantile(step_ms_, 0.5);
  r_.step_p99_ms = quantile(step_ms_, 0.99);
  r_.solve_p50_ms = quantile(solve_ms_, 0.5);
}

EpisodeResult EpisodeRun::Run() {
  for (int step = 0; t_ < sc_.task.time_limit - 1e-12; ++step) {
    if (options_.max_steps >= 0 && step >= options_.max_steps) {
      r_.termination = "step limit";
      break;
    }
    if (TaskDone()) break;
    last_obs_ = Observe();
    controller_->Step(last_obs_, &cmd_);
    const ControlCommand& cmd = cmd_;
    if (options_.on_step) options_.on_step(step, *controller_, cmd);
    r_.stops += cmd.stopped ? 1 : 0;
    r_.solve_failures += cmd.status != SolveStatus::kSolved ? 1 : 0;
    r_.overruns += cmd.overrun ? 1 : 0;
    if (cmd.stuck) {
      ++r_.stuck_events;
      r_.stuck_time += sc_.controller.stuck_time;
    }
    if (cmd.recovering) r_.stuck_time += settings_.dt;
    r_.slack_ticks += cmd.plan_slack > kSlackTickThreshold ? 1 : 0;
    r_.max_plan_slack = std::max(r_.max_plan_slack, cmd.plan_slack);
    step_ms_.push_back(cmd.timing.total_us * 1e-3);
    solve_ms_.push_back(cmd.timing.solve_us * 1e-3);
    Act(cmd);
    if (r_.contact) {
      r_.termination =
          "contact: " + DescribeContact(r_.contact_kind, r_.contact_link, r_.contact_obstacle);
      break;
    }
  }
  Finish();
  return std::move(r_);
}

}  // namespace

EpisodeResult RunEpisode(const Scenario& sc, const EpisodeOptions& options) {
  EpisodeRun run(sc, options);
  return run.Run();
}

void WriteEpisodeSummaryJson(const EpisodeResult& r, const std::string& path) {
  nlohmann::json j = {{"scenario", r.scenario},
                      {"controller", r.controller},
                      {"backend", r.backend},
                      {"success", r.success},
                      {"contact", r.contact},
                      {"termination", r.termination},
                      {"time_s", r.time},
                      {"path_length_m", r.path_length},
                      {"goal_distance_m", r.goal_distance},
                      {"min_clearance_m", r.min_clearance},
                      {"step_p50_ms", r.step_p50_ms},
                      {"step_p99_ms", r.step_p99_ms},
                      {"solve_p50_ms", r.solve_p50_ms},
                      {"planning_ms", r.planning_ms},
                      {"steps", r.steps},
                      {"solve_failures", r.solve_failures},
                      {"stops", r.stops},
                      {"stages_reached", r.stages_reached},
                      {"overruns", r.overruns},
                      {"stuck_events", r.stuck_events},
                      {"stuck_time_s", r.stuck_time},
                      {"slack_ticks", r.slack_ticks},
                      {"max_plan_slack_m", r.max_plan_slack},
                      {"velocity_clips", r.velocity_clips},
                      {"position_clips", r.position_clips},
                      {"checked_intervals", r.checked_intervals},
                      {"ground_truth_ms", r.ground_truth_ms}};
  if (r.contact) {
    j["contact_body"] = r.contact_body;
    j["contact_link"] = r.contact_link;
    j["contact_obstacle"] = r.contact_obstacle;
    j["contact_kind"] = r.contact_kind;
    j["contact_time_s"] = r.contact_time;
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << j.dump(2) << "\n";
}

void WriteEpisodeStepsCsv(const EpisodeResult& r, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "t,x,y,yaw";
  const int nq = r.log.empty() ? 0 : static_cast<int>(r.log[0].config.q.size());
  for (int i = 0; i < nq; ++i) out << ",q" << i + 1;
  const int nu = r.log.empty() ? 0 : static_cast<int>(r.log[0].u.size());
  for (int i = 0; i < nu; ++i) out << ",u" << i;
  // The columns after `status` (the final "end" row leaves them empty: same field count).
  static const std::string kAfterStatus =
      "solver,iterations,step_us,solve_us,regions_us,perception_us,overrun,clipped,stuck,"
      "recovering,clearance,stage,relaxed_links,cloud_points,clamped_planes,region_clearance,"
      "detour_deg,plan_slack";
  out << ",stopped,scale,status," << kAfterStatus << "\n";
  for (const auto& s : r.log) {
    out << fmt::format("{:.4f},{:.6f},{:.6f},{:.6f}", s.t, s.config.x, s.config.y, s.config.yaw);
    for (int i = 0; i < s.config.q.size(); ++i) out << fmt::format(",{:.6f}", s.config.q[i]);
    for (int i = 0; i < s.u.size(); ++i) out << fmt::format(",{:.6f}", s.u[i]);
    std::string status = s.status;
    std::replace(status.begin(), status.end(), ',', ';');
    out << fmt::format(
        ",{},{:.3f},\"{}\",{},{},{:.1f},{:.1f},{:.1f},{:.1f},{},{},{},{},{:.5f},{},{},{},{},{:.5f},"
        "{:.0f},{:.5f}\n",
        s.stopped ? 1 : 0, s.scale, status, s.solver_id, s.iterations, s.timing.total_us,
        s.timing.solve_us, s.timing.regions_us, s.timing.perception_us, s.overrun ? 1 : 0,
        s.clipped ? 1 : 0, s.stuck ? 1 : 0, s.recovering ? 1 : 0, s.clearance, s.stage,
        s.relaxed_links, s.cloud_points, s.clamped_planes, s.region_clearance, s.detour_deg,
        s.plan_slack);
  }
  // The configuration the last period ended in (what `audit` needs to replay that period):
  // configuration columns only, status "end".
  if (r.log.empty()) return;
  const ChainConfiguration& f = r.final_config;
  out << fmt::format("{:.4f},{:.6f},{:.6f},{:.6f}", r.time, f.x, f.y, f.yaw);
  for (int i = 0; i < f.q.size(); ++i) out << fmt::format(",{:.6f}", f.q[i]);
  for (int i = 0; i < nu + 2; ++i) out << ",";
  out << ",\"end\""
      << std::string(std::count(kAfterStatus.begin(), kAfterStatus.end(), ',') + 1, ',') << "\n";
}

std::string WriteEpisodeFolder(const EpisodeResult& r, const std::string& dir,
                               std::string* warning) {
  std::filesystem::create_directories(dir);
  WriteEpisodeSummaryJson(r, dir + "/summary.json");
  WriteEpisodeStepsCsv(r, dir + "/steps.csv");
  if (r.replay) report::WriteReplay(*r.replay, dir + "/replay.json");
  try {
    return report::WriteEpisodeReport(dir);
  } catch (const std::exception& e) {
    if (warning) *warning = e.what();
    return "";
  }
}

std::string FormatEpisodeSummary(const EpisodeResult& r) {
  return fmt::format(
             "scenario {} with {} ({}): {}\n  success {}  contact {}  time {:.2f} s  path length "
             "{:.2f} m\n"
             "  min clearance {:.3f} m  step p50 {:.2f} ms  p99 {:.2f} ms  (solve p50 {:.2f} ms)\n"
             "  steps {}  solve failures {}  stops {}  stages reached {}  overruns {}  stuck "
             "events {}\n",
             r.scenario, r.controller, r.backend, r.termination, r.success ? "yes" : "no",
             r.contact ? "YES" : "no", r.time, r.path_length, r.min_clearance, r.step_p50_ms,
             r.step_p99_ms, r.solve_p50_ms, r.steps, r.solve_failures, r.stops, r.stages_reached,
             r.overruns, r.stuck_events) +
         (r.planning_ms > 0.0
              ? fmt::format("  planning {:.0f} ms (offline at Reset, not a control step)\n",
                            r.planning_ms)
              : "");
}

}  // namespace spatialchain
