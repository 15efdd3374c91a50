// SpatialChainController's guidance: the carrot on the reference this tick, moved by the local
// guides (base: a floor grid, tool: a 3-D grid) and by stuck recovery, and the task's costs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "spatial_chain_impl.h"

namespace spatialchain {

ToolGuideOptions SpatialChainController::Impl::MakeToolGuideOptions(const ControllerSettings& c) {
  ToolGuideOptions g;
  g.resolution = c.tool_guide_resolution;
  g.inflation = c.tool_guide_inflation;
  g.margin = c.tool_guide_margin;
  return g;
}

// The tracked point's progress; at a stuck event (base tasks) the pocket ahead — the way the
// base was heading, its last guided carrot, else the plain one — becomes an obstacle of the
// guide and the base backs off along its own path for recovery_time.
void SpatialChainController::Impl::WatchProgress(const Observation& obs,
                                                 const Eigen::Vector2d& point,
                                                 const Eigen::Vector2d& plain_carrot,
                                                 ControlCommand* cmd) {
  if (!monitor.Update(obs.time, tracker.progress(), point, last_moving)) return;
  cmd->stuck = true;
  const Eigen::Vector2d towards =
      has_heading && (heading_carrot - point).norm() > 1e-6 ? heading_carrot : plain_carrot;
  if (!tracker.reference().empty() && settings.guide_distance > 0.0 &&
      (towards - point).norm() > 1e-6) {
    const Eigen::Vector2d ahead = (towards - point).normalized();
    pockets.emplace_back(point + (settings.pocket_radius + 0.3) * ahead, obs.time);
    recover_until = obs.time + settings.recovery_time;
    backoff_target = monitor.BackAlongPath(settings.backoff_distance);
  }
}

// Virtual obstacle points on the discs of the remembered pockets (base and arm heights).
void SpatialChainController::Impl::AddPockets(double time, double res, double low, double high,
                                              int* count) {
  const int r = static_cast<int>(std::ceil(settings.pocket_radius / res));
  for (const auto& [centre, seen_at] : pockets) {
    if (time - seen_at > settings.guide_memory) continue;
    for (int i = -r; i <= r; ++i) {
      for (int j = -r; j <= r; ++j) {
        const Eigen::Vector2d p = centre + res * Eigen::Vector2d(i, j);
        if ((p - centre).norm() > settings.pocket_radius) continue;
        if (*count + 2 > guide_cloud.cols()) guide_cloud.conservativeResize(3, 2 * (*count + 2));
        guide_cloud.col((*count)++) = Eigen::Vector3d(p.x(), p.y(), low);
        guide_cloud.col((*count)++) = Eigen::Vector3d(p.x(), p.y(), high);
      }
    }
  }
}

void SpatialChainController::Impl::AddGuidePoint(const Eigen::Vector3d& p, int* count) {
  if (*count + 1 > guide_cloud.cols()) guide_cloud.conservativeResize(3, 2 * (*count + 1));
  guide_cloud.col((*count)++) = p;
}

// Each moving obstacle's footprint (grid at the guide resolution) where it is and swept along
// its velocity over track_horizon, at base height and, when it reaches up there, arm height.
void SpatialChainController::Impl::AddMovingObstacles(double res, double low_top, double high_top,
                                                      int* count) {
  for (const TrackedObstacle& o : obstacles.obstacles()) {
    if (!o.moving(obstacles.options())) continue;
    const double sweep = o.velocity.norm() * perception.track_horizon;
    const int k_max = static_cast<int>(std::ceil(sweep / res));
    const Eigen::Vector2d size = o.hi - o.lo;
    const int nx = static_cast<int>(std::ceil(size.x() / res)),
              ny = static_cast<int>(std::ceil(size.y() / res));
    for (int k = 0; k <= k_max; ++k) {
      const Eigen::Vector2d shift =
          k_max == 0 ? Eigen::Vector2d::Zero()
                     : Eigen::Vector2d(o.velocity * perception.track_horizon * k / k_max);
      for (int i = 0; i <= nx; ++i) {
        for (int j = 0; j <= ny; ++j) {
          const Eigen::Vector2d q =
              o.lo + shift +
              Eigen::Vector2d(nx ? size.x() * i / nx : 0.0, ny ? size.y() * j / ny : 0.0);
          if (o.z_lo <= low_top)
            AddGuidePoint(Eigen::Vector3d(q.x(), q.y(), low_top - 1e-3), count);
          if (o.z_hi > low_top)
            AddGuidePoint(Eigen::Vector3d(q.x(), q.y(), high_top - 1e-3), count);
        }
      }
    }
  }
}

// Local guidance (local_guide.h): the carrot follows a grid path through the perceived (and
// remembered) cloud towards the reference point guide_distance ahead.
void SpatialChainController::Impl::GuideBase(const Observation& obs, Eigen::Vector2d* carrot,
                                             ControlCommand* cmd,
                                             const Eigen::Vector2d& guide_goal) {
  double top = 0.0;
  for (const auto& pose : bodies) top = std::max(top, pose.translation().z());
  LocalGuideOptions g;
  g.resolution = settings.guide_resolution;
  g.radius = perception.radius;
  g.low_top = robot.base_height + base_top + settings.guide_margin;
  g.low_half_width = base_radius + settings.guide_margin;
  g.high_top = top + settings.guide_margin + 0.1;
  g.high_half_width = settings.guide_arm_half_width;
  const Eigen::Vector2d base(obs.measured.x, obs.measured.y);
  const double lookahead = (*carrot - base).norm();
  const double res = g.resolution;
  auto key = [](std::int64_t ix, std::int64_t iy) {  // unsigned shift: negative ix is no UB
    return static_cast<std::int64_t>((static_cast<std::uint64_t>(ix) << 32) ^
                                     (static_cast<std::uint64_t>(iy) & 0xffffffffu));
  };
  for (int i = 0; i < obs.cloud.cols(); ++i) {
    const double z = obs.cloud(2, i);
    if (z > g.high_top) continue;
    if (perception.track_obstacles && OnMovingObstacle(obs.cloud.col(i))) continue;
    const auto ix = static_cast<std::int64_t>(std::floor(obs.cloud(0, i) / res));
    const auto iy = static_cast<std::int64_t>(std::floor(obs.cloud(1, i) / res));
    SeenCell& cell = seen[key(ix, iy)];
    (z <= g.low_top ? cell.low : cell.high) = obs.time;
  }
  const double since = obs.time - settings.guide_memory;
  // guide_cloud's columns are its capacity (kept across ticks); the first `count` are used.
  const auto needed = static_cast<Eigen::Index>(2 * seen.size());
  if (guide_cloud.cols() < needed) guide_cloud.resize(3, 2 * needed);
  int count = 0;
  for (const auto& [k, cell] : seen) {
    const double x = (static_cast<double>(k >> 32) + 0.5) * res;
    const double y = (static_cast<double>(static_cast<std::int32_t>(k & 0xffffffff)) + 0.5) * res;
    if (std::abs(x - base.x()) > g.radius + 1.0 || std::abs(y - base.y()) > g.radius + 1.0)
      continue;
    if (cell.low >= since) guide_cloud.col(count++) = Eigen::Vector3d(x, y, g.low_top - 1e-3);
    if (cell.high >= since) guide_cloud.col(count++) = Eigen::Vector3d(x, y, g.high_top - 1e-3);
  }
  AddPockets(obs.time, res, g.low_top - 1e-3, g.high_top - 1e-3, &count);
  if (perception.track_obstacles) AddMovingObstacles(res, g.low_top, g.high_top, &count);
  const LocalGuideResult plan =
      PlanLocalGuide(guide_cloud.leftCols(count), base, guide_goal, lookahead, g, &guide);
  if (plan.ok && (plan.carrot - base).norm() > 1e-6 && lookahead > 1e-6) {
    const Eigen::Vector2d a = (*carrot - base).normalized(), b = (plan.carrot - base).normalized();
    cmd->detour_deg = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) * 180.0 / M_PI;
    *carrot = plan.carrot;
  }
}

// Local guidance (tool_guide.h): the carrot follows a 3-D grid path through the perceived
// cloud towards the reference point ahead, at the plain carrot's distance.
void SpatialChainController::Impl::GuideTool(const Observation& obs, Eigen::Isometry3d* pose,
                                             ControlCommand* cmd,
                                             const Eigen::Vector3d& guide_goal) {
  const Eigen::Vector3d plain = pose->translation();
  const double lookahead = (plain - tool.translation()).norm();
  const ToolGuideResult plan = PlanToolGuide(Cloud(obs), tool.translation(), guide_goal, lookahead,
                                             MakeToolGuideOptions(settings), &tool_guide);
  if (plan.ok && lookahead > 1e-6) {
    const Eigen::Vector3d a = plain - tool.translation(), b = plan.carrot - tool.translation();
    if (b.norm() > 1e-9) cmd->detour_deg = std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
    pose->translation() = plan.carrot;
  }
}

// The costs of this tick without the carrot (control effort and posture) into `task`, whose
// storage is kept: its targets are TrackCarrot's, its constraints AddCollisionConstraints'.
void SpatialChainController::Impl::EffortTask(const Observation& obs) {
  const int n = robot.num_stages();
  const ChainConfiguration& measured = obs.measured;
  task.dt = settings.dt;
  task.control_weights.setConstant(n, settings.control_weight);
  task.control_reference.setZero(n);
  if (posture.size() == robot.num_joints() && settings.posture_weight > 0) {
    for (int i = 0; i < robot.num_joints(); ++i) {
      const double v = robot.joints[i].velocity;
      task.control_reference[3 + i] =
          std::clamp(0.5 * (posture[i] - measured.q[i]) / settings.dt, -v, v);
      task.control_weights[3 + i] = settings.posture_weight;
    }
  }
  task.knot_targets.resize(n + 1);
  task.constraints.clear();
}

namespace {
// The target in `slot`, engaged (its storage kept from an earlier tick).
PoseTarget& Engaged(std::optional<PoseTarget>* slot) { return *slot ? **slot : slot->emplace(); }
}  // namespace

// The carrot on the reference (after the guides) as the base or tool target of this tick.
void SpatialChainController::Impl::TrackCarrot(const Observation& obs, const Task& goal,
                                               ControlCommand* cmd) {
  if (goal.base_task()) {
    const TrackingTarget target = tracker.Next(Eigen::Vector3d(obs.measured.x, obs.measured.y, 0.0),
                                               obs.stage, settings.guide_distance);
    Eigen::Vector2d carrot = *target.base_xy;
    const Eigen::Vector2d base(obs.measured.x, obs.measured.y);
    WatchProgress(obs, base, carrot, cmd);
    if (obs.time < recover_until) {
      carrot = backoff_target;  // back off along the own path; the guide re-plans after
      cmd->recovering = true;
    } else if (settings.guide_distance > 0.0 && target.base_guide_goal) {
      GuideBase(obs, &carrot, cmd, *target.base_guide_goal);
    }
    if (!cmd->recovering) {
      heading_carrot = carrot;
      has_heading = true;
    }
    cmd->carrot = carrot;
    task.tool_target.reset();
    PoseTarget& t = Engaged(&task.knot_targets[3]);
    t.pose = Eigen::Isometry3d::Identity();
    t.pose.translation() = Eigen::Vector3d(carrot.x(), carrot.y(), robot.base_height);
    t.components = PoseComponents::kPosition;
    t.weights.resize(3);
    t.weights << settings.base_weight, settings.base_weight, 0.0;
  } else {
    const double ahead =
        settings.tool_guide ? std::max(settings.guide_distance, goal.lookahead) : 0.0;
    const TrackingTarget target = tracker.Next(tool.translation(), obs.stage, ahead);
    WatchProgress(obs, tool.translation().head<2>(), tool.translation().head<2>(), cmd);
    task.knot_targets[3].reset();
    PoseTarget& t = Engaged(&task.tool_target);
    t.pose = *target.tool_pose;
    t.components = PoseComponents::kBoth;
    if (settings.tool_guide && target.tool_guide_goal) {
      GuideTool(obs, &t.pose, cmd, *target.tool_guide_goal);
    }
    cmd->tool_carrot = t.pose.translation();
    t.weights.resize(6);
    t.weights << Eigen::Vector3d::Constant(settings.tool_position_weight),
        Eigen::Vector3d::Constant(settings.tool_orientation_weight);
  }
}

}  // namespace spatialchain
