// The closed-loop harness: any Controller plugs in through the registry, the plant clips,
// delays and perturbs commands as configured, experiment rows run what they name.
#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/control/controller.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/experiment.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/plant.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

// A trivial method: drive the base straight at the goal at a fixed speed, arm still. It counts
// its ticks and remembers the largest cloud it was given.
class StraightLineController final : public Controller {
 public:
  StraightLineController(const RobotModel& robot, double dt, double speed)
      : Controller(robot, dt), speed_(speed) {}
  std::string id() const override { return "test-straight"; }
  static int ticks;
  static int max_cloud;

 private:
  void DoReset(const Task&, const ChainConfiguration&) override {}
  ControlCommand DoStep(const Observation& obs) override {
    ++ticks;
    max_cloud = std::max(max_cloud, static_cast<int>(obs.cloud.cols()));
    ControlCommand cmd;
    cmd.u = Eigen::VectorXd::Zero(robot().num_stages());
    const Eigen::Vector2d to = task().goal - Eigen::Vector2d(obs.measured.x, obs.measured.y);
    const Eigen::Rotation2Dd body(-obs.measured.yaw);
    const Eigen::Vector2d v = body * to.normalized() * std::min(speed_, to.norm() / dt());
    cmd.u.head<2>() = v;
    cmd.status = SolveStatus::kSolved;
    return cmd;
  }
  double speed_;
};
int StraightLineController::ticks = 0;
int StraightLineController::max_cloud = 0;

Scenario FreeScenario() {
  Scenario sc;
  sc.name = "free";
  sc.source = "test";
  sc.robot_urdf = kRobot;
  sc.task.kind = Task::Kind::kBaseGoal;
  sc.task.goal = Eigen::Vector2d(1.0, 0.5);
  sc.task.time_limit = 10.0;
  WorldBox far;
  far.center = Eigen::Vector3d(1.0, 2.5, 0.5);  // seen (inside 3 m), never touched
  far.label = "far";
  sc.obstacles = {far};
  return sc;
}

TEST(ControllerInterface, ATrivialControllerRunsThroughTheRegistry) {
  // A speed above the base limit: the plant clips it and counts the clips.
  RegisterController("test-straight", [](const RobotModel& r, const ControllerSettings& s,
                                         const PerceptionSettings&) {
    return std::make_unique<StraightLineController>(r, s.dt, 2.0);
  });
  const auto ids = ControllerIds();
  EXPECT_NE(std::find(ids.begin(), ids.end(), "test-straight"), ids.end());
  EXPECT_NE(std::find(ids.begin(), ids.end(), "spatial-chain"), ids.end());
  StraightLineController::ticks = 0;
  EpisodeOptions options;
  options.controller = "test-straight";
  const EpisodeResult r = RunEpisode(FreeScenario(), options);
  EXPECT_EQ(r.controller, "test-straight");
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_EQ(StraightLineController::ticks, r.steps);
  EXPECT_GT(StraightLineController::max_cloud, 0);  // the sensor's cloud reached it
  EXPECT_GT(r.velocity_clips, 0);
  for (const StepRecord& s : r.log) {
    EXPECT_LE(std::abs(s.u[0]), 0.5 + 1e-12);
    EXPECT_LE(std::abs(s.u[1]), 0.5 + 1e-12);
  }
}

TEST(ControllerInterface, UnknownControllerIsAnErrorListingTheKnownOnes) {
  const RobotModel robot = LoadRobotModel(kRobot);
  try {
    MakeController("nope", robot, ControllerSettings{}, PerceptionSettings{});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spatial-chain"), std::string::npos) << e.what();
  }
}

TEST(ControllerInterface, ObservationOfTheWrongSizeIsRefused) {
  const RobotModel robot = LoadRobotModel(kRobot);
  auto c = MakeController("spatial-chain", robot, ControllerSettings{}, PerceptionSettings{});
  Task task;
  task.goal = Eigen::Vector2d(1, 0);
  c->Reset(task, ChainConfiguration::Neutral(robot));
  Observation obs;
  obs.measured = ChainConfiguration::Neutral(robot);
  obs.measured.q.resize(3);
  EXPECT_THROW(c->Step(obs), std::invalid_argument);
}

TEST(Plant, ClipsToVelocityLimitsAndStopsJointsAtTheirLimits) {
  const RobotModel robot = LoadRobotModel(kRobot);
  Plant plant(robot, PlantSettings{}, 0.05);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  int limited = -1;  // first joint with finite limits
  for (int i = 0; i < robot.num_joints() && limited < 0; ++i) {
    if (std::isfinite(robot.joints[i].upper)) limited = i;
  }
  ASSERT_GE(limited, 0);
  c.q[limited] = robot.joints[limited].upper - 0.01;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(robot.num_stages());
  u[0] = 3.0;
  u[2] = -5.0;
  u[3 + limited] = 1.0;  // would pass the limit by 0.04 rad in one period
  const AppliedCommand a = plant.Apply(u, false, c);
  EXPECT_TRUE(a.velocity_clipped);
  EXPECT_TRUE(a.position_clipped);
  EXPECT_DOUBLE_EQ(a.u[0], robot.base_limits.vx);
  EXPECT_DOUBLE_EQ(a.u[2], -robot.base_limits.wz);
  const ChainConfiguration next = plant.Advance(c, a.u, 0.05);
  EXPECT_NEAR(next.q[limited], robot.joints[limited].upper, 1e-12);
  EXPECT_EQ(plant.velocity_clips(), 1);
  EXPECT_EQ(plant.position_clips(), 1);
}

TEST(Plant, DelayAppliesTheCommandComputedKTicksEarlier) {
  const RobotModel robot = LoadRobotModel(kRobot);
  PlantSettings s;
  s.delay_steps = 3;
  Plant plant(robot, s, 0.05);
  const ChainConfiguration c = ChainConfiguration::Neutral(robot);
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(robot.num_stages());
    u[0] = 0.01 * t;
    const AppliedCommand a = plant.Apply(u, false, c);
    if (t < 3) {
      EXPECT_TRUE(a.stopped);
      EXPECT_EQ(a.u.norm(), 0.0);
    } else {
      EXPECT_NEAR(a.u[0], 0.01 * (t - 3), 1e-15) << "tick " << t;
    }
  }
}

TEST(Plant, NoiseHasTheConfiguredSpreadAndSparesStops) {
  const RobotModel robot = LoadRobotModel(kRobot);
  PlantSettings s;
  s.command_noise = 0.02;
  s.delay_steps = 1;
  s.seed = 7;
  Plant plant(robot, s, 0.05);
  const ChainConfiguration c = ChainConfiguration::Neutral(robot);
  double sum = 0, sum2 = 0;
  int n = 0;
  bool previous_stopped = true;
  for (int t = 0; t < 4000; ++t) {
    const bool stop = t % 2 == 0;  // alternate: the noise gate must look at the applied one
    Eigen::VectorXd u = Eigen::VectorXd::Zero(robot.num_stages());
    const AppliedCommand a = plant.Apply(u, stop, c);
    if (t > 0) {
      EXPECT_EQ(a.stopped, previous_stopped);
      if (a.stopped) {
        EXPECT_EQ(a.u.norm(), 0.0);
      } else {
        sum += a.u[0];
        sum2 += a.u[0] * a.u[0];
        ++n;
      }
    }
    previous_stopped = stop;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
}

TEST(Plant, SameSeedSameNoise) {
  const RobotModel robot = LoadRobotModel(kRobot);
  PlantSettings s;
  s.command_noise = 0.05;
  Plant a(robot, s, 0.05), b(robot, s, 0.05);
  const ChainConfiguration c = ChainConfiguration::Neutral(robot);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(robot.num_stages(), 0.1);
  for (int t = 0; t < 20; ++t) EXPECT_EQ(a.Apply(u, false, c).u, b.Apply(u, false, c).u);
}

TEST(Experiment, EveryRowRunsTheBackendItNames) {
  ExperimentOptions o;
  o.protocol = "forest";
  o.reps = 1;
  o.densities = {0.4};
  o.backends = {"alddp", "nlopt"};
  o.max_steps = 15;
  o.jobs = 2;
  o.keep_step_logs = true;
  const ExperimentReport report = RunExperiment(o);
  ASSERT_EQ(report.rows.size(), 2u);
  int checked = 0;
  for (const EpisodeRow& e : report.episodes) {
    ASSERT_TRUE(e.error.empty()) << e.error;
    EXPECT_EQ(e.result.backend, e.backend);
    ASSERT_FALSE(e.result.log.empty());
    for (const StepRecord& s : e.result.log) {
      if (s.solver_id.empty()) continue;  // a tick that stopped before its solve
      EXPECT_EQ(s.solver_id, e.backend);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(Experiment, SeedBaseGivesAnotherFamily) {
  ExperimentOptions o;
  o.protocol = "multifaceted";
  o.reps = 2;
  o.max_steps = 0;
  o.seed_base = 1000;
  const ExperimentReport report = RunExperiment(o);
  ASSERT_EQ(report.episodes.size(), 2u);
  EXPECT_EQ(report.episodes[0].seed, 1000u);
  EXPECT_EQ(report.episodes[1].seed, 1001u);
}

TEST(Scenario, ControllerIdIsParsedAndValidated) {
  const std::string goal = "task: {kind: base_goal, goal: [1, 0]}\n";
  EXPECT_EQ(ParseScenario(goal + "controller: {id: spatial-chain}\n", "c.yaml").controller.id,
            "spatial-chain");
  EXPECT_THROW(ParseScenario(goal + "controller: {id: nope}\n", "c.yaml"), std::invalid_argument);
}

// The shipped dynamic scenario: walkers cross the base's way sideways; with the speed bound
// (perception.max_obstacle_speed) and recovery of lost clearance the base reaches the goal.
TEST(ShippedScenarios, DynamicReachesTheGoalWithoutContact) {
  const Scenario sc = LoadScenario(DataPath("scenarios/dynamic.yaml"));
  ASSERT_GT(sc.perception.max_obstacle_speed, 0.0);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_FALSE(r.contact) << r.contact_body << " with " << r.contact_obstacle;
}

// Without the bound, the tracker and with links only held where they are (the session-3 behaviour)
// the first walker pushes into the base: the two mechanisms are what makes the difference.
TEST(ShippedScenarios, DynamicWithoutSpeedBoundOrRecoveryEndsInContact) {
  Scenario sc = LoadScenario(DataPath("scenarios/dynamic.yaml"));
  sc.perception.max_obstacle_speed = 0.0;
  sc.perception.track_obstacles = false;
  sc.controller.recovery_fraction = 0.0;
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_TRUE(r.contact) << r.termination;
  EXPECT_EQ(r.contact_obstacle.rfind("walker", 0), 0u) << r.contact_obstacle;
}

// The floor is known to the robot but is no point of the cloud: the arm links' regions get the
// plane z ≥ floor_margin. A tool target on the floor is then approached without a floor
// contact; without the plane the arm goes through the floor.
Scenario ToolOnTheFloor() {
  Scenario sc;
  sc.name = "floor";
  sc.source = "test";
  sc.robot_urdf = kRobot;
  sc.task.kind = Task::Kind::kToolTargets;
  sc.task.start_joints = Eigen::VectorXd::Zero(6);
  TaskTarget t;
  t.tool_pose.translation() = Eigen::Vector3d(1.5, 0.0, -0.05);
  sc.task.targets = {t};
  sc.task.reference = {Eigen::Vector3d(0.4, 0.0, 1.2), t.tool_pose.translation()};
  sc.task.time_limit = 6.0;
  WorldBox far;
  far.center = Eigen::Vector3d(0.0, 2.5, 0.5);
  far.label = "far";
  sc.obstacles = {far};
  return sc;
}

TEST(Floor, ArmLinksStayAboveTheFloor) {
  const EpisodeResult r = RunEpisode(ToolOnTheFloor());
  EXPECT_FALSE(r.contact) << r.termination;
  Scenario off = ToolOnTheFloor();
  off.controller.floor_margin = -1.0;
  const EpisodeResult without = RunEpisode(off);
  EXPECT_TRUE(without.contact);
  EXPECT_EQ(without.contact_kind, "floor");
}

}  // namespace
}  // namespace spatialchain
