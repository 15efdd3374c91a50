#include "spatialchain/apps/controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

#include "spatialchain/apps/local_guide.h"
#include "spatialchain/apps/tool_guide.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/region_builder.h"
#include "spatialchain/sos/collision_constraint.h"

namespace spatialchain {
namespace {

using Clock = std::chrono::steady_clock;
double Us(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

// Constraint rows whose name says they keep a link in its region.
double CollisionViolation(const StagewiseProblem& problem, const ProblemData& data) {
  double v = 0.0;
  const auto names = problem.ConstraintRowNames();
  for (int i = 0; i < data.constraints.size(); ++i) {
    if (names[i].find("collision") != std::string::npos) v = std::max(v, data.constraints[i]);
  }
  return v;
}

}  // namespace

struct ReactiveController::Impl {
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
  // Perception: each obstacle's surface samples at t = 0, moved rigidly with the obstacle.
  const std::vector<WorldBox>* sampled_for = nullptr;
  std::vector<PointCloud> samples;
  KdTreeCloud tree;
  PointCloud cloud;
  std::vector<LinkSeed> seeds;
  std::vector<int> seed_body;
  std::vector<Region> regions;
  WarmStart warm;
  Eigen::VectorXd last_u;
  std::optional<StagewiseProblem> problem;  // of the last tick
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
  double base_radius = 0.0;    // of the base shapes about the base axis, in the floor plane
  double base_top = 0.0;       // highest point of the base shapes above the floor

  Impl(const ControllerSettings& c, const PerceptionSettings& p, RegionOptions region_options)
      : settings(c), perception(p), builder(region_options) {}
};

namespace {
ToolGuideOptions MakeToolGuideOptions(const ControllerSettings& c) {
  ToolGuideOptions g;
  g.resolution = c.tool_guide_resolution;
  g.inflation = c.tool_guide_inflation;
  g.margin = c.tool_guide_margin;
  return g;
}

RegionOptions MakeRegionOptions(const ControllerSettings& c, const PerceptionSettings& p) {
  RegionOptions o;
  o.method = ParseRegionMethod(c.region_method);
  o.band = ParseBandPolicy(c.region_band_policy);
  o.resolution = p.resolution;
  o.margin = c.region_margin;
  return o;
}
}  // namespace

ReactiveController::ReactiveController(const RobotModel& robot, const ControllerSettings& c,
                                       const PerceptionSettings& p)
    : robot_(robot), impl_(std::make_unique<Impl>(c, p, MakeRegionOptions(c, p))) {
  if (!(c.dt > 0.0)) throw std::invalid_argument("controller.dt must be > 0");
  if (!(p.radius > 0.0) || !(p.resolution > 0.0)) {
    throw std::invalid_argument("perception radius and resolution must be > 0");
  }
  impl_->solver = MakeSolver(c.backend);
  if (!impl_->solver->available()) {
    throw std::invalid_argument("backend '" + c.backend + "' is not available in this build");
  }
  impl_->solver_options.max_iterations = c.max_iterations;
  impl_->solver_options.constraint_tolerance = 1e-5;
  impl_->solver_options.stationarity_tolerance = 1e-5;
  impl_->collision.form = ParseCollisionForm(c.collision_form);
  impl_->collision.margin = c.alpha_margin;
  impl_->collision.smoothing = c.collision_smoothing;
  std::string why;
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
  const AlphaOptions alpha = ParseAlphaMethod(c.alpha_method);
  for (const Body& body : robot.bodies) {
    // Generators where the shape has them exactly (box corners, capsule ends, …), else the
    // corners of its bounding box.
    std::vector<Eigen::Vector3d> pts;
    std::vector<double> radii;
    for (const PlacedShape& ps : body.shapes) {
      Eigen::Matrix3Xd g;
      double r = 0.0;
      if (!ps.shape.Generators(&g, &r)) {
        const Eigen::AlignedBox3d bb = ps.shape.BoundingBox();
        g.resize(3, 8);
        for (int c = 0; c < 8; ++c) g.col(c) = bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
        r = 0.0;
      }
      for (int i = 0; i < g.cols(); ++i) {
        pts.push_back(ps.origin * Eigen::Vector3d(g.col(i)));
        radii.push_back(r);
      }
    }
    Eigen::Matrix3Xd kp(3, static_cast<int>(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) kp.col(static_cast<int>(i)) = pts[i];
    if (&body == &robot.bodies.front()) {
      for (int i = 0; i < kp.cols(); ++i) {
        impl_->base_radius = std::max(impl_->base_radius, kp.col(i).head<2>().norm() + radii[i]);
        impl_->base_top = std::max(impl_->base_top, kp(2, i) + radii[i]);
      }
    }
    impl_->keep_points.push_back(kp);
    impl_->keep_radii.push_back(Eigen::Map<const Eigen::VectorXd>(radii.data(), static_cast<int>(radii.size())));
    impl_->alpha_models.push_back(
        body.shapes.empty() ? nullptr : std::make_shared<const AlphaModel>(body.shapes, alpha));
  }
}

ReactiveController::~ReactiveController() = default;

const StagewiseProblem* ReactiveController::last_problem() const {
  return impl_->problem ? &*impl_->problem : nullptr;
}
const Eigen::VectorXd& ReactiveController::last_guess() const { return impl_->guess; }

ControlCommand ReactiveController::Step(const ChainConfiguration& measured,
                                        const std::vector<WorldBox>& obstacles, double time,
                                        const TrackingTarget& target) {
  Impl& m = *impl_;
  const int n = robot_.num_stages();
  ControlCommand cmd;
  cmd.u = Eigen::VectorXd::Zero(n);
  auto stop = [&](const std::string& reason) {
    cmd.u.setZero();
    cmd.stopped = true;
    cmd.scale = 0.0;
    cmd.reason = reason;
  };
  const auto t0 = Clock::now();
  m.problem.reset();
  m.guess.resize(0);

  // --- perception: surface samples of the obstacles inside the perception sphere.
  if (m.sampled_for != &obstacles || m.samples.size() != obstacles.size()) {
    m.samples.clear();
    for (const WorldBox& b : obstacles) {
      ObstacleBox ob;
      ob.center = b.center;
      ob.half_extents = b.half_extents;
      ob.yaw = b.yaw;
      PointCloud pc(3, 0);
      SampleBoxSurface(ob, m.perception.resolution, &pc);
      m.samples.push_back(std::move(pc));
    }
    m.sampled_for = &obstacles;
  }
  const Eigen::Vector3d sensor(measured.x, measured.y, robot_.base_height);
  int count = 0;
  std::vector<int> visible;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const double d = (obstacles[i].CenterAt(time) - sensor).norm() - obstacles[i].half_extents.norm();
    if (d <= m.perception.radius) {
      visible.push_back(static_cast<int>(i));
      count += static_cast<int>(m.samples[i].cols());
    }
  }
  m.cloud.resize(3, count);
  int col = 0;
  for (int i : visible) {
    const Eigen::Vector3d shift = time * obstacles[i].velocity;
    for (int c = 0; c < m.samples[i].cols(); ++c) {
      const Eigen::Vector3d p = m.samples[i].col(c) + shift;
      if ((p - sensor).norm() <= m.perception.radius) m.cloud.col(col++) = p;
    }
  }
  m.cloud.conservativeResize(3, col);
  cmd.cloud_points = col;
  m.tree.Rebuild(m.cloud);
  const auto t1 = Clock::now();

  // --- regions around every shaped link's skeleton at the measured pose.
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot_, measured, &bodies, &tool);
  m.seeds.clear();
  m.seed_body.clear();
  for (std::size_t b = 0; b < robot_.bodies.size(); ++b) {
    if (!m.alpha_models[b]) continue;
    const Body& body = robot_.bodies[b];
    LinkSeed seed;
    seed.p1 = bodies[b] * body.segment_start;
    seed.p2 = bodies[b] * body.segment_end;
    seed.box = (body.region_box.array() > 0).all() ? body.region_box
               : b == 0                              ? BaseRegionBox()
                                                     : ArmRegionBox();
    if ((seed.p2 - seed.p1).norm() < kPointSeedLength) seed.box.x() = std::max(seed.box.x(), 0.05);
    if (m.settings.keep_link_inside) {
      seed.keep_points = bodies[b] * m.keep_points[b];
      seed.keep_radii = m.keep_radii[b];
    }
    m.seeds.push_back(seed);
    m.seed_body.push_back(static_cast<int>(b));
  }
  try {
    m.builder.BuildAll(m.tree, m.seeds, &m.regions);
  } catch (const std::exception& e) {
    stop(std::string("regions failed: ") + e.what());
    cmd.total_us = Us(t0, Clock::now());
    return cmd;
  }
  const auto t2 = Clock::now();
  cmd.region_clearance = std::numeric_limits<double>::infinity();
  for (const Region& r : m.regions) {
    cmd.clamped_planes += r.clamped_planes;
    cmd.region_clearance = std::min(cmd.region_clearance, r.min_clearance);
  }
  cmd.perception_us = Us(t0, t1);
  cmd.regions_us = Us(t1, t2);

  // --- the spatial-chain problem of this tick.
  SpatialChainTask task;
  task.dt = m.settings.dt;
  task.control_weights = Eigen::VectorXd::Constant(n, m.settings.control_weight);
  task.control_reference = Eigen::VectorXd::Zero(n);
  if (target.posture.size() == robot_.num_joints() && m.settings.posture_weight > 0) {
    for (int i = 0; i < robot_.num_joints(); ++i) {
      const double v = robot_.joints[i].velocity;
      task.control_reference[3 + i] = std::clamp(
          0.5 * (target.posture[i] - measured.q[i]) / m.settings.dt, -v, v);
      task.control_weights[3 + i] = m.settings.posture_weight;
    }
  }
  task.knot_targets.resize(n + 1);
  if (target.base_xy) {
    Eigen::Vector2d carrot = *target.base_xy;
    cmd.carrot = carrot;
    if (m.settings.guide_distance > 0.0 && target.base_guide_goal) {
      // Local guidance (local_guide.h): the carrot follows a grid path through the perceived
      // cloud towards the reference point guide_distance ahead.
      double top = 0.0;
      for (const auto& pose : bodies) top = std::max(top, pose.translation().z());
      LocalGuideOptions g;
      g.resolution = m.settings.guide_resolution;
      g.radius = m.perception.radius;
      g.low_top = robot_.base_height + m.base_top + m.settings.guide_margin;
      g.low_half_width = m.base_radius + m.settings.guide_margin;
      g.high_top = top + m.settings.guide_margin + 0.1;
      g.high_half_width = m.settings.guide_arm_half_width;
      const Eigen::Vector2d base(measured.x, measured.y);
      const double lookahead = (carrot - base).norm();
      const double res = g.resolution;
      auto key = [](std::int64_t ix, std::int64_t iy) { return (ix << 32) ^ (iy & 0xffffffff); };
      for (int i = 0; i < m.cloud.cols(); ++i) {
        const double z = m.cloud(2, i);
        if (z > g.high_top) continue;
        const auto ix = static_cast<std::int64_t>(std::floor(m.cloud(0, i) / res));
        const auto iy = static_cast<std::int64_t>(std::floor(m.cloud(1, i) / res));
        Impl::SeenCell& cell = m.seen[key(ix, iy)];
        (z <= g.low_top ? cell.low : cell.high) = time;
      }
      const double since = time - m.settings.guide_memory;
      m.guide_cloud.resize(3, static_cast<Eigen::Index>(2 * m.seen.size()));
      int count = 0;
      for (const auto& [k, cell] : m.seen) {
        const double x = (static_cast<double>(k >> 32) + 0.5) * res;
        const double y = (static_cast<double>(static_cast<std::int32_t>(k & 0xffffffff)) + 0.5) * res;
        if (std::abs(x - base.x()) > g.radius + 1.0 || std::abs(y - base.y()) > g.radius + 1.0) continue;
        if (cell.low >= since) m.guide_cloud.col(count++) = Eigen::Vector3d(x, y, g.low_top - 1e-3);
        if (cell.high >= since) m.guide_cloud.col(count++) = Eigen::Vector3d(x, y, g.high_top - 1e-3);
      }
      m.guide_cloud.conservativeResize(3, count);
      const LocalGuideResult plan =
          PlanLocalGuide(m.guide_cloud, base, *target.base_guide_goal, lookahead, g, &m.guide);
      if (plan.ok && (plan.carrot - base).norm() > 1e-6 && lookahead > 1e-6) {
        const Eigen::Vector2d a = (carrot - base).normalized(), b = (plan.carrot - base).normalized();
        cmd.detour_deg = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) * 180.0 / M_PI;
        carrot = plan.carrot;
      }
    }
    cmd.carrot = carrot;
    PoseTarget t;
    t.pose = Eigen::Isometry3d::Identity();
    t.pose.translation() = Eigen::Vector3d(carrot.x(), carrot.y(), robot_.base_height);
    t.components = PoseComponents::kPosition;
    t.weights = Eigen::Vector3d(m.settings.base_weight, m.settings.base_weight, 0.0);
    task.knot_targets[3] = t;
  }
  if (target.tool_pose) {
    PoseTarget t;
    t.pose = *target.tool_pose;
    const Eigen::Vector3d plain = t.pose.translation();
    if (m.settings.tool_guide && target.tool_guide_goal) {
      // Local guidance (tool_guide.h): the carrot follows a 3-D grid path through the
      // perceived cloud towards the reference point ahead, at the plain carrot's distance.
      const ToolGuideOptions g = MakeToolGuideOptions(m.settings);
      const double lookahead = (plain - tool.translation()).norm();
      const ToolGuideResult plan = PlanToolGuide(m.cloud, tool.translation(),
                                                 *target.tool_guide_goal, lookahead, g,
                                                 &m.tool_guide);
      if (plan.ok && lookahead > 1e-6) {
        const Eigen::Vector3d a = plain - tool.translation(), b = plan.carrot - tool.translation();
        if (b.norm() > 1e-9) {
          cmd.detour_deg = std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
        }
        t.pose.translation() = plan.carrot;
      }
    }
    cmd.tool_carrot = t.pose.translation();
    t.weights.resize(6);
    t.weights << Eigen::Vector3d::Constant(m.settings.tool_position_weight),
        Eigen::Vector3d::Constant(m.settings.tool_orientation_weight);
    task.tool_target = t;
  }
  std::vector<ConvexRegion> link_regions;
  for (std::size_t s = 0; s < m.seeds.size(); ++s) {
    const Region& r = m.regions[s];
    const int b = m.seed_body[s];
    if (!r.usable()) {
      ++cmd.unusable_regions;
      stop("no free region for " + robot_.bodies[b].name + ": " + ToString(r.status) +
           (r.message.empty() ? "" : " (" + r.message + ")"));
      cmd.total_us = Us(t0, Clock::now());
      return cmd;
    }
    const int knot = RobotModel::BodyKnot(b);
    try {
      link_regions.push_back(ConvexRegion::FromHalfspaces(r.A, r.b, r.center));
      task.constraints.push_back({knot, MakeCollisionConstraint(m.alpha_models[b], link_regions.back(),
                                                                ChainConstraintNu(robot_, knot),
                                                                m.collision)});
    } catch (const std::exception& e) {
      stop("region of " + robot_.bodies[b].name + " rejected: " + e.what());
      cmd.total_us = Us(t0, Clock::now());
      return cmd;
    }
  }
  std::optional<StagewiseProblem>& problem = m.problem;
  try {
    problem.emplace(BuildSpatialChainProblem(robot_, measured, task));
    // A link may already cross its freshly built region (regions keep the skeleton inside, not
    // always the whole shape). Relax those rows to their present values: standing still stays
    // feasible, and the link may not cross any further.
    ProblemData standing = CreateProblemData(*problem);
    Evaluate(*problem, Eigen::VectorXd::Zero(n), &standing, false);
    bool relaxed = false;
    for (std::size_t s = 0; s < m.seeds.size(); ++s) {
      SpatialChainTask::KnotConstraint& kc = task.constraints[s];
      std::unique_ptr<ConstraintData> cd = kc.constraint->CreateData();
      const int nu_k = kc.constraint->nu();
      kc.constraint->Calc(cd.get(), standing.xs[kc.knot], Eigen::VectorXd::Zero(nu_k));
      if (cd->c.maxCoeff() <= 0.0) continue;
      kc.constraint = MakeCollisionConstraint(m.alpha_models[m.seed_body[s]], link_regions[s], nu_k,
                                              m.collision, cd->c.cwiseMax(0.0));
      ++cmd.relaxed_links;
      relaxed = true;
    }
    if (relaxed) problem.emplace(BuildSpatialChainProblem(robot_, measured, task));
  } catch (const std::exception& e) {
    stop(std::string("problem rejected: ") + e.what());
    cmd.total_us = Us(t0, Clock::now());
    return cmd;
  }
  const auto t3 = Clock::now();
  cmd.setup_us = Us(t2, t3);

  // --- solve, warm-started from the previous tick.
  m.guess = m.last_u.size() == n ? m.last_u : Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd& guess = m.guess;
  SolveResult res;
  if (force_failure_) {
    res.status = SolveStatus::kNumericalFailure;
    res.message = "forced failure (test hook)";
    res.us = Eigen::VectorXd::Constant(n, 10.0);  // a wild command that must not be applied
  } else {
    res = m.solver->Solve(*problem, guess, m.solver_options, m.warm.empty() ? nullptr : &m.warm);
  }
  const auto t4 = Clock::now();
  cmd.solve_us = Us(t3, t4);
  cmd.status = res.status;
  cmd.iterations = res.iterations;
  cmd.max_violation = res.max_violation;
  cmd.cost = res.cost;

  // --- safety: apply only a command whose knots satisfy the collision constraints (or do not
  // make the violation of standing still worse), scaled down if needed, else stop.
  ProblemData data = CreateProblemData(*problem);
  Evaluate(*problem, Eigen::VectorXd::Zero(n), &data, false);
  const double tol = 10 * m.solver_options.constraint_tolerance;
  const double standing = CollisionViolation(*problem, data);
  const Eigen::VectorXd lo = problem->StackedLowerBounds(), hi = problem->StackedUpperBounds();
  const bool usable_status = res.status == SolveStatus::kSolved ||
                             res.status == SolveStatus::kIterationLimit ||
                             res.status == SolveStatus::kTimeLimit;
  if (usable_status && res.us.size() == n && res.us.allFinite()) {
    for (double scale : {1.0, 0.5, 0.25, 0.125}) {
      const Eigen::VectorXd u = (scale * res.us).cwiseMax(lo.cwiseMin(Eigen::VectorXd::Zero(n)))
                                    .cwiseMin(hi.cwiseMax(Eigen::VectorXd::Zero(n)));
      Evaluate(*problem, u, &data, false);
      if (CollisionViolation(*problem, data) <= std::max(tol, standing)) {
        cmd.u = u;
        cmd.scale = scale;
        if (scale < 1.0) cmd.reason = "command scaled to stay inside the free regions";
        break;
      }
      if (scale == 0.125) stop("solver answer violates the collision constraints");
    }
  } else {
    stop(std::string("solver: ") + ToString(res.status) + (res.message.empty() ? "" : " (" + res.message + ")"));
  }
  if (res.status == SolveStatus::kSolved) {
    m.warm = res.warm_start;
    m.last_u = res.us;
  } else if ((res.status == SolveStatus::kIterationLimit || res.status == SolveStatus::kTimeLimit) &&
             res.warm_start.us.size() == n && res.warm_start.us.allFinite()) {
    // Cut short: the next tick's solve resumes where this one stopped (its problem differs
    // only by this tick's motion). Without it a robot held still by an unfinished solve
    // would meet the same unfinished solve at every tick.
    m.warm = res.warm_start;
    m.last_u = res.warm_start.us;
  } else {
    m.warm = WarmStart{};
    m.last_u.resize(0);
  }
  cmd.total_us = Us(t0, Clock::now());
  return cmd;
}

}  // namespace spatialchain
