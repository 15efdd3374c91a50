// Closed loop: simulator integration, ground truth, start-pose refusal, safe fallback.
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/pose.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/ground_truth.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain {
namespace {

const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

Scenario SmallScenario() {
  Scenario sc;
  sc.name = "test";
  sc.source = "test";
  sc.robot_urdf = kRobot;
  sc.task.kind = Task::Kind::kBaseGoal;
  sc.task.start_base = Eigen::Vector3d(0.0, 0.0, 0.0);
  sc.task.goal = Eigen::Vector2d(1.5, 0.0);
  sc.task.time_limit = 6.0;
  WorldBox cube;
  cube.center = Eigen::Vector3d(0.9, 0.6, 0.4);
  cube.half_extents = Eigen::Vector3d::Constant(0.1);
  cube.label = "cube";
  sc.obstacles = {cube};
  return sc;
}

TEST(Simulator, IntegrationMatchesThePropagationIdentity) {
  // The simulator advances with StepConfiguration; its link poses must be the spatial chain's
  // knots for the same controls.
  const RobotModel robot = LoadRobotModel(kRobot);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    ChainConfiguration c = ChainConfiguration::Neutral(robot);
    c.x = u(rng);
    c.yaw = 2 * u(rng);
    for (int i = 0; i < robot.num_joints(); ++i) c.q[i] = 0.8 * u(rng);
    SpatialChainTask task;
    const StagewiseProblem p = BuildSpatialChainProblem(robot, c, task);
    Eigen::VectorXd us(robot.num_stages());
    for (int k = 0; k < us.size(); ++k) us[k] = 0.4 * u(rng);
    ProblemData d = CreateProblemData(p);
    Rollout(p, us, &d);
    std::vector<Eigen::Isometry3d> bodies;
    ForwardKinematics(robot, StepConfiguration(robot, c, us, task.dt), &bodies, nullptr);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      EXPECT_LT((ToIsometry(d.xs[3 + b]).matrix() - bodies[b].matrix()).cwiseAbs().maxCoeff(),
                1e-9);
    }
  }
}

TEST(GroundTruth, FindsContactsPlacedOnPurpose) {
  const RobotModel robot = LoadRobotModel(kRobot);
  const GroundTruth truth(robot);
  const ChainConfiguration c = ChainConfiguration::Neutral(robot);
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  // A cube overlapping the base box, one at the gripper, one at the forearm, one far away.
  WorldBox far;
  far.center = Eigen::Vector3d(5, 5, 1);
  far.label = "far";
  EXPECT_FALSE(truth.Check(c, {far}, 0.0).contact);
  EXPECT_GT(truth.Check(c, {far}, 0.0).min_clearance, 4.0);
  WorldBox base = far;
  base.center = Eigen::Vector3d(0.45, 0.0, 0.1);  // 0.069 m into the base's x face
  base.label = "at_base";
  auto r = truth.Check(c, {far, base}, 0.0);
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.obstacle, "at_base");
  EXPECT_EQ(r.body, "base_link");
  WorldBox grip = far;
  grip.center = tool.translation() - tool.linear().col(2) * 0.05;  // inside the gripper
  grip.half_extents = Eigen::Vector3d::Constant(0.01);
  grip.label = "at_gripper";
  r = truth.Check(c, {grip}, 0.0);
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.body, "bracelet_link");
  // Just outside the base's x face: 2 cm clearance.
  WorldBox near = far;
  near.center = Eigen::Vector3d(0.381 + 0.02 + 0.1, 0.0, 0.1);
  near.label = "near";
  r = truth.Check(c, {near}, 0.0);
  EXPECT_FALSE(r.contact);
  EXPECT_NEAR(r.min_clearance, 0.02, 1e-6);
  // A moving obstacle reaches the base at t = 1 s.
  WorldBox moving = near;
  moving.velocity = Eigen::Vector3d(-0.05, 0.0, 0.0);
  EXPECT_FALSE(truth.Check(c, {moving}, 0.0).contact);
  EXPECT_TRUE(truth.Check(c, {moving}, 1.0).contact);
}

TEST(Episode, StartInCollisionIsRefused) {
  Scenario sc = SmallScenario();
  sc.obstacles[0].center = Eigen::Vector3d(0.3, 0.0, 0.1);
  try {
    RunEpisode(sc);
    FAIL() << "start in collision accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("start pose is in collision"), std::string::npos) << msg;
    EXPECT_NE(msg.find("cube"), std::string::npos) << msg;
  }
}

TEST(Episode, ForcedBackendFailureStopsTheRobotWithoutContact) {
  Scenario sc = SmallScenario();
  EpisodeOptions o;
  o.force_solver_failure = true;
  o.max_steps = 20;
  const EpisodeResult r = RunEpisode(sc, o);
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.stops, 20);
  ASSERT_EQ(r.log.size(), 20u);
  for (const auto& s : r.log) {
    EXPECT_TRUE(s.stopped);
    EXPECT_EQ(s.u.norm(), 0.0);
  }
  EXPECT_NEAR(r.path_length, 0.0, 1e-12);
  // Held at the start: the whole way is left.
  EXPECT_NEAR(r.goal_distance, (sc.task.goal - sc.task.start_base.head<2>()).norm(), 1e-12);
}

TEST(Episode, ReachesAnEasyGoalWithoutContact) {
  Scenario sc = SmallScenario();
  EpisodeOptions o;
  const EpisodeResult r = RunEpisode(sc, o);
  EXPECT_FALSE(r.contact) << r.termination;
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_GT(r.min_clearance, 0.0);
  EXPECT_GT(r.path_length, 1.2);
  EXPECT_LE(r.goal_distance, sc.task.goal_tolerance);
}

TEST(Carrot, FollowsThePolylineAndNeverMovesBack) {
  const std::vector<Eigen::Vector3d> path = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  double progress = 0.0;
  Eigen::Vector3d c = CarrotOnPolyline(path, {0.2, 0.1, 0}, 0.5, 2.0, &progress);
  EXPECT_NEAR(progress, 0.2, 1e-12);
  EXPECT_TRUE(c.isApprox(Eigen::Vector3d(0.7, 0, 0)));
  c = CarrotOnPolyline(path, {1.1, 0.5, 0}, 0.3, 2.0, &progress);
  EXPECT_NEAR(progress, 1.5, 1e-12);
  EXPECT_TRUE(c.isApprox(Eigen::Vector3d(1, 0.8, 0)));
  c = CarrotOnPolyline(path, {0.0, 0.0, 0}, 0.3, 2.0, &progress);  // behind: progress stays
  EXPECT_GE(progress, 1.0);
  c = CarrotOnPolyline(path, {1.0, 1.0, 0}, 0.5, 1.8, &progress);  // capped at max_arc
  EXPECT_TRUE(c.isApprox(Eigen::Vector3d(1, 0.8, 0)));
}

}  // namespace
}  // namespace spatialchain
