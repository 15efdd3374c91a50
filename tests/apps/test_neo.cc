// The NEO baseline: damper rows against finite differences, the damper holding a base driven
// at a wall at full speed, a free-space target reached, an infeasible QP stopping the robot,
// and one episode of each protocol through the harness.
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/finite_differences.h"
#include "spatialchain/control/neo_controller.h"
#include "spatialchain/control/velocity_dampers.h"
#include "spatialchain/formulation/closest_point.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/stage_jacobian.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";
const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";

double U(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

ChainConfiguration RandomConfiguration(const RobotModel& robot, std::mt19937& rng) {
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.x = U(rng, -1, 1);
  c.y = U(rng, -1, 1);
  c.yaw = U(rng, -3, 3);
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[i];
    c.q[i] = std::isfinite(j.lower) ? U(rng, 0.8 * j.lower, 0.8 * j.upper) : U(rng, -3, 3);
  }
  return c;
}

// Smallest true distance from any link shape to any cloud point (pairs whose bounding spheres
// are more than 0.2 m apart are skipped: the check is about distances near d_s).
double MinDistance(const RobotModel& robot, const ChainConfiguration& c, const PointCloud& cloud) {
  std::vector<Eigen::Isometry3d> poses;
  ForwardKinematics(robot, c, &poses, nullptr);
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const PlacedShape& s : robot.bodies[b].shapes) {
      const Eigen::AlignedBox3d box = s.shape.BoundingBox();
      const Eigen::Vector3d center = poses[b] * (s.origin * box.center());
      const double radius = 0.5 * box.diagonal().norm();
      for (int i = 0; i < cloud.cols(); ++i) {
        if ((cloud.col(i) - center).norm() > radius + 0.2) continue;
        d = std::min(d, DistanceToShape(s, poses[b], cloud.col(i)).distance);
      }
    }
  }
  return d;
}

// A vertical wall of points x = x0, |y| ≤ half_width, z ∈ [0, height], spacing `step`.
PointCloud Wall(double x0, double half_width, double height, double step) {
  std::vector<Eigen::Vector3d> pts;
  for (double y = -half_width; y <= half_width + 1e-9; y += step) {
    for (double z = 0.0; z <= height + 1e-9; z += step) pts.emplace_back(x0, y, z);
  }
  PointCloud c(3, static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<int>(i)) = pts[i];
  return c;
}

// Each row's left side is the approach speed −ḋ of its (shape, point) pair along u, by central
// differences of the configuration; and it is n̂ᵀ J_p of the closest link point.
TEST(NeoDampers, RowsAreMinusTheDistanceRateByFiniteDifferences) {
  const RobotModel robot = LoadRobotModel(kRobot);
  const int n = robot.num_stages();
  VelocityDampers dampers(robot, VelocityDamperOptions{});
  std::mt19937 rng(3);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const ChainConfiguration c = RandomConfiguration(robot, rng);
    std::vector<Eigen::Isometry3d> poses;
    ForwardKinematics(robot, c, &poses, nullptr);
    // Points scattered around every body, some inside the influence distance.
    PointCloud cloud(3, 20 * static_cast<int>(poses.size()));
    for (int i = 0; i < cloud.cols(); ++i) {
      cloud.col(i) = poses[i % poses.size()] *
                     Eigen::Vector3d(U(rng, -0.5, 0.5), U(rng, -0.5, 0.5), U(rng, -0.3, 0.5));
    }
    const KdTreeCloud tree(cloud);
    dampers.Build(poses, tree);
    Eigen::VectorXd u(n);
    for (int k = 0; k < n; ++k) u[k] = U(rng, -1, 1);
    // d(t): every row's distance after moving along u for time t; −ḋ(0) by the checker.
    const auto distances = [&](const Eigen::VectorXd& t) {
      std::vector<Eigen::Isometry3d> moved;
      ForwardKinematics(robot, StepConfiguration(robot, c, u, t[0]), &moved, nullptr);
      Eigen::VectorXd d(dampers.rows());
      for (int r = 0; r < dampers.rows(); ++r) {
        const DamperRow& row = dampers.info()[r];
        d[r] = DistanceToShape(dampers.shape(row.shape), moved[dampers.shape_body(row.shape)],
                               row.point_xyz)
                   .distance;
      }
      return d;
    };
    const Eigen::MatrixXd rate = -(dampers.A().topRows(dampers.rows()) * u);  // ḋ = −A u
    EXPECT_TRUE(testing_util::MatchesDifferences(rate, distances, Eigen::VectorXd::Zero(1),
                                                 1e-5, false, "d'"))
        << "trial " << trial;
    for (int r = 0; r < dampers.rows(); ++r) {
      const DamperRow& row = dampers.info()[r];
      const int b = dampers.shape_body(row.shape);
      EXPECT_LT(row.distance, 0.3);
      EXPECT_NEAR(dampers.b()[r], (row.distance - 0.05) / 0.25, 1e-12);
      Eigen::MatrixXd Jp(3, n);
      StagePointJacobian(robot, poses, b, row.closest, Jp);
      EXPECT_LT((dampers.A().row(r) - row.normal.transpose() * Jp).cwiseAbs().maxCoeff(), 1e-9);
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
}

// The base task of the forest with a wall across the way; a long lookahead makes the servo ask
// for more than the velocity limit, so the base drives at the wall at full speed.
TEST(NeoController, HoldsTheStopDistanceWhenDrivenAtAWallAtFullSpeed) {
  const RobotModel robot = LoadRobotModel(kRobot);
  ControllerSettings settings;
  NeoController neo(robot, settings, PerceptionSettings{});
  Task task;
  task.goal = Eigen::Vector2d(4.0, 0.0);
  task.lookahead = 3.0;
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  neo.Reset(task, c);
  Observation obs;
  obs.cloud = Wall(1.6, 1.5, 1.6, 0.05);
  double min_d = std::numeric_limits<double>::infinity(), top_speed = 0.0;
  int warm = 0, steps = 0;
  for (; steps < 200; ++steps) {
    obs.time = steps * settings.dt;
    obs.measured = c;
    const ControlCommand cmd = neo.Step(obs);
    ASSERT_FALSE(cmd.stopped) << cmd.reason;
    EXPECT_EQ(cmd.solver_id, "goldfarb-idnani");
    warm += neo.last_warm_started();
    top_speed = std::max(top_speed, cmd.u[0]);
    c = StepConfiguration(robot, c, cmd.u, settings.dt);
    min_d = std::min(min_d, MinDistance(robot, c, obs.cloud));
    ASSERT_GE(min_d, 0.05 - 0.005) << "step " << steps;
  }
  EXPECT_NEAR(top_speed, robot.base_limits.vx, 1e-6);  // it did approach at full speed
  EXPECT_LT(min_d, 0.07);                              // and came close to the stop distance
  EXPECT_GT(warm, steps / 2);                          // warm starts were used
}

TEST(NeoController, ReachesAStaticToolTargetInFreeSpace) {
  const RobotModel robot = LoadRobotModel(kRobot);
  ControllerSettings settings;
  NeoController neo(robot, settings, PerceptionSettings{});
  std::mt19937 rng(11);
  for (int trial = 0; trial < 3; ++trial) {
    ChainConfiguration c = RandomConfiguration(robot, rng), goal = c;
    goal.x += U(rng, -0.6, 0.6);
    goal.y += U(rng, -0.6, 0.6);
    for (int i = 0; i < robot.num_joints(); ++i) goal.q[i] += U(rng, -0.3, 0.3);
    std::vector<Eigen::Isometry3d> poses;
    Eigen::Isometry3d start_tool, target;
    ForwardKinematics(robot, c, &poses, &start_tool);
    ForwardKinematics(robot, goal, &poses, &target);
    Task task;
    task.kind = Task::Kind::kToolTargets;
    TaskTarget t;
    t.tool_pose = target;
    task.targets = {t};
    task.reference = {start_tool.translation(), target.translation()};
    neo.Reset(task, c);
    Observation obs;
    double pos = 0.0, rot = 0.0;
    bool arrived = false;
    for (int step = 0; step < 600 && !arrived; ++step) {
      obs.measured = c;
      const ControlCommand cmd = neo.Step(obs);
      ASSERT_FALSE(cmd.stopped) << cmd.reason;
      arrived = cmd.reason.rfind("arrived", 0) == 0;
      c = StepConfiguration(robot, c, cmd.u, settings.dt);
      Eigen::Isometry3d tool;
      ForwardKinematics(robot, c, &poses, &tool);
      pos = (tool.translation() - target.translation()).norm();
      rot = Eigen::AngleAxisd(tool.linear().transpose() * target.linear()).angle();
    }
    // NEO stops once Σ|error| < 0.01 (position and rotation-vector components together).
    EXPECT_TRUE(arrived) << "trial " << trial;
    EXPECT_LT(pos, 0.01) << "trial " << trial;
    EXPECT_LT(rot, 0.01) << "trial " << trial;
  }
}

// The base between two walls, closer than d_s to both: the dampers ask it to move away from
// both at once, which no velocity does; the QP says infeasible and the robot stops.
TEST(NeoController, InfeasibleDampersStopTheRobot) {
  const RobotModel robot = LoadRobotModel(kRobot);
  NeoController neo(robot, ControllerSettings{}, PerceptionSettings{});
  Task task;
  task.goal = Eigen::Vector2d(3.0, 0.0);
  const ChainConfiguration c = ChainConfiguration::Neutral(robot);
  neo.Reset(task, c);
  // The base box is 0.612 m wide: walls 0.03 m from its sides, along its length.
  std::vector<Eigen::Vector3d> pts;
  for (double x = -0.4; x <= 0.4; x += 0.05) {
    for (double z = 0.05; z <= 0.25; z += 0.05) {
      pts.emplace_back(x, 0.306 + 0.03, z);
      pts.emplace_back(x, -0.306 - 0.03, z);
    }
  }
  Observation obs;
  obs.measured = c;
  obs.cloud.resize(3, static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) obs.cloud.col(static_cast<int>(i)) = pts[i];
  const ControlCommand cmd = neo.Step(obs);
  EXPECT_TRUE(cmd.stopped);
  EXPECT_EQ(cmd.status, SolveStatus::kInfeasible);
  EXPECT_EQ(cmd.u.norm(), 0.0);
  EXPECT_NE(cmd.reason.find("infeasible"), std::string::npos) << cmd.reason;
  // One wall only: it can move away, so the QP is feasible again.
  Observation one = obs;
  std::vector<int> keep;
  for (int i = 0; i < obs.cloud.cols(); ++i) {
    if (obs.cloud(1, i) > 0) keep.push_back(i);
  }
  one.cloud.resize(3, static_cast<int>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i)
    one.cloud.col(static_cast<int>(i)) = obs.cloud.col(keep[i]);
  const ControlCommand away = neo.Step(one);
  EXPECT_FALSE(away.stopped) << away.reason;
  std::vector<Eigen::Isometry3d> poses;
  ForwardKinematics(robot, c, &poses, nullptr);
  EXPECT_LE(away.u[1], -0.08 + 1e-6);  // away from the wall at y > 0 at ≥ ξ(d_s − d)/(d_i − d_s)
}

TEST(NeoController, IsRegisteredAndRejectsBadOptions) {
  const RobotModel robot = LoadRobotModel(kRobot);
  auto c = MakeController("neo", robot, ControllerSettings{}, PerceptionSettings{});
  EXPECT_EQ(c->id(), "neo");
  NeoOptions o;
  o.dampers.stop = 0.4;  // beyond the influence distance
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(NeoController(robot, ControllerSettings{}, PerceptionSettings{}, o),
               std::invalid_argument);
  o = NeoOptions{};
  o.joint_stop = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
}

// One seed of each protocol through the harness: runs to its end and records its outcome
// (the paper reports NEO at 0.2 on the multifaceted task; nothing here asks it to succeed).
void RunOne(Scenario sc, const std::string& what, int max_steps) {
  EpisodeOptions o;
  o.controller = "neo";
  o.max_steps = max_steps;
  EpisodeResult r;
  ASSERT_NO_THROW(r = RunEpisode(sc, o)) << what;
  EXPECT_EQ(r.controller, "neo");
  EXPECT_FALSE(r.termination.empty());
  EXPECT_GT(r.steps, 0);
  int solved = 0;
  for (const StepRecord& s : r.log) solved += s.solver_id == "goldfarb-idnani" && !s.stopped;
  EXPECT_GT(solved, 0);
  std::cout << what << ": " << FormatEpisodeSummary(r) << "\n";
}

TEST(NeoRegression, ForestDensity07Pair0) {
  Scenario sc = LoadScenario(kScenarios + "forest_d07.yaml", 10001u);
  SetForestEpisode(&sc, 0.7, 0);
  RunOne(sc, "forest 0.7 pair 0 seed 10001", -1);
}

// Capped at 500 ticks (25 s, past the bar and the top layer): inside the bookcase every tick
// has ~2000 damper rows (~10 ms), too slow for the unit budget over the whole 90 s episode.
TEST(NeoRegression, Multifaceted) {
  RunOne(LoadScenario(kScenarios + "multifaceted.yaml", 1u), "multifaceted seed 1", 500);
}

}  // namespace
}  // namespace spatialchain
