#include "spatialchain/apps/episode.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "spatialchain/apps/ground_truth.h"
#include "spatialchain/apps/statistics.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain {
namespace {

std::vector<double> ArcLengths(const std::vector<Eigen::Vector3d>& path) {
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  return s;
}

Eigen::Vector3d PointAt(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& s,
                        double arc) {
  if (path.size() == 1 || arc <= 0.0) return path.front();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (arc <= s[i] || i + 1 == path.size()) {
      const double len = s[i] - s[i - 1];
      const double f = len > 0 ? std::clamp((arc - s[i - 1]) / len, 0.0, 1.0) : 1.0;
      return path[i - 1] + f * (path[i] - path[i - 1]);
    }
  }
  return path.back();
}

// Arc length of the tool reference's vertex closest to each target (targets sit on vertices).
std::vector<double> TargetArcs(const ScenarioTask& task) {
  const auto s = ArcLengths(task.reference);
  std::vector<double> out;
  std::size_t from = 0;
  for (const auto& t : task.targets) {
    std::size_t best = from;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t i = from; i < task.reference.size(); ++i) {
      const double d = (task.reference[i] - t.tool_pose.translation()).norm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    out.push_back(s[best]);
    from = best;
  }
  return out;
}

double RotationDistance(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

Eigen::Vector3d CarrotOnPolyline(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p,
                                 double lookahead, double max_arc, double* progress) {
  if (path.empty()) throw std::invalid_argument("CarrotOnPolyline: empty path");
  const auto s = ArcLengths(path);
  double best_arc = *progress, best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (s[i] < *progress - 0.5) continue;
    const Eigen::Vector3d d = path[i] - path[i - 1];
    const double len2 = d.squaredNorm();
    const double f = len2 > 0 ? std::clamp((p - path[i - 1]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double arc = s[i - 1] + f * std::sqrt(len2);
    if (arc < *progress - 0.5) continue;
    const double dist = (path[i - 1] + f * d - p).norm();
    if (dist < best_d) {
      best_d = dist;
      best_arc = arc;
    }
  }
  *progress = std::min(std::max(*progress, best_arc), max_arc);
  return PointAt(path, s, std::min(*progress + lookahead, max_arc));
}

EpisodeResult RunEpisode(const Scenario& sc, const EpisodeOptions& options) {
  RobotLoadOptions lo;
  lo.tip = sc.robot_tip;
  lo.sidecar = sc.robot_sidecar;
  const RobotModel robot = LoadRobotModel(sc.robot_urdf, lo);
  ControllerSettings settings = sc.controller;
  if (options.backend) settings.backend = *options.backend;
  ReactiveController controller(robot, settings, sc.perception);
  controller.set_force_failure(options.force_solver_failure);
  const GroundTruth truth(robot);

  EpisodeResult r;
  r.scenario = sc.name;
  r.backend = settings.backend;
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
  const ClearanceReport start = truth.Check(config, sc.obstacles, 0.0);
  if (start.contact) {
    throw std::invalid_argument(sc.source + ": the start pose is in collision (" + start.body +
                                " touches obstacle '" + start.obstacle + "')");
  }
  r.min_clearance = start.min_clearance;

  const double dt = settings.dt;
  const int substeps = std::max(5, sc.simulation.substeps);
  std::mt19937 rng(sc.simulation.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::deque<Eigen::VectorXd> pending;
  const Eigen::VectorXd posture = config.q;
  const bool base_task = sc.task.kind == ScenarioTask::Kind::kBaseGoal;
  std::vector<Eigen::Vector3d> reference = sc.task.reference;
  if (base_task && reference.empty()) {
    reference = {Eigen::Vector3d(config.x, config.y, 0.0),
                 Eigen::Vector3d(sc.task.goal.x(), sc.task.goal.y(), 0.0)};
  }
  if (!base_task && (reference.empty() || sc.task.targets.empty())) {
    throw std::invalid_argument(sc.source + ": a tool_targets task needs a reference and targets");
  }
  const std::vector<double> target_arcs = base_task ? std::vector<double>{} : TargetArcs(sc.task);
  const std::vector<double> ref_arcs = ArcLengths(reference);
  const double path_end = ref_arcs.back();
  double progress = 0.0;
  int stage = 0;
  std::vector<double> step_ms, solve_ms;
  double t = 0.0;
  Eigen::Isometry3d tool;
  std::vector<Eigen::Isometry3d> bodies;
  ForwardKinematics(robot, config, &bodies, &tool);

  for (int step = 0; t < sc.task.time_limit - 1e-12; ++step) {
    if (options.max_steps >= 0 && step >= options.max_steps) {
      r.termination = "step limit";
      break;
    }
    // Goal / stage checks at the start of the step.
    if (base_task) {
      if ((Eigen::Vector2d(config.x, config.y) - sc.task.goal).norm() <= sc.task.goal_tolerance) {
        r.success = true;
        r.termination = "goal reached";
        break;
      }
    } else {
      while (stage < static_cast<int>(sc.task.targets.size())) {
        const TaskTarget& tg = sc.task.targets[stage];
        if ((tool.translation() - tg.tool_pose.translation()).norm() <= tg.position_tolerance &&
            RotationDistance(tool.linear(), tg.tool_pose.linear()) <= tg.orientation_tolerance) {
          ++stage;
          r.stages_reached = stage;
        } else {
          break;
        }
      }
      if (stage == static_cast<int>(sc.task.targets.size())) {
        r.success = true;
        r.termination = "all stages reached";
        break;
      }
    }
    TrackingTarget target;
    target.posture = posture;
    if (base_task) {
      const Eigen::Vector3d c =
          CarrotOnPolyline(reference, Eigen::Vector3d(config.x, config.y, 0.0), sc.task.lookahead,
                           path_end, &progress);
      target.base_xy = c.head<2>();
      if (sc.controller.guide_distance > 0.0) {
        target.base_guide_goal =
            PointAt(reference, ref_arcs,
                    std::min(progress + sc.controller.guide_distance, path_end))
                .head<2>();
      }
    } else {
      const Eigen::Vector3d c = CarrotOnPolyline(reference, tool.translation(), sc.task.lookahead,
                                                 target_arcs[stage], &progress);
      Eigen::Isometry3d pose = sc.task.targets[stage].tool_pose;
      pose.translation() = c;
      target.tool_pose = pose;
      if (sc.controller.tool_guide) {
        target.tool_guide_goal =
            PointAt(reference, ref_arcs,
                    std::min(progress + std::max(sc.controller.guide_distance, sc.task.lookahead),
                             target_arcs[stage]));
      }
    }

    const ControlCommand cmd = controller.Step(config, sc.obstacles, t, target);
    if (options.on_step) options.on_step(step, controller, cmd);
    if (cmd.stopped) ++r.stops;
    if (cmd.status != SolveStatus::kSolved) ++r.solve_failures;
    step_ms.push_back(cmd.total_us * 1e-3);
    solve_ms.push_back(cmd.solve_us * 1e-3);

    // Actuation: delay and noise, then the kinematic integration.
    pending.push_back(cmd.u);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(robot.num_stages());
    if (static_cast<int>(pending.size()) > sc.simulation.delay_steps) {
      u = pending.front();
      pending.pop_front();
    }
    if (sc.simulation.command_noise > 0 && !cmd.stopped) {
      for (int i = 0; i < u.size(); ++i) u[i] += sc.simulation.command_noise * noise(rng);
    }
    double clearance = std::numeric_limits<double>::infinity();
    ChainConfiguration next = config;
    for (int s = 1; s <= substeps; ++s) {
      const double tau = dt * s / substeps;
      next = StepConfiguration(robot, config, u, tau);
      const ClearanceReport gt = truth.Check(next, sc.obstacles, t + tau);
      clearance = std::min(clearance, gt.min_clearance);
      if (gt.contact && !r.contact) {
        r.contact = true;
        r.contact_body = gt.body;
        r.contact_obstacle = gt.obstacle;
      }
    }
    r.min_clearance = std::min(r.min_clearance, clearance);
    if (options.record_steps) {
      StepRecord rec;
      rec.t = t;
      rec.config = config;
      rec.u = u;
      rec.stopped = cmd.stopped;
      rec.scale = cmd.scale;
      rec.status = cmd.stopped ? "stopped: " + cmd.reason : ToString(cmd.status);
      rec.iterations = cmd.iterations;
      rec.step_us = cmd.total_us;
      rec.solve_us = cmd.solve_us;
      rec.regions_us = cmd.regions_us;
      rec.perception_us = cmd.perception_us;
      rec.clearance = clearance;
      rec.stage = stage;
      rec.relaxed_links = cmd.relaxed_links;
      rec.cloud_points = cmd.cloud_points;
      rec.clamped_planes = cmd.clamped_planes;
      rec.region_clearance = cmd.region_clearance;
      rec.detour_deg = cmd.detour_deg;
      r.log.push_back(rec);
    }
    Eigen::Isometry3d next_tool;
    ForwardKinematics(robot, next, &bodies, &next_tool);
    r.path_length += base_task ? std::hypot(next.x - config.x, next.y - config.y)
                               : (next_tool.translation() - tool.translation()).norm();
    config = next;
    tool = next_tool;
    t += dt;
    ++r.steps;
    if (r.contact) {
      r.termination = "contact: " + r.contact_body + " with '" + r.contact_obstacle + "'";
      break;
    }
  }
  if (r.termination.empty()) r.termination = "time limit";
  if (r.contact) r.success = false;
  r.time = t;
  // An episode without steps (a step limit of 0) reports zero times.
  auto quantile = [](const std::vector<double>& v, double q) {
    return v.empty() ? 0.0 : Quantile(v, q);
  };
  r.step_p50_ms = quantile(step_ms, 0.5);
  r.step_p99_ms = quantile(step_ms, 0.99);
  r.solve_p50_ms = quantile(solve_ms, 0.5);
  return r;
}

void WriteEpisodeSummaryJson(const EpisodeResult& r, const std::string& path) {
  nlohmann::json j = {{"scenario", r.scenario},
                      {"backend", r.backend},
                      {"success", r.success},
                      {"contact", r.contact},
                      {"termination", r.termination},
                      {"time_s", r.time},
                      {"path_length_m", r.path_length},
                      {"min_clearance_m", r.min_clearance},
                      {"step_p50_ms", r.step_p50_ms},
                      {"step_p99_ms", r.step_p99_ms},
                      {"solve_p50_ms", r.solve_p50_ms},
                      {"steps", r.steps},
                      {"solve_failures", r.solve_failures},
                      {"stops", r.stops},
                      {"stages_reached", r.stages_reached}};
  if (r.contact) {
    j["contact_body"] = r.contact_body;
    j["contact_obstacle"] = r.contact_obstacle;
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
  out << ",stopped,scale,status,iterations,step_us,solve_us,regions_us,perception_us,clearance,"
         "stage,"
         "relaxed_links,cloud_points,clamped_planes,region_clearance,detour_deg\n";
  for (const auto& s : r.log) {
    out << fmt::format("{:.4f},{:.6f},{:.6f},{:.6f}", s.t, s.config.x, s.config.y, s.config.yaw);
    for (int i = 0; i < s.config.q.size(); ++i) out << fmt::format(",{:.6f}", s.config.q[i]);
    for (int i = 0; i < s.u.size(); ++i) out << fmt::format(",{:.6f}", s.u[i]);
    std::string status = s.status;
    std::replace(status.begin(), status.end(), ',', ';');
    out << fmt::format(
        ",{},{:.3f},\"{}\",{},{:.1f},{:.1f},{:.1f},{:.1f},{:.5f},{},{},{},{},{:.5f},{:.0f}\n",
        s.stopped ? 1 : 0, s.scale, status, s.iterations, s.step_us, s.solve_us, s.regions_us,
        s.perception_us, s.clearance, s.stage, s.relaxed_links, s.cloud_points, s.clamped_planes,
        s.region_clearance, s.detour_deg);
  }
}

std::string FormatEpisodeSummary(const EpisodeResult& r) {
  return fmt::format(
      "scenario {} with {}: {}\n  success {}  contact {}  time {:.2f} s  path length {:.2f} m\n"
      "  min clearance {:.3f} m  step p50 {:.2f} ms  p99 {:.2f} ms  (solve p50 {:.2f} ms)\n"
      "  steps {}  solve failures {}  stops {}  stages reached {}\n",
      r.scenario, r.backend, r.termination, r.success ? "yes" : "no", r.contact ? "YES" : "no",
      r.time, r.path_length, r.min_clearance, r.step_p50_ms, r.step_p99_ms, r.solve_p50_ms, r.steps,
      r.solve_failures, r.stops, r.stages_reached);
}

}  // namespace spatialchain
