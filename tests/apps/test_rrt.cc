// The RRT baseline (BASELINES.md §1): validity checker against an independent FCL query,
// whole-body IK, time parameterisation, tracking, plan_fail, and one seed of each protocol.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/finite_differences.h"
#include "spatialchain/control/rrt_controller.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/ground_truth.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";
constexpr double kPi = 3.14159265358979323846;

RobotModel Robot(const Scenario& sc) {
  RobotLoadOptions lo;
  lo.tip = sc.robot_tip;
  lo.sidecar = sc.robot_sidecar;
  return LoadRobotModel(sc.robot_urdf, lo);
}

PriorMap MapOf(const std::vector<WorldBox>& boxes) {
  PriorMap map;
  for (const auto& b : boxes)
    map.boxes.push_back(PriorBox{b.center, b.half_extents, b.yaw, b.label});
  return map;
}

ChainConfiguration RandomConfig(const RobotModel& robot, const Eigen::Vector2d& lo,
                                const Eigen::Vector2d& hi, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.x = lo.x() + (hi.x() - lo.x()) * u(*rng);
  c.y = lo.y() + (hi.y() - lo.y()) * u(*rng);
  c.yaw = kPi * (2.0 * u(*rng) - 1.0);
  for (int i = 0; i < robot.num_joints(); ++i) {
    const ChainJoint& j = robot.joints[static_cast<std::size_t>(i)];
    const double a = std::isfinite(j.lower) ? j.lower : -kPi;
    const double b = std::isfinite(j.upper) ? j.upper : kPi;
    c.q[i] = a + (b - a) * u(*rng);
  }
  return c;
}

// Test variants of the controller with small budgets (registered once).
void RegisterTestControllers() {
  static const bool done = [] {
    auto add = [](const std::string& id, double budget, int attempts, double simplify) {
      RegisterController(
          id, [=](const RobotModel& r, const ControllerSettings& s, const PerceptionSettings&) {
            RrtOptions o;
            o.planner.time_budget = budget;
            o.planner.attempts = attempts;
            o.planner.simplify_time = simplify;
            return std::make_unique<RrtController>(r, s.dt, o);
          });
    };
    add("rrt-test", 20.0, 1, 1.0);
    add("rrt-tiny", 0.3, 1, 0.0);
    add("rrt-capped", 8.0, 1, 0.5);  // the multifaceted regression's cap (CI time)
    return true;
  }();
  (void)done;
}

// Runs an episode and reads the controller's tracking error after the last step.
EpisodeResult RunWith(const Scenario& sc, const std::string& id, double* tracking_error) {
  RegisterTestControllers();
  EpisodeOptions eo;
  eo.controller = id;
  eo.on_step = [tracking_error](int, const Controller& c, const ControlCommand&) {
    const auto* rrt = dynamic_cast<const RrtController*>(&c);
    if (rrt != nullptr && tracking_error != nullptr) *tracking_error = rrt->max_tracking_error();
  };
  return RunEpisode(sc, eo);
}

TEST(RrtIk, ToolJacobianMatchesCentralDifferences) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  const RobotModel robot = Robot(sc);
  std::mt19937 rng(3);
  const int n = robot.num_stages();
  // The tool pose as a function of the coordinates (x, y, yaw, q), in PoseSpace coordinates.
  const auto tool_pose = [&](const ChainConfiguration& c0, const Eigen::VectorXd& coordinates,
                             Eigen::VectorXd* pose) {
    ChainConfiguration s = c0;
    s.x = coordinates[0];
    s.y = coordinates[1];
    s.yaw = coordinates[2];
    s.q = coordinates.tail(n - 3);
    Eigen::Isometry3d tool;
    std::vector<Eigen::Isometry3d> bodies;
    ForwardKinematics(robot, s, &bodies, &tool);
    pose->resize(7);
    *pose << tool.translation(), Eigen::Quaterniond(tool.linear()).coeffs();
  };
  for (int trial = 0; trial < 50; ++trial) {
    const ChainConfiguration c = RandomConfig(robot, {-2, -2}, {2, 2}, &rng);
    Eigen::MatrixXd J = ToolJacobian(robot, c);
    Eigen::VectorXd coordinates(n), pose;
    coordinates << c.x, c.y, c.yaw, c.q;
    tool_pose(c, coordinates, &pose);
    // PoseSpace's rotation tangent is in tool axes; ToolJacobian's angular rows are world.
    const Eigen::Matrix3d R = Eigen::Quaterniond(pose.tail<4>()).toRotationMatrix();
    J.bottomRows(3) = R.transpose() * J.bottomRows(3);
    const FiniteDifferences fd = NumDiff(
        EuclideanSpace(n), PoseSpaceInstance().get(), coordinates, 7,
        [&](const Eigen::VectorXd& x, Eigen::VectorXd* v) { tool_pose(c, x, v); }, 1e-6);
    EXPECT_TRUE(testing_util::Matches(CompareJacobian(J, fd, testing_util::Tolerance(1e-6))))
        << "trial " << trial;
  }
}

// The planner checks the ground truth's geometry (URDF pieces, the floor exactly, the allowed
// self pairs; formulation/urdf_collision.h) with its own loop: it must agree with the ground
// truth's conservative-advancement query at one instant, both ways, except within FCL's
// distance tolerance of the threshold.
TEST(RrtValidity, AgreesWithAnIndependentFclQueryOn10000States) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  const RobotModel robot = Robot(sc);
  // A small map: 25 random boxes (some yawed) in a 4 × 4 m patch, plus the bar and bookcase.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<WorldBox> boxes = sc.obstacles;
  for (int i = 0; i < 25; ++i) {
    WorldBox b;
    b.center = Eigen::Vector3d(4 * u(rng) - 2, 4 * u(rng) - 2, 1.6 * u(rng));
    b.half_extents = Eigen::Vector3d(0.05 + 0.1 * u(rng), 0.05 + 0.1 * u(rng), 0.05 + 0.1 * u(rng));
    b.yaw = kPi * u(rng);
    boxes.push_back(b);
  }
  const Eigen::Vector2d lo(-2.5, -2.5), hi(6.5, 2.5);
  RrtPlannerOptions po;
  RrtPlanner planner(robot, MapOf(boxes), lo, hi, Eigen::VectorXd::Zero(robot.num_joints()), po);
  const GroundTruth truth(robot);
  // The same query with the planner's margin as the contact distance: every pair (box, floor,
  // self) within min_clearance is a contact. Its allowed pairs must be the default ones.
  GroundTruthOptions strict_options;
  strict_options.contact_tolerance = po.min_clearance;
  const GroundTruth strict(robot, strict_options);
  ASSERT_EQ(strict.allowed_pairs(), truth.allowed_pairs());
  EXPECT_EQ(planner.clearance().allowed_pairs(), truth.allowed_pairs());
  int valid = 0, invalid = 0, unsafe = 0, disagreements = 0, floor_or_self = 0;
  for (int i = 0; i < 10000; ++i) {
    const ChainConfiguration c = RandomConfig(robot, lo, hi, &rng);
    const bool ours = planner.IsValid(c);
    const double clearance = planner.clearance().Clearance(c);
    EXPECT_EQ(ours, clearance >= po.min_clearance) << "Clear and Clearance, state " << i;
    (ours ? valid : invalid) += 1;
    // FCL's distances carry a small tolerance: a state at the threshold may go either way.
    if (std::abs(clearance - po.min_clearance) <= 1e-6) continue;
    const ClearanceReport gt = truth.Check(c, boxes, 0.0);
    if (ours && (gt.contact || gt.min_clearance < po.min_clearance)) ++unsafe;
    if (ours == strict.Check(c, boxes, 0.0).contact) ++disagreements;
    // Floor or self contacts alone (what a box-only check lets through), refused above.
    const bool no_box = std::none_of(gt.contacts.begin(), gt.contacts.end(),
                                     [](const Contact& k) { return k.kind == "obstacle"; });
    if (gt.contact && no_box) ++floor_or_self;
  }
  EXPECT_EQ(unsafe, 0);  // accepted by the planner ⇒ free by the ground truth
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(valid, 1000);  // both verdicts are exercised
  EXPECT_GT(invalid, 1000);
  EXPECT_GT(floor_or_self, 100);
  RecordProperty("valid", valid);
  RecordProperty("floor_or_self", floor_or_self);
}

TEST(RrtTiming, SegmentTimesKeepEveryVelocityWithinTheFraction) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  const RobotModel robot = Robot(sc);
  std::mt19937 rng(5);
  std::vector<ChainConfiguration> v;
  for (int k = 0; k < 30; ++k) v.push_back(RandomConfig(robot, {-1, -1}, {1, 1}, &rng));
  const TimedPath p = TimePath(robot, v, 0.9, std::vector<double>(30, 0.0));
  ASSERT_EQ(p.times.size(), v.size());
  for (std::size_t k = 1; k < v.size(); ++k) {
    const double dt = p.times[k] - p.times[k - 1];
    ASSERT_GT(dt, 0.0);
    double worst = std::hypot(v[k].x - v[k - 1].x, v[k].y - v[k - 1].y) / dt / 0.5;
    worst = std::max(worst, std::abs(v[k].yaw - v[k - 1].yaw) / dt / robot.base_limits.wz);
    for (int i = 0; i < robot.num_joints(); ++i) {
      worst = std::max(worst, std::abs(v[k].q[i] - v[k - 1].q[i]) / dt /
                                  robot.joints[static_cast<std::size_t>(i)].velocity);
    }
    EXPECT_NEAR(worst, 0.9, 1e-9) << "segment " << k;  // the binding coordinate at 0.9 v_max
  }
  // Interpolation: the midpoint of a segment is the mean of its ends.
  const ChainConfiguration mid = p.At(0.5 * (p.times[3] + p.times[4]));
  EXPECT_NEAR(mid.x, 0.5 * (v[3].x + v[4].x), 1e-12);
  EXPECT_LT((mid.q - 0.5 * (v[3].q + v[4].q)).norm(), 1e-12);
}

// The IK goals are checked on the ground truth's geometry (under the bar the bracelet link
// comes close to the base and the floor): every solution is free by the ground truth.
TEST(RrtIk, StageSolutionsReachThePoseAndAreCollisionFree) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  const RobotModel robot = Robot(sc);
  const MapClearance map(robot, MapOf(sc.obstacles));
  const GroundTruth truth(robot);
  ChainConfiguration near = ChainConfiguration::Neutral(robot);
  near.q = sc.task.start_joints;
  IkOptions ik;
  ASSERT_EQ(sc.task.targets.size(), 3u);
  for (const TaskTarget& target : sc.task.targets) {
    SCOPED_TRACE(target.name);
    const auto solutions =
        CollisionFreeIk(robot, target.tool_pose, map, near, {-2, -3}, {8, 3}, ik);
    EXPECT_EQ(static_cast<int>(solutions.size()), ik.solutions);
    for (const auto& s : solutions) {
      const Vector6d e = ToolPoseError(robot, s, target.tool_pose);
      EXPECT_LE(e.head<3>().norm(), 1e-4);
      EXPECT_LE(e.tail<3>().norm(), 1e-4);
      const ClearanceReport gt = truth.Check(s, sc.obstacles, 0.0);
      EXPECT_FALSE(gt.contact) << gt.kind << " " << gt.body << " / " << gt.obstacle;
      EXPECT_GE(gt.min_clearance, ik.min_clearance - 1e-6);
      for (int i = 0; i < robot.num_joints(); ++i) {
        EXPECT_GE(s.q[i], robot.joints[static_cast<std::size_t>(i)].lower);
        EXPECT_LE(s.q[i], robot.joints[static_cast<std::size_t>(i)].upper);
      }
    }
  }
}

TEST(RrtController, TracksAFreeSpaceStagePlanWithin1cm) {
  Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  sc.obstacles.clear();  // free space: the stages' IK goals and the straight plans between them
  sc.simulation.command_noise = 0.01;  // the feedback has something to correct
  double error = -1.0;
  const EpisodeResult r = RunWith(sc, "rrt-test", &error);
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_EQ(r.stages_reached, 3);
  EXPECT_GT(r.planning_ms, 0.0);
  ASSERT_GE(error, 0.0);
  EXPECT_LE(error, 0.01);
  EXPECT_EQ(r.velocity_clips, 0);
  RecordProperty("tracking_error", fmt::format("{:.3g}", error));
  RecordProperty("episode_time", std::to_string(r.time));
}

TEST(RrtController, AnUnplannableTaskIsLoggedAsPlanFailAndTheRobotStops) {
  Scenario sc = LoadScenario(kScenarios + "forest_d04.yaml");
  sc.obstacles.clear();
  sc.task.time_limit = 1.0;
  // Goal inside a box: no valid goal.
  WorldBox block;
  block.center = Eigen::Vector3d(sc.task.goal.x(), sc.task.goal.y(), 0.5);
  block.half_extents = Eigen::Vector3d(0.3, 0.3, 0.5);
  sc.obstacles.push_back(block);
  EpisodeResult r = RunWith(sc, "rrt-tiny", nullptr);
  EXPECT_EQ(r.termination.rfind("plan_fail: no valid goal", 0), 0u) << r.termination;
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.contact);
  EXPECT_EQ(r.stops, r.steps);
  ASSERT_FALSE(r.log.empty());
  EXPECT_EQ(r.log.back().config.x, sc.task.start_base.x());
  // Goal caged (valid, unreachable): the tiny budget runs out.
  sc.obstacles.clear();
  const Eigen::Vector2d g = sc.task.goal;
  for (int side = 0; side < 4; ++side) {
    WorldBox wall;
    const double a = side * kPi / 2;
    wall.center = Eigen::Vector3d(g.x() + 1.2 * std::cos(a), g.y() + 1.2 * std::sin(a), 1.5);
    wall.half_extents = Eigen::Vector3d(0.05, 1.3, 1.5);
    wall.yaw = a;
    sc.obstacles.push_back(wall);
  }
  r = RunWith(sc, "rrt-tiny", nullptr);
  EXPECT_EQ(r.termination.rfind("plan_fail: no path within", 0), 0u) << r.termination;
  EXPECT_FALSE(r.contact);
}

TEST(RrtRegression, ForestPair0Density07) {
  // The experiment's seed of (density 0.7, pair 0, rep 0).
  Scenario sc = LoadScenario(kScenarios + "forest_d07.yaml", 10001u);
  SetForestEpisode(&sc, 0.7, 0);
  double error = -1.0;
  const EpisodeResult r = RunWith(sc, "rrt-test", &error);
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_FALSE(r.contact) << r.contact_body << " / " << r.contact_obstacle;
  EXPECT_LE(error, 0.01);
  RecordProperty("tracking_error", fmt::format("{:.3g}", error));
  RecordProperty("min_clearance", std::to_string(r.min_clearance));
  RecordProperty("planning_ms", std::to_string(r.planning_ms));
  RecordProperty("path_length", std::to_string(r.path_length));
}

// The planner checks the ground truth's geometry (URDF pieces, floor, self pairs), so a plan
// that passes under the bar with the arm lowered touches neither the floor nor the base.
TEST(RrtRegression, MultifacetedSeed1) {
  // Planning into the shelf layers takes seconds (20 s on a loaded 2-core machine): the budget
  // is capped at 8 s per stage here, so a plan may honestly fail; a run is never a contact.
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml", 1u);
  double error = -1.0;
  const EpisodeResult r = RunWith(sc, "rrt-capped", &error);
  EXPECT_FALSE(r.contact) << r.contact_body << " / " << r.contact_obstacle;
  if (r.success) {
    EXPECT_EQ(r.stages_reached, 3);
    EXPECT_LE(error, 0.01);
  } else {
    EXPECT_EQ(r.termination.rfind("plan_fail: stage ", 0), 0u) << r.termination;
    EXPECT_EQ(r.stops, r.steps);
  }
  RecordProperty("outcome", r.termination);
  RecordProperty("tracking_error", fmt::format("{:.3g}", error));
  RecordProperty("min_clearance", std::to_string(r.min_clearance));
  RecordProperty("path_length", std::to_string(r.path_length));
  RecordProperty("planning_ms", std::to_string(r.planning_ms));
}

}  // namespace
}  // namespace spatialchain
