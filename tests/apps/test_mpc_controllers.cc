// The MPC baselines (BASELINES §2–§3) in closed loop: each reaches a static target in free
// space, SLQ-MPC's barrier keeps it off a sensed wall, both are registered and refuse bad
// options, and one seed of each protocol runs through the harness without contact (success is
// recorded as a test property, not asserted: the paper's figures are below 1 for both).
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/control/coupled_mpc_controller.h"
#include "spatialchain/control/slq_mpc_controller.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";
const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";
// A plan slack above this is a "slack contact" (sim/episode.h kSlackTickThreshold).
constexpr double kSlackTick = 1e-3;

Task BaseTask(const ChainConfiguration& start, const Eigen::Vector2d& goal) {
  Task task;
  task.start_base << start.x, start.y, start.yaw;
  task.start_joints = start.q;
  task.goal = goal;
  task.reference = {Eigen::Vector3d(start.x, start.y, 0.0), Eigen::Vector3d(goal.x(), goal.y(), 0)};
  return task;
}

// Runs `ticks` periods of `controller` from `c` with the exact plant and `cloud` seen every
// tick; returns the final configuration; counts stopped ticks.
ChainConfiguration RunFree(Controller* controller, ChainConfiguration c, int ticks,
                           const PointCloud& cloud, int* stops, double* min_clearance = nullptr) {
  Observation obs;
  obs.cloud = cloud;
  for (int step = 0; step < ticks; ++step) {
    obs.time = step * controller->dt();
    obs.measured = c;
    const ControlCommand cmd = controller->Step(obs);
    *stops += cmd.stopped;
    if (min_clearance) *min_clearance = std::min(*min_clearance, cmd.region_clearance);
    c = StepConfiguration(controller->robot(), c, cmd.u, controller->dt());
  }
  return c;
}

// A coarse ESDF keeps the free-space tests light (the grid is 0.05 m in the protocols).
SlqMpcOptions LightSlq() {
  SlqMpcOptions o;
  o.esdf_resolution = 0.1;
  o.esdf_margin = 1.0;
  return o;
}

TEST(SlqMpc, ReachesAStaticBaseTargetInFreeSpace) {
  const RobotModel robot = LoadRobotModel(kRobot);
  SlqMpcController slq(robot, ControllerSettings{}, PerceptionSettings{}, LightSlq());
  const ChainConfiguration start = ChainConfiguration::Neutral(robot);
  const Eigen::Vector2d goal(1.2, 0.4);
  slq.Reset(BaseTask(start, goal), start);
  int stops = 0;
  const ChainConfiguration end = RunFree(&slq, start, 160, PointCloud(3, 0), &stops);
  const double error = (Eigen::Vector2d(end.x, end.y) - goal).norm();
  std::cout << "  base error " << goal.norm() << " m -> " << error << " m\n";
  EXPECT_EQ(stops, 0);
  EXPECT_LT(error, 0.05);
  EXPECT_LT((end.q - start.q).cwiseAbs().maxCoeff(), 0.05);  // posture held
}

TEST(SlqMpc, ReachesAStaticToolTargetInFreeSpace) {
  const RobotModel robot = LoadRobotModel(kRobot);
  SlqMpcController slq(robot, ControllerSettings{}, PerceptionSettings{}, LightSlq());
  ChainConfiguration start = ChainConfiguration::Neutral(robot), goal = start;
  goal.x += 0.3;
  goal.y -= 0.2;
  for (int i = 0; i < robot.num_joints(); ++i) goal.q[i] += 0.25 * std::cos(1.0 + i);
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d tool0, target;
  ForwardKinematics(robot, start, &poses, &tool0);
  ForwardKinematics(robot, goal, &poses, &target);
  Task task;
  task.kind = Task::Kind::kToolTargets;
  TaskTarget t;
  t.tool_pose = target;
  task.targets = {t};
  task.reference = {tool0.translation(), target.translation()};
  slq.Reset(task, start);
  int stops = 0;
  const ChainConfiguration end = RunFree(&slq, start, 160, PointCloud(3, 0), &stops);
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, end, &poses, &tool);
  const double pos = (tool.translation() - target.translation()).norm();
  const double rot = Eigen::AngleAxisd(tool.linear().transpose() * target.linear()).angle();
  std::cout << "  tool error " << (tool0.translation() - target.translation()).norm() << " m -> "
            << pos << " m, " << rot << " rad\n";
  EXPECT_EQ(stops, 0);
  EXPECT_LT(pos, 0.02);
  EXPECT_LT(rot, 0.05);
}

// A wall of points across the path at x = 1.0: the base (front at 0.31 m) is held off it by
// the barrier on the ESDF: every sphere keeps h > 0 and the true base front stays clear.
TEST(SlqMpc, BarrierHoldsTheBaseOffASensedWall) {
  const RobotModel robot = LoadRobotModel(kRobot);
  SlqMpcController slq(robot, ControllerSettings{}, PerceptionSettings{}, LightSlq());
  const ChainConfiguration start = ChainConfiguration::Neutral(robot);
  slq.Reset(BaseTask(start, Eigen::Vector2d(2.0, 0.0)), start);
  std::vector<Eigen::Vector3d> pts;
  for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.05) {
    for (double z = 0.0; z <= 1.5 + 1e-9; z += 0.05) pts.emplace_back(1.0, y, z);
  }
  PointCloud wall(3, static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) wall.col(static_cast<int>(i)) = pts[i];
  int stops = 0;
  double h = std::numeric_limits<double>::infinity();
  const ChainConfiguration end = RunFree(&slq, start, 120, wall, &stops, &h);
  std::cout << "  base x " << end.x << " m, smallest h " << h << " m\n";
  EXPECT_GT(h, 0.0);
  EXPECT_GT(end.x, 0.2);         // it did drive towards the wall
  EXPECT_LT(end.x + 0.31, 1.0);  // and its front stays in front of it
}

// The snapshot of a tick's problem costs what the live one does at that tick, and still does
// after the controller's distance field has moved on (the wall gone from the cloud).
TEST(SlqMpc, SnapshotProblemKeepsItsTicksField) {
  const RobotModel robot = LoadRobotModel(kRobot);
  SlqMpcController slq(robot, ControllerSettings{}, PerceptionSettings{}, LightSlq());
  const ChainConfiguration start = ChainConfiguration::Neutral(robot);
  slq.Reset(BaseTask(start, Eigen::Vector2d(2.0, 0.0)), start);
  EXPECT_EQ(slq.SnapshotProblem(), nullptr);
  std::vector<Eigen::Vector3d> pts;
  for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.05) {
    for (double z = 0.0; z <= 1.5 + 1e-9; z += 0.05) pts.emplace_back(0.7, y, z);
  }
  PointCloud wall(3, static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) wall.col(static_cast<int>(i)) = pts[i];
  int stops = 0;
  const ChainConfiguration c = RunFree(&slq, start, 3, wall, &stops);
  const std::shared_ptr<const StagewiseProblem> snapshot = slq.SnapshotProblem();
  ASSERT_NE(snapshot, nullptr);
  const Eigen::VectorXd guess = slq.last_guess();
  ProblemData live_data = CreateProblemData(*slq.last_problem());
  ProblemData snap_data = CreateProblemData(*snapshot);
  const double live = Evaluate(*slq.last_problem(), guess, &live_data, false);
  EXPECT_EQ(Evaluate(*snapshot, guess, &snap_data, false), live);
  const StagewiseProblem shallow = *slq.last_problem();  // still reads the live field
  RunFree(&slq, c, 2, PointCloud(3, 0), &stops);         // the wall is no longer seen: cleared
  EXPECT_EQ(Evaluate(*snapshot, guess, &snap_data, false), live);
  EXPECT_NE(Evaluate(shallow, guess, &live_data, false), live);  // why the snapshot is needed
}

// Coupled-MPC with periods of 0.2 s (shift 0.2 s, its first stage) keeps the loop within the
// test budget; the approach is slow (base velocity weights 31 against lag 5.5), so 16 s.
void CoupledReachesBaseTarget(const std::string& backend) {
  const RobotModel robot = LoadRobotModel(kRobot);
  ControllerSettings settings;
  settings.dt = 0.2;
  settings.backend = backend;
  CoupledMpcOptions options;
  options.solve.shift_s = 0.2;
  CoupledMpcController mpc(robot, settings, PerceptionSettings{}, options);
  const ChainConfiguration start = ChainConfiguration::Neutral(robot);
  const Eigen::Vector2d goal(0.8, 0.3);
  mpc.Reset(BaseTask(start, goal), start);
  int stops = 0;
  const ChainConfiguration end = RunFree(&mpc, start, 80, PointCloud(3, 0), &stops);
  const double error = (Eigen::Vector2d(end.x, end.y) - goal).norm();
  std::cout << "  " << backend << ": base error " << goal.norm() << " m -> " << error
            << " m, slack " << mpc.last_max_slack() << "\n";
  EXPECT_EQ(stops, 0);
  EXPECT_LT(error, 0.05);
  EXPECT_LT(mpc.last_max_slack(), 1e-3);  // free space: only the region boxes' planes
  EXPECT_EQ(mpc.last_planes().size(), mpc.spheres().spheres.size());
}
TEST(CoupledMpc, ReachesAStaticBaseTargetInFreeSpaceIpopt) { CoupledReachesBaseTarget("ipopt"); }
TEST(CoupledMpc, ReachesAStaticBaseTargetInFreeSpaceAlddp) { CoupledReachesBaseTarget("alddp"); }

// Between walls 0.6 m apart the chassis spheres (r 0.383 + m 0.02) cannot meet their planes:
// the plan needs slack, and the command reports it (steps.csv `plan_slack`, the episode's
// `slack_ticks`).
TEST(CoupledMpc, CommandReportsThePlanSlack) {
  const RobotModel robot = LoadRobotModel(kRobot);
  ControllerSettings settings;
  settings.dt = 0.2;
  settings.backend = "alddp";
  CoupledMpcOptions options;
  options.solve.shift_s = 0.2;
  CoupledMpcController mpc(robot, settings, PerceptionSettings{}, options);
  const ChainConfiguration start = ChainConfiguration::Neutral(robot);
  mpc.Reset(BaseTask(start, Eigen::Vector2d(1.0, 0.0)), start);
  std::vector<Eigen::Vector3d> pts;
  for (double x = -1.0; x <= 2.0; x += 0.05)
    for (double z = 0.0; z <= 1.0; z += 0.05)
      for (double y : {-0.3, 0.3}) pts.emplace_back(x, y, z);
  Observation obs;
  obs.cloud = PointCloud(3, static_cast<int>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) obs.cloud.col(static_cast<int>(i)) = pts[i];
  obs.measured = start;
  const ControlCommand walls = mpc.Step(obs);
  EXPECT_GT(walls.plan_slack, kSlackTick) << walls.reason;
  EXPECT_EQ(walls.plan_slack, mpc.last_max_slack());
  obs.cloud = PointCloud(3, 0);
  obs.time = settings.dt;
  const ControlCommand free = mpc.Step(obs);
  EXPECT_LT(free.plan_slack, kSlackTick);
  EXPECT_EQ(free.plan_slack, mpc.last_max_slack());
}

TEST(MpcControllers, AreRegisteredAndRejectBadOptions) {
  const RobotModel robot = LoadRobotModel(kRobot);
  for (const std::string id : {"slq-mpc", "coupled-mpc"}) {
    auto c = MakeController(id, robot, ControllerSettings{}, PerceptionSettings{});
    EXPECT_EQ(c->id(), id);
  }
  SlqMpcOptions slq;
  slq.stage_dt = 5.0;  // longer than the horizon
  std::string why;
  EXPECT_FALSE(slq.IsValid(&why));
  EXPECT_NE(why.find("stage_dt"), std::string::npos) << why;
  EXPECT_THROW(SlqMpcController(robot, ControllerSettings{}, PerceptionSettings{}, slq),
               std::invalid_argument);
  CoupledMpcOptions coupled;
  coupled.arm_box = 0.1;  // shorter than the seed
  EXPECT_FALSE(coupled.IsValid(&why));
  EXPECT_THROW(CoupledMpcController(robot, ControllerSettings{}, PerceptionSettings{}, coupled),
               std::invalid_argument);
  ControllerSettings bad;
  bad.backend = "no-such-backend";
  EXPECT_THROW(SlqMpcController(robot, bad, PerceptionSettings{}), std::invalid_argument);
  coupled = CoupledMpcOptions{};
  coupled.solve.backend_options["ipopt.no_such_option"] = "1";
  EXPECT_THROW(CoupledMpcController(robot, ControllerSettings{}, PerceptionSettings{}, coupled),
               std::invalid_argument);
}

// One seed through the harness, capped at `max_steps`: no ground-truth contact, and solves
// answered; success recorded as a property.
void RunOne(Scenario sc, const std::string& controller, const std::string& backend,
            const std::string& what, int max_steps) {
  EpisodeOptions o;
  o.controller = controller;
  o.backend = backend;
  o.max_steps = max_steps;
  EpisodeResult r;
  ASSERT_NO_THROW(r = RunEpisode(sc, o)) << what;
  EXPECT_EQ(r.controller, controller);
  EXPECT_FALSE(r.contact) << what << ": " << r.termination << " " << r.contact_link << " / "
                          << r.contact_obstacle;
  int answered = 0;
  for (const StepRecord& s : r.log) answered += !s.stopped;
  EXPECT_GT(answered, r.steps / 2) << what;
  ::testing::Test::RecordProperty("success", r.success ? "1" : "0");
  ::testing::Test::RecordProperty("termination", r.termination);
  std::cout << what << ": " << FormatEpisodeSummary(r) << "\n";
}

Scenario Forest() {
  Scenario sc = LoadScenario(kScenarios + "forest_d07.yaml", 10001u);
  SetForestEpisode(&sc, 0.7, 0);
  return sc;
}

// Capped for the unit budget: SLQ-MPC at 12 s / 10 s of the episodes; Coupled-MPC with ipopt
// takes ~0.1–0.3 s per tick, so 30 ticks (1.5 s) of each protocol.
TEST(MpcRegression, SlqForestDensity07Pair0) {
  RunOne(Forest(), "slq-mpc", "alddp", "slq-mpc forest 0.7 pair 0 seed 10001", 240);
}
TEST(MpcRegression, SlqMultifaceted) {
  RunOne(LoadScenario(kScenarios + "multifaceted.yaml", 1u), "slq-mpc", "alddp",
         "slq-mpc multifaceted seed 1", 200);
}
TEST(MpcRegression, CoupledForestDensity07Pair0) {
  RunOne(Forest(), "coupled-mpc", "ipopt", "coupled-mpc forest 0.7 pair 0 seed 10001", 30);
}
TEST(MpcRegression, CoupledMultifaceted) {
  RunOne(LoadScenario(kScenarios + "multifaceted.yaml", 1u), "coupled-mpc", "ipopt",
         "coupled-mpc multifaceted seed 1", 30);
}

}  // namespace
}  // namespace spatialchain
