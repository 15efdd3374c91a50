#include "spatialchain/control/spatial_chain_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "spatial_chain_test_hooks.h"
#include "spatialchain/control/base_clearance.h"
#include "spatialchain/control/cloud_memory.h"
#include "spatialchain/control/local_guide.h"
#include "spatialchain/control/obstacle_tracker.h"
#include "spatialchain/control/stuck_monitor.h"
#include "spatialchain/control/tool_guide.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/region_builder.h"
#include "spatialchain/sos/collision_constraint.h"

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

// The rows of `models` (the collision constraints the controller made) as (first row, count)
// in the stacked order of ProblemData::constraints, into *out (its storage reused): found by
// model, not by name, since a name is a string built per call.
void CollisionRows(const StagewiseProblem& problem,
                   const std::vector<SpatialChainTask::KnotConstraint>& models,
                   std::vector<std::pair<int, int>>* out) {
  out->clear();
  int row = 0;
  const int n = problem.num_stages();
  auto ours = [&](const ConstraintModel* c) {
    return std::any_of(models.begin(), models.end(),
                       [&](const auto& m) { return m.constraint.get() == c; });
  };
  for (int k = 0; k <= n; ++k) {
    const auto& stage = k < n ? problem.stage(k).constraints : problem.terminal().constraints;
    for (const auto& c : stage) {
      if (c->nc() > 0 && ours(c.get())) out->emplace_back(row, c->nc());
      row += c->nc();
    }
  }
}

// The largest value of those rows.
double CollisionViolation(const std::vector<std::pair<int, int>>& rows, const ProblemData& data) {
  double v = 0.0;
  for (const auto& [row, count] : rows) {
    v = std::max(v, data.constraints.segment(row, count).maxCoeff());
  }
  return v;
}

ToolGuideOptions MakeToolGuideOptions(const ControllerSettings& c) {
  ToolGuideOptions g;
  g.resolution = c.tool_guide_resolution;
  g.inflation = c.tool_guide_inflation;
  g.margin = c.tool_guide_margin;
  return g;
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

// Balls (body frame) whose hull holds a body's shapes: generators where the shape has them
// exactly (box corners, capsule ends, …), else the corners of its bounding box.
void KeepBalls(const Body& body, Eigen::Matrix3Xd* points, Eigen::VectorXd* radii) {
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> rs;
  for (const PlacedShape& ps : body.shapes) {
    Eigen::Matrix3Xd g;
    double r = 0.0;
    if (!ps.shape.Generators(&g, &r)) {
      const Eigen::AlignedBox3d bb = ps.shape.BoundingBox();
      g.resize(3, 8);
      for (int c = 0; c < 8; ++c) {
        g.col(c) = bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      }
      r = 0.0;
    }
    for (int i = 0; i < g.cols(); ++i) {
      pts.push_back(ps.origin * Eigen::Vector3d(g.col(i)));
      rs.push_back(r);
    }
  }
  points->resize(3, static_cast<int>(pts.size()));
  radii->resize(static_cast<int>(rs.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    points->col(static_cast<int>(i)) = pts[i];
    (*radii)[static_cast<int>(i)] = rs[i];
  }
}

}  // namespace

struct SpatialChainController::Impl {
  const RobotModel& robot;
  ControllerSettings settings;
  PerceptionSettings perception;
  std::unique_ptr<Solver> solver;
  SolverOptions solver_options;
  RegionBuilder builder;
  CollisionConstraintOptions collision;
  std::vector<std::shared_ptr<const AlphaModel>> alpha_models;  // per body (null: no shape)
  // Per body: balls (body frame) whose hull holds its shapes, kept inside its region.
  std::vector<Eigen::Matrix3Xd> keep_points;
  std::vector<Eigen::VectorXd> keep_radii;
  ReferenceTracker tracker;
  Eigen::VectorXd posture;
  KdTreeCloud tree;
  // perception.memory: this tick's cloud with the points remembered from earlier ticks.
  CloudMemory memory;
  PointCloud remembered_cloud;
  std::vector<LinkSeed> seeds;
  std::vector<int> seed_body;
  std::vector<Region> regions;
  // Per seed: its link's collision constraint, kept across ticks and updated in place (issue
  // #16) with the planes of its region and its relaxation; a data for the standing check.
  struct LinkConstraint {
    std::shared_ptr<CollisionConstraint> model;
    std::unique_ptr<ConstraintData> data;
    Eigen::MatrixX3d A;  // the region's planes in the first `rows` rows (storage kept)
    Eigen::VectorXd b;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();
    int rows = 0;
    Eigen::Matrix3Xd points, local;  // LinkRegion's scratch: the keep balls' centres
    Eigen::VectorXd relaxation;      // model->nc() values
    bool relaxed = false;
  };
  std::vector<LinkConstraint> links;
  SpatialChainTask task;  // this tick's (kept for its storage and for SnapshotProblem)
  ChainConfiguration measured;
  WarmStart warm;
  bool has_warm = false;
  Eigen::VectorXd last_u;
  bool has_last_u = false;
  // The problem, updated in place while its structure stays (SpatialChainProblem), and its data
  // (the safety check evaluates it); has_problem: built for this tick.
  std::optional<SpatialChainProblem> chain;
  std::optional<ProblemData> data;
  bool has_problem = false;
  std::vector<std::pair<int, int>> collision_rows;  // of the problem: CollisionRows
  // RowActive per stacked row: of the problem, and of the rows of warm.constraint_multipliers.
  std::vector<char> active_rows, warm_rows;
  Eigen::VectorXd parked;  // multipliers set aside for a solve they do not fit (MapWarmStart)
  SolveResult result;      // of the last solve (its storage reused)
  Eigen::VectorXd lo, hi, u, zero;  // the safety check's scratch
  Eigen::VectorXd guess;
  LocalGuideWorkspace guide;
  ToolGuideWorkspace tool_guide;
  // The guide's memory of perceived obstacles (static scenes: what left the perception sphere
  // is still there): per floor cell at the guide resolution, the last time a point was seen at
  // base height (low) and at arm height (high). Without it the carrot oscillates at the edge of
  // perception. Regions and constraints never use it.
  struct SeenCell {
    double low = -1e300, high = -1e300;
  };
  std::unordered_map<std::int64_t, SeenCell> seen;
  PointCloud guide_cloud;
  ObstacleTracker obstacles;  // perception.track_obstacles
  // Stuck detection and recovery (settings.h): pockets the guide avoids (centre, time seen).
  StuckMonitor monitor;
  std::vector<std::pair<Eigen::Vector2d, double>> pockets;
  double recover_until = -1e300;
  Eigen::Vector2d backoff_target = Eigen::Vector2d::Zero();
  // The base carrot of the last tick that was not a back-off: where the base was heading. A
  // pocket lies that way, which after a guided detour is not the reference's direction.
  Eigen::Vector2d heading_carrot = Eigen::Vector2d::Zero();
  bool has_heading = false;
  bool last_moving = false;
  // The base shapes' box (base frame) and the arm bodies that keep clear of it (base_clearance.h).
  Eigen::AlignedBox3d base_box;
  std::vector<char> clear_of_base;
  double base_radius = 0.0;  // of the base shapes about the base axis, in the floor plane
  double base_top = 0.0;     // highest point of the base shapes above the floor
  // This tick's link poses.
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();

  Impl(const RobotModel& r, const ControllerSettings& c, const PerceptionSettings& p)
      : robot(r),
        settings(c),
        perception(p),
        builder(MakeRegionOptions(c, p)),
        memory(MemoryOptions(p)),
        monitor(MonitorOptions(c)) {}
  // Invalid settings give no memory here; the constructor then reports them by name.
  static CloudMemoryOptions MemoryOptions(const PerceptionSettings& p) {
    CloudMemoryOptions o;
    if (p.memory > 0.0 && std::isfinite(p.memory)) o.duration = p.memory;
    if (p.resolution > 0.0 && std::isfinite(p.resolution)) o.resolution = p.resolution;
    return o;
  }
  // Remembers this tick's cloud (perception.memory) and returns what the regions and the tool
  // guide use: Cloud(obs).
  const PointCloud& Perceive(const Observation& obs);
  const PointCloud& Cloud(const Observation& obs) const {
    return perception.memory > 0.0 ? remembered_cloud : obs.cloud;
  }
  static StuckMonitorOptions MonitorOptions(const ControllerSettings& c) {
    StuckMonitorOptions o;
    o.window = c.stuck_time;
    o.progress = c.stuck_progress;
    return o;
  }
  void AddPockets(double time, double res, double low, double high, int* count);
  bool OnMovingObstacle(const Eigen::Vector3d& p) const;
  void AddMovingObstacles(double res, double low_top, double high_top, int* count);
  void AddGuidePoint(const Eigen::Vector3d& p, int* count);
  void WatchProgress(const Observation& obs, const Eigen::Vector2d& point,
                     const Eigen::Vector2d& plain_carrot, ControlCommand* cmd);

  bool BuildRegions(const ChainConfiguration& measured, ControlCommand* cmd);
  void GuideBase(const Observation& obs, Eigen::Vector2d* carrot, ControlCommand* cmd,
                 const Eigen::Vector2d& guide_goal);
  void GuideTool(const Observation& obs, Eigen::Isometry3d* pose, ControlCommand* cmd,
                 const Eigen::Vector3d& guide_goal);
  void EffortTask(const Observation& obs);
  void TrackCarrot(const Observation& obs, const Task& goal, ControlCommand* cmd);
  bool AddCollisionConstraints(ControlCommand* cmd);
  void ChooseClearOfBase();
  void LinkRegion(const Region& r, int body, LinkConstraint* out) const;
  void UpdateLinkConstraint(int body, int knot, LinkConstraint* link) const;
  void BuildOrUpdateProblem();
  void RelaxCrossedLinks(double recovery, ControlCommand* cmd);
  void ActiveRows();
  bool BuildProblem(ControlCommand* cmd, double recovery);
  void MapWarmStart();
  void ApplySafeCommand(const SolveResult& res, ControlCommand* cmd);
  void KeepWarmStart(SolveResult* res);
};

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
  if (c.tool_guide && !MakeToolGuideOptions(c).IsValid(&why)) {
    throw std::invalid_argument("controller: " + why);
  }
  if (c.guide_distance > 0.0) {
    LocalGuideOptions g;
    g.resolution = c.guide_resolution;
    g.radius = p.radius;
    if (!g.IsValid(&why)) throw std::invalid_argument("controller: " + why);
  }
  for (const Body& body : robot.bodies) {
    Eigen::Matrix3Xd kp;
    Eigen::VectorXd kr;
    KeepBalls(body, &kp, &kr);
    if (&body == &robot.bodies.front()) {
      for (int i = 0; i < kp.cols(); ++i) {
        impl_->base_radius = std::max(impl_->base_radius, kp.col(i).head<2>().norm() + kr[i]);
        impl_->base_top = std::max(impl_->base_top, kp(2, i) + kr[i]);
        impl_->base_box.extend(kp.col(i) + Eigen::Vector3d::Constant(kr[i]));
        impl_->base_box.extend(kp.col(i) - Eigen::Vector3d::Constant(kr[i]));
      }
    }
    impl_->keep_points.push_back(kp);
    impl_->keep_radii.push_back(kr);
    impl_->alpha_models.push_back(
        body.shapes.empty() ? nullptr : std::make_shared<const AlphaModel>(body.shapes, c.alpha));
  }
  impl_->ChooseClearOfBase();
}

// Arm bodies farther than kAttachedGap from the base's box at home get the base plane; nearer
// ones sit on the base by design (the mount, the shoulder) and move about it, not towards it.
void SpatialChainController::Impl::ChooseClearOfBase() {
  constexpr double kAttachedGap = 0.05;
  clear_of_base.assign(robot.bodies.size(), 0);
  if (base_box.isEmpty()) return;
  std::vector<Eigen::Isometry3d> home;
  Eigen::Isometry3d home_tool;
  ForwardKinematics(robot, ChainConfiguration::Neutral(robot), &home, &home_tool);
  for (std::size_t b = 1; b < robot.bodies.size(); ++b) {
    if (keep_points[b].cols() == 0) continue;
    const internal::BasePlane p =
        internal::ClosestBasePlane(base_box, home[0], home[b] * keep_points[b], keep_radii[b], 0.0);
    clear_of_base[b] = p.separation > kAttachedGap;
  }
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
  m.warm = WarmStart{};
  m.has_warm = false;
  m.has_last_u = false;
  m.has_problem = false;
  m.warm_rows.clear();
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

// A point of a tracked moving obstacle (footprint grown by a guide cell): not remembered.
bool SpatialChainController::Impl::OnMovingObstacle(const Eigen::Vector3d& p) const {
  const double grow = settings.guide_resolution;
  for (const TrackedObstacle& o : obstacles.obstacles()) {
    if (!o.moving(obstacles.options())) continue;
    if ((p.head<2>().array() >= o.lo.array() - grow).all() &&
        (p.head<2>().array() <= o.hi.array() + grow).all()) {
      return true;
    }
  }
  return false;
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

const PointCloud& SpatialChainController::Impl::Perceive(const Observation& obs) {
  if (perception.memory <= 0.0) return obs.cloud;
  std::function<bool(const Eigen::Vector3d&)> moving;
  if (perception.track_obstacles)
    moving = [this](const Eigen::Vector3d& p) { return OnMovingObstacle(p); };
  memory.Update(obs.time, obs.cloud, Eigen::Vector2d(obs.measured.x, obs.measured.y),
                perception.radius, moving, &remembered_cloud);
  return remembered_cloud;
}

// Regions around every shaped link's skeleton at the measured pose.
bool SpatialChainController::Impl::BuildRegions(const ChainConfiguration& measured,
                                                ControlCommand* cmd) {
  ForwardKinematics(robot, measured, &bodies, &tool);
  // The seeds are filled in place: the same shaped bodies every tick, their storage kept.
  std::size_t count = 0;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    if (!alpha_models[b]) continue;
    const Body& body = robot.bodies[b];
    if (seeds.size() <= count) {
      seeds.emplace_back();
      seed_body.push_back(0);
    }
    LinkSeed& seed = seeds[count];
    seed_body[count++] = static_cast<int>(b);
    seed.p1 = bodies[b] * body.segment_start;
    seed.p2 = bodies[b] * body.segment_end;
    seed.box = (body.region_box.array() > 0).all() ? body.region_box
               : b == 0                            ? BaseRegionBox()
                                                   : ArmRegionBox();
    if ((seed.p2 - seed.p1).norm() < kPointSeedLength) seed.box.x() = std::max(seed.box.x(), 0.05);
    if (settings.keep_link_inside) {
      // bodies[b] * keep_points[b] as Eigen's Transform product computes it, in kept storage.
      seed.keep_points = bodies[b].translation().replicate(1, keep_points[b].cols());
      seed.keep_points.noalias() += bodies[b].linear() * keep_points[b];
      seed.keep_radii = keep_radii[b];
    }
  }
  seeds.resize(count);
  seed_body.resize(count);
  try {
    builder.BuildAll(tree, seeds, &regions);
  } catch (const std::exception& e) {
    cmd->reason = std::string("regions failed: ") + e.what();
    return false;
  }
  cmd->region_clearance = std::numeric_limits<double>::infinity();
  for (const Region& r : regions) {
    cmd->clamped_planes += r.clamped_planes;
    cmd->region_clearance = std::min(cmd->region_clearance, r.min_clearance);
  }
  return true;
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

namespace {

// Room for `rows` planes in *A, *b, grown to twice that when short (kept across ticks).
void ReservePlanes(int rows, Eigen::MatrixX3d* A, Eigen::VectorXd* b) {
  if (A->rows() >= rows) return;
  A->resize(2 * rows, 3);
  b->resize(2 * rows);
}

// Face slots of a link's new collision constraint: its region's faces with room to spare, so
// that the next ticks' regions fit in place.
int FaceCapacity(int rows) {
  const int slack = internal::spatial_chain_test_hooks.face_slack;
  return rows + (slack >= 0 ? slack : std::max(8, rows / 2));
}

}  // namespace

// A link's region for its collision rows into out->A, b, center, rows: the free region, for arm
// links cut by the floor (z ≥ floor_margin) and, for those clear of the base at home, by the
// base plane. Validated as ConvexRegion::FromHalfspaces (throws its reason).
void SpatialChainController::Impl::LinkRegion(const Region& r, int b, LinkConstraint* out) const {
  const bool floor = b != 0 && settings.floor_margin >= 0.0;
  const bool base = b != 0 && settings.base_clearance >= 0.0 && clear_of_base[b];
  const int rows = static_cast<int>(r.A.rows()) + floor + base;
  ReservePlanes(rows, &out->A, &out->b);
  auto A = out->A.topRows(rows);
  auto rhs = out->b.head(rows);
  A.topRows(r.A.rows()) = r.A;
  rhs.head(r.b.size()) = r.b;
  out->rows = rows;
  Eigen::Vector3d& center = out->center;
  center = r.center;
  int row = static_cast<int>(r.A.rows());
  if (floor) {
    A.row(row) = Eigen::RowVector3d(0.0, 0.0, -1.0);
    rhs[row++] = -settings.floor_margin;
    center.z() = std::max(center.z(), settings.floor_margin + 1e-3);  // strictly inside
  }
  if (base) {
    // bodies[b] * keep_points[b] as Eigen's Transform product computes it, into kept storage.
    Eigen::Matrix3Xd& points = out->points;
    points = bodies[b].translation().replicate(1, keep_points[b].cols());
    points.noalias() += bodies[b].linear() * keep_points[b];
    // What the base can move, relative to the link, until the next command takes effect.
    double reach = 0.0;
    for (int i = 0; i < points.cols(); ++i) {
      reach = std::max(reach, (points.col(i) - bodies[0].translation()).head<2>().norm());
    }
    const BaseLimits& l = robot.base_limits;
    const double sweep =
        settings.dt * (1 + settings.command_delay_steps) * (std::hypot(l.vx, l.vy) + l.wz * reach);
    const internal::BasePlane p = internal::ClosestBasePlane(
        base_box, bodies[0], points, keep_radii[b], settings.base_clearance + sweep, &out->local);
    A.row(row) = -p.normal.transpose();
    rhs[row] = -p.offset;
    if (p.normal.dot(center) <= p.offset + 1e-3) {
      // The centre is cut off: the centroid (allocates; rare).
      center = ConvexRegion::FromHalfspaces(A, rhs).center;
      return;
    }
  }
  std::string why;
  if (!IsValidRegion(A, rhs, center, &why)) throw std::invalid_argument(why);
}

// The link's region into its constraint in place, or (none yet, or more faces than it has
// slots for) into a new one, which makes the next problem a new build.
void SpatialChainController::Impl::UpdateLinkConstraint(int b, int knot,
                                                        LinkConstraint* link) const {
  const auto A = link->A.topRows(link->rows);
  const auto rhs = link->b.head(link->rows);
  if (link->relaxed) {
    link->relaxation.setZero();
    link->model->SetRelaxation(link->relaxation);
    link->relaxed = false;
  }
  if (link->model && link->model->SetRegion(A, rhs, link->center)) return;
  CollisionConstraintOptions o = collision;
  o.face_capacity = FaceCapacity(link->rows);
  link->model = MakeCollisionConstraint(alpha_models[b], ConvexRegion{A, rhs, link->center},
                                        ChainConstraintNu(robot, knot), o);
  link->data = link->model->CreateData();
  link->relaxation = Eigen::VectorXd::Zero(link->model->nc());
}

bool SpatialChainController::Impl::AddCollisionConstraints(ControlCommand* cmd) {
  links.resize(seeds.size());
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const Region& r = regions[s];
    const int b = seed_body[s];
    if (!r.usable()) {
      ++cmd->unusable_regions;
      cmd->reason = "no free region for " + robot.bodies[b].name + ": " + ToString(r.status) +
                    (r.message.empty() ? "" : " (" + r.message + ")");
      return false;
    }
    const int knot = RobotModel::BodyKnot(b);
    try {
      LinkRegion(r, b, &links[s]);
      UpdateLinkConstraint(b, knot, &links[s]);
      task.constraints.push_back({knot, links[s].model});
    } catch (const std::exception& e) {
      cmd->reason = "region of " + robot.bodies[b].name + " rejected: " + e.what();
      return false;
    }
  }
  return true;
}

// The problem of this tick's task: the last one updated in place when its structure fits,
// else a new build (and new data; a backend then meets a new structure).
void SpatialChainController::Impl::BuildOrUpdateProblem() {
  if (chain && chain->Fits(task)) {
    chain->Update(measured, task);
    return;
  }
  chain.reset();
  data.reset();
  chain.emplace(robot, measured, task);
  data.emplace(CreateProblemData(chain->problem()));
  if (internal::spatial_chain_test_hooks.problem_built) {
    internal::spatial_chain_test_hooks.problem_built();
  }
}

// A link may already cross its freshly built region (an obstacle moved into it, or the
// regions keep the skeleton inside, not always the whole shape). Those rows are relaxed to
// (1 − recovery) of their present values: the link must win back that share of the lost
// clearance this tick (recovery 0: it may only not cross any further), and standing still
// is no worse than now.
void SpatialChainController::Impl::RelaxCrossedLinks(double recovery, ControlCommand* cmd) {
  const int n = robot.num_stages();
  ProblemData& standing = *data;
  zero.setZero(n);
  Evaluate(chain->problem(), zero, &standing, false);
  cmd->relaxed_links = 0;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    LinkConstraint& link = links[s];
    const int knot = task.constraints[s].knot;
    link.model->Calc(link.data.get(), standing.xs[knot], zero.head(link.model->nu()));
    const Eigen::VectorXd& c = link.data->c;
    if (c.maxCoeff() <= 0.0) continue;
    link.relaxation = (1.0 - recovery) * c.cwiseMax(0.0);
    link.model->SetRelaxation(link.relaxation);
    link.relaxed = true;
    ++cmd->relaxed_links;
  }
}

// RowActive of every stacked row of the problem into active_rows.
void SpatialChainController::Impl::ActiveRows() {
  const StagewiseProblem& p = chain->problem();
  active_rows.assign(p.nc_total(), 1);
  const int n = p.num_stages();
  int row = 0;
  for (int k = 0; k <= n; ++k) {
    for (const auto& c : k < n ? p.stage(k).constraints : p.terminal().constraints) {
      for (const LinkConstraint& link : links) {
        if (link.model.get() != c.get()) continue;
        for (int i = 0; i < c->nc(); ++i) active_rows[row + i] = link.model->RowActive(i);
      }
      row += c->nc();
    }
  }
}

bool SpatialChainController::Impl::BuildProblem(ControlCommand* cmd, double recovery) {
  try {
    for (LinkConstraint& link : links) {
      if (!link.relaxed) continue;
      link.relaxation.setZero();
      link.model->SetRelaxation(link.relaxation);
      link.relaxed = false;
    }
    BuildOrUpdateProblem();
    RelaxCrossedLinks(recovery, cmd);
    CollisionRows(chain->problem(), task.constraints, &collision_rows);
    ActiveRows();
  } catch (const std::exception& e) {
    chain.reset();  // an update cut short leaves it unspecified
    data.reset();
    has_problem = false;
    cmd->reason = std::string("problem rejected: ") + e.what();
    return false;
  }
  has_problem = true;
  return true;
}

// The warm start's constraint multipliers (of the rows of an earlier problem, warm_rows) onto
// this problem's rows. As when each tick built its problem afresh, the active rows' multipliers
// are taken in stacked order when their counts agree, and left out (parked) otherwise.
void SpatialChainController::Impl::MapWarmStart() {
  Eigen::VectorXd& lambda = warm.constraint_multipliers;
  if (lambda.size() != static_cast<Eigen::Index>(warm_rows.size())) return;
  int count = 0;
  for (std::size_t i = 0; i < warm_rows.size(); ++i) {
    if (warm_rows[i]) lambda[count++] = lambda[static_cast<Eigen::Index>(i)];
  }
  const int now = static_cast<int>(std::count(active_rows.begin(), active_rows.end(), 1));
  if (count != now) {
    lambda.swap(parked);  // parked is empty: the backend sees no multipliers of this size
    return;
  }
  if (lambda.size() != static_cast<Eigen::Index>(active_rows.size())) {
    lambda.conservativeResize(static_cast<Eigen::Index>(active_rows.size()));  // a new build
  }
  for (Eigen::Index i = lambda.size() - 1, j = count - 1; i >= 0; --i) {
    lambda[i] = active_rows[static_cast<std::size_t>(i)] ? lambda[j--] : 0.0;
  }
  warm_rows = active_rows;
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
  const double standing = CollisionViolation(collision_rows, data);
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
    if (CollisionViolation(collision_rows, data) <= std::max(tol, standing)) {
      cmd->u = u;
      cmd->scale = scale;
      if (scale < 1.0) cmd->reason = "command scaled to stay inside the free regions";
      return;
    }
  }
  stop("solver answer violates the collision constraints");
}

// Takes the result's warm start (swapped: the result keeps the buffers for the next solve).
void SpatialChainController::Impl::KeepWarmStart(SolveResult* result) {
  SolveResult& res = *result;
  const int n = robot.num_stages();
  if (res.status == SolveStatus::kSolved) {
    std::swap(warm, res.warm_start);
    last_u = res.us;
  } else if (settings.cut_short_resume &&
             (res.status == SolveStatus::kIterationLimit ||
              res.status == SolveStatus::kTimeLimit) &&
             res.warm_start.us.size() == n && res.warm_start.us.allFinite()) {
    // Cut short: the next tick's solve resumes where this one stopped (its problem differs
    // only by this tick's motion). Without it a robot held still by an unfinished solve
    // would meet the same unfinished solve at every tick.
    last_u = res.warm_start.us;
    std::swap(warm, res.warm_start);
  } else {
    has_warm = has_last_u = false;
    return;
  }
  has_warm = has_last_u = true;
  warm_rows = active_rows;  // the rows of the new warm start's multipliers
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
  if (m.has_warm) m.MapWarmStart();
  m.solver->Solve(m.chain->problem(), m.guess, m.solver_options, m.has_warm ? &m.warm : nullptr,
                  &res);
  m.solver_options.time_limit_s = time_limit;
  if (m.parked.size() > 0) m.warm.constraint_multipliers.swap(m.parked);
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
  if (m.perception.track_obstacles) {
    const Eigen::Vector3d origin = obs.sensor_origins.empty()
                                       ? Eigen::Vector3d(obs.measured.x, obs.measured.y, 0.0)
                                       : obs.sensor_origins.front();
    m.obstacles.Update(obs.time, obs.cloud, origin, m.perception.radius);
  }
  m.tree.Rebuild(m.Perceive(obs));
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
  if (m.has_last_u && m.last_u.size() == n) {
    m.guess = m.last_u;
  } else {
    m.guess.setZero(n);
  }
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
  m.KeepWarmStart(&res);
  m.last_moving = !cmd.stopped;
  cmd.timing.total_us = Us(t0, Clock::now());
  EnterPhase(StepPhase::kDone);
}

}  // namespace spatialchain
