// Scenario files: the shipped ones load, defaults are the struct defaults, unknown keys and bad
// values are refused with the file and the field named, seeds and paths behave.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";

using testing_util::ErrorOf;

std::string ParseError(const std::string& yaml) {
  return ErrorOf([&] { ParseScenario(yaml, "case.yaml"); });
}

bool SameBoxes(const std::vector<WorldBox>& a, const std::vector<WorldBox>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].center != b[i].center || a[i].half_extents != b[i].half_extents) return false;
  }
  return true;
}

TEST(Scenario, ShippedFilesLoad) {
  const std::vector<std::string> files = {"forest_d04",   "forest_d07",  "forest_columns",
                                          "multifaceted", "dynamic",     "demo_forest",
                                          "crossing",     "forest_panda", "pocket"};
  int found = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    ++found;
    SCOPED_TRACE(entry.path().string());
    const Scenario sc = LoadScenario(entry.path().string());
    EXPECT_EQ(sc.name, entry.path().stem().string());
    EXPECT_EQ(sc.source, entry.path().string());
    EXPECT_TRUE(std::filesystem::is_regular_file(sc.robot_urdf)) << sc.robot_urdf;
    EXPECT_FALSE(sc.obstacles.empty());
    EXPECT_GE(sc.task.reference.size(), 2u);
    // Start joints fit the scenario's robot, or are left to its home posture (forest_panda).
    const RobotModel robot = LoadRobotModel(sc.robot_urdf);
    if (sc.task.start_joints.size() > 0) {
      EXPECT_EQ(sc.task.start_joints.size(), robot.num_joints());
    }
    EXPECT_TRUE(sc.task.start_joints.size() > 0 || robot.home.size() > 0);
  }
  EXPECT_EQ(found, static_cast<int>(files.size()));
  for (const std::string& f : files) {
    EXPECT_TRUE(std::filesystem::exists(kScenarios + f + ".yaml")) << f;
  }

  const Scenario d04 = LoadScenario(kScenarios + "forest_d04.yaml");
  const Scenario d07 = LoadScenario(kScenarios + "forest_d07.yaml");
  EXPECT_EQ(d04.obstacles.size(), 80u);
  EXPECT_EQ(d07.obstacles.size(), 140u);
  ASSERT_TRUE(d07.forest.has_value());
  EXPECT_FALSE(d07.forest->columns);
  EXPECT_EQ(d07.task.kind, Task::Kind::kBaseGoal);
  EXPECT_TRUE(d07.task.start_base.head<2>().isApprox(ForestStartGoalPairs()[0].first));
  EXPECT_TRUE(d07.task.goal.isApprox(ForestStartGoalPairs()[0].second));
  EXPECT_DOUBLE_EQ(d07.perception.radius, 3.0);
  EXPECT_DOUBLE_EQ(d07.task.goal_tolerance, 0.2);
  // Default base reference: the straight segment start → goal at z = 0.
  ASSERT_EQ(d07.task.reference.size(), 2u);
  EXPECT_TRUE(d07.task.reference[0].isApprox(Eigen::Vector3d(0.5, 5.0, 0.0)));
  EXPECT_TRUE(d07.task.reference[1].isApprox(Eigen::Vector3d(19.5, 5.0, 0.0)));

  const Scenario columns = LoadScenario(kScenarios + "forest_columns.yaml");
  ASSERT_TRUE(columns.forest.has_value());
  EXPECT_TRUE(columns.forest->columns);
  EXPECT_EQ(columns.obstacles.size(), 60u * 15u);

  const Scenario mf = LoadScenario(kScenarios + "multifaceted.yaml");
  EXPECT_EQ(mf.task.kind, Task::Kind::kToolTargets);
  ASSERT_EQ(mf.task.targets.size(), 3u);
  EXPECT_EQ(mf.task.targets[1].name, "top_layer");
  EXPECT_EQ(mf.obstacles.size(), 8u);
  EXPECT_EQ(mf.task.reference.size(), 4u);

  const Scenario dyn = LoadScenario(kScenarios + "dynamic.yaml");
  int moving = 0;
  for (const WorldBox& b : dyn.obstacles) {
    const double speed = b.velocity.norm();
    if (speed > 0) {
      ++moving;
      EXPECT_GE(speed, 0.2);
      EXPECT_LE(speed, 0.4);
      // Each mover crosses the base path y = 0 between start and goal in the first 30 s.
      const double t_cross = -b.center.y() / b.velocity.y();
      EXPECT_GT(t_cross, 0.0);
      EXPECT_LT(t_cross, 30.0);
      EXPECT_NEAR(b.CenterAt(t_cross).y(), 0.0, 1e-12);
      EXPECT_GT(b.center.x(), dyn.task.start_base.x());
      EXPECT_LT(b.center.x(), dyn.task.goal.x());
    }
  }
  EXPECT_GE(moving, 3);

  const Scenario demo = LoadScenario(kScenarios + "demo_forest.yaml");
  EXPECT_LE(demo.task.time_limit, 20.0);
  EXPECT_LE(demo.obstacles.size(), 10u);
  for (const WorldBox& b : demo.obstacles) {
    EXPECT_GE(b.center.x(), 0.0);
    EXPECT_LE(b.center.x(), 6.0);
    EXPECT_GE(b.center.y(), 0.0);
    EXPECT_LE(b.center.y(), 4.0);
  }
}

TEST(Scenario, DefaultsAreTheStructDefaults) {
  const Scenario sc = ParseScenario("task: {goal: [3, 1]}\n", "dir/minimal.yaml");
  EXPECT_EQ(sc.name, "minimal");
  EXPECT_EQ(sc.robot_urdf, DefaultRobotPath());
  EXPECT_TRUE(sc.robot_sidecar.empty());
  EXPECT_TRUE(sc.obstacles.empty());
  EXPECT_FALSE(sc.forest.has_value());
  EXPECT_FALSE(sc.multifaceted.has_value());
  const ControllerSettings c;
  EXPECT_EQ(sc.controller.dt, c.dt);
  EXPECT_EQ(sc.controller.backend, c.backend);
  EXPECT_EQ(sc.controller.collision_form, c.collision_form);
  EXPECT_EQ(AlphaMethodName(sc.controller.alpha), AlphaMethodName(c.alpha));
  EXPECT_EQ(sc.controller.region_method, c.region_method);
  EXPECT_EQ(sc.controller.region_margin, c.region_margin);
  EXPECT_EQ(sc.controller.max_iterations, c.max_iterations);
  EXPECT_EQ(sc.controller.base_weight, c.base_weight);
  EXPECT_EQ(sc.controller.control_weight, c.control_weight);
  EXPECT_EQ(sc.controller.tool_guide, c.tool_guide);
  EXPECT_EQ(sc.controller.region_band_policy, c.region_band_policy);
  EXPECT_EQ(sc.controller.tool_guide_resolution, c.tool_guide_resolution);
  EXPECT_EQ(sc.controller.tool_guide_inflation, c.tool_guide_inflation);
  EXPECT_EQ(sc.controller.tool_guide_margin, c.tool_guide_margin);
  const PerceptionSettings p;
  EXPECT_EQ(sc.perception.radius, p.radius);
  EXPECT_EQ(sc.perception.resolution, p.resolution);
  const SimulationSettings s;
  EXPECT_EQ(sc.simulation.substeps, s.substeps);
  EXPECT_EQ(sc.simulation.seed, s.seed);
  EXPECT_EQ(sc.simulation.command_noise, s.command_noise);
  const Task t;
  EXPECT_EQ(sc.task.kind, Task::Kind::kBaseGoal);
  EXPECT_EQ(sc.task.time_limit, t.time_limit);
  EXPECT_EQ(sc.task.lookahead, t.lookahead);
  EXPECT_EQ(sc.task.start_joints.size(), 0);
  ASSERT_EQ(sc.task.reference.size(), 2u);
  EXPECT_TRUE(sc.task.reference[1].isApprox(Eigen::Vector3d(3, 1, 0)));
}

TEST(Scenario, EveryFieldIsRead) {
  const Scenario sc = ParseScenario(R"(
name: custom
world:
  obstacles:
    - {center: [1, 2, 0.5], size: [0.2, 0.4, 1.0], yaw: 0.3, velocity: [0.1, 0, 0], label: crate}
    - {center: [4, 0, 1], half_extents: [0.1, 0.1, 0.1]}
task:
  kind: base_goal
  start: {base: [0.5, 0.25, 0.1], joints: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]}
  goal: [5, 1]
  goal_tolerance: 0.3
  reference: [[0.5, 0.25], [2, 2, 0], [5, 1]]
  lookahead: 0.8
  time_limit: 30
perception: {radius: 2.5, resolution: 0.04}
controller:
  dt: 0.1
  backend: ipopt-ss
  collision_form: faces
  alpha_method: sos-csdp
  alpha_margin: 0.01
  region_method: box
  region_margin: 0.03
  max_iterations: 40
  base_weight: 10
  tool_position_weight: 20
  tool_orientation_weight: 3
  control_weight: 0.01
  posture_weight: 0.5
  region_band_policy: hold_at_link
  tool_guide: false
  tool_guide_resolution: 0.04
  tool_guide_inflation: 0.12
  tool_guide_margin: 0.7
simulation: {substeps: 8, command_noise: 0.02, delay_steps: 2, seed: 9}
)",
                                    "every.yaml");
  EXPECT_EQ(sc.name, "custom");
  ASSERT_EQ(sc.obstacles.size(), 2u);
  EXPECT_TRUE(sc.obstacles[0].half_extents.isApprox(Eigen::Vector3d(0.1, 0.2, 0.5)));
  EXPECT_DOUBLE_EQ(sc.obstacles[0].yaw, 0.3);
  EXPECT_TRUE(sc.obstacles[0].CenterAt(2.0).isApprox(Eigen::Vector3d(1.2, 2, 0.5)));
  EXPECT_EQ(sc.obstacles[0].label, "crate");
  EXPECT_EQ(sc.obstacles[1].label, "box");
  EXPECT_TRUE(sc.task.start_base.isApprox(Eigen::Vector3d(0.5, 0.25, 0.1)));
  EXPECT_DOUBLE_EQ(sc.task.start_joints[5], 0.6);
  EXPECT_DOUBLE_EQ(sc.task.goal_tolerance, 0.3);
  ASSERT_EQ(sc.task.reference.size(), 3u);
  EXPECT_TRUE(sc.task.reference[1].isApprox(Eigen::Vector3d(2, 2, 0)));
  EXPECT_DOUBLE_EQ(sc.task.lookahead, 0.8);
  EXPECT_DOUBLE_EQ(sc.task.time_limit, 30);
  EXPECT_DOUBLE_EQ(sc.perception.radius, 2.5);
  EXPECT_DOUBLE_EQ(sc.perception.resolution, 0.04);
  EXPECT_DOUBLE_EQ(sc.controller.dt, 0.1);
  EXPECT_EQ(sc.controller.backend, "ipopt-ss");
  EXPECT_EQ(sc.controller.collision_form, CollisionForm::kFaces);
  EXPECT_EQ(AlphaMethodName(sc.controller.alpha), "sos-csdp");
  EXPECT_DOUBLE_EQ(sc.controller.alpha_margin, 0.01);
  EXPECT_EQ(sc.controller.region_method, RegionMethod::kBox);
  EXPECT_DOUBLE_EQ(sc.controller.region_margin, 0.03);
  EXPECT_EQ(sc.controller.max_iterations, 40);
  EXPECT_DOUBLE_EQ(sc.controller.base_weight, 10);
  EXPECT_DOUBLE_EQ(sc.controller.tool_position_weight, 20);
  EXPECT_DOUBLE_EQ(sc.controller.tool_orientation_weight, 3);
  EXPECT_DOUBLE_EQ(sc.controller.control_weight, 0.01);
  EXPECT_DOUBLE_EQ(sc.controller.posture_weight, 0.5);
  EXPECT_FALSE(sc.controller.tool_guide);
  EXPECT_EQ(sc.controller.region_band_policy, BandPolicy::kHoldAtLink);
  EXPECT_DOUBLE_EQ(sc.controller.tool_guide_resolution, 0.04);
  EXPECT_DOUBLE_EQ(sc.controller.tool_guide_inflation, 0.12);
  EXPECT_DOUBLE_EQ(sc.controller.tool_guide_margin, 0.7);
  EXPECT_EQ(sc.simulation.substeps, 8);
  EXPECT_DOUBLE_EQ(sc.simulation.command_noise, 0.02);
  EXPECT_EQ(sc.simulation.delay_steps, 2);
  EXPECT_EQ(sc.simulation.seed, 9u);
}

TEST(Scenario, ToolTargetsOrientationsAndDefaultReference) {
  const Scenario sc = ParseScenario(R"(
task:
  start: {base: [1, 0, 0.5], joints: [0, 0.5, -1, 0, 0.5, 0]}
  targets:
    - {name: a, position: [1.5, 0, 1], rpy: [0.3, -0.2, 1.1], position_tolerance: 0.02}
    - {position: [2, 0.5, 0.8], quaternion: [0, 0.7071068, 0, 0.7071068]}
    - {position: [2, 0.5, 0.5], orientation_tolerance: 0.3}
)",
                                    "targets.yaml");
  EXPECT_EQ(sc.task.kind, Task::Kind::kToolTargets);  // inferred from the targets
  ASSERT_EQ(sc.task.targets.size(), 3u);
  EXPECT_EQ(sc.task.targets[0].name, "a");
  EXPECT_EQ(sc.task.targets[1].name, "target_1");
  EXPECT_DOUBLE_EQ(sc.task.targets[0].position_tolerance, 0.02);
  EXPECT_DOUBLE_EQ(sc.task.targets[0].orientation_tolerance, 0.1);
  EXPECT_DOUBLE_EQ(sc.task.targets[2].orientation_tolerance, 0.3);
  // rpy: R = Rz(yaw) Ry(pitch) Rx(roll) (URDF), checked on basis vectors.
  const Eigen::Matrix3d R = sc.task.targets[0].tool_pose.linear();
  const double r = 0.3, p = -0.2, y = 1.1;
  const Eigen::Matrix3d Rx =
      (Eigen::Matrix3d() << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r))
          .finished();
  const Eigen::Matrix3d Ry =
      (Eigen::Matrix3d() << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p))
          .finished();
  const Eigen::Matrix3d Rz =
      (Eigen::Matrix3d() << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1)
          .finished();
  EXPECT_TRUE(R.isApprox(Rz * Ry * Rx, 1e-12));
  // Quaternion [x, y, z, w]: 90° about y maps z to +x.
  EXPECT_TRUE((sc.task.targets[1].tool_pose.linear() * Eigen::Vector3d::UnitZ())
                  .isApprox(Eigen::Vector3d::UnitX(), 1e-6));
  EXPECT_TRUE(sc.task.targets[2].tool_pose.linear().isIdentity());
  EXPECT_TRUE(sc.task.targets[1].tool_pose.translation().isApprox(Eigen::Vector3d(2, 0.5, 0.8)));
  // Default reference: the start tool position (forward kinematics), then every target.
  ASSERT_EQ(sc.task.reference.size(), 4u);
  const RobotModel robot = LoadRobotModel(sc.robot_urdf);
  ChainConfiguration c;
  c.x = 1;
  c.yaw = 0.5;
  c.q = sc.task.start_joints;
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &poses, &tool);
  EXPECT_TRUE(sc.task.reference[0].isApprox(tool.translation(), 1e-12));
  EXPECT_TRUE(sc.task.reference[3].isApprox(Eigen::Vector3d(2, 0.5, 0.5)));
}

struct ErrorCase {
  std::string yaml;
  std::vector<std::string> expected;  // substrings of the message (besides the file name)
};

TEST(Scenario, UnknownKeysAreRefusedAtEveryLevel) {
  const std::vector<ErrorCase> cases = {
      {"nmae: x\ntask: {goal: [1, 0]}\n", {"nmae: unknown key 'nmae'", "allowed: name, robot"}},
      {"robot: {urdf_path: a.urdf}\n", {"robot.urdf_path: unknown key 'urdf_path'", "urdf"}},
      {"world: {obstacle: []}\n", {"world.obstacle: unknown key", "obstacles, forest"}},
      {"world: {obstacles: [{center: [0, 0, 0], size: [1, 1, 1], colour: red}]}\n",
       {"world.obstacles[0].colour: unknown key 'colour'", "half_extents"}},
      {"world: {forest: {densty: 0.4}}\ntask: {goal: [1, 0]}\n",
       {"world.forest.densty: unknown key 'densty'", "density"}},
      {"world: {multifaceted: {shelf_x: 3}}\n",
       {"world.multifaceted.shelf_x: unknown key", "bookcase_x"}},
      {"task: {goal: [1, 0], deadline: 3}\n", {"task.deadline: unknown key", "time_limit"}},
      {"task: {goal: [1, 0], start: {pose: [0, 0, 0]}}\n",
       {"task.start.pose: unknown key 'pose'", "allowed: base, joints"}},
      {"task: {targets: [{position: [1, 0, 1], tolerance: 0.1}]}\n",
       {"task.targets[0].tolerance: unknown key", "position_tolerance"}},
      {"task: {goal: [1, 0]}\nperception: {range: 3}\n", {"perception.range: unknown key"}},
      {"task: {goal: [1, 0]}\ncontroller: {solver: ipopt}\n",
       {"controller.solver: unknown key 'solver'", "backend"}},
      {"task: {goal: [1, 0]}\nsimulation: {noise: 0.1}\n",
       {"simulation.noise: unknown key", "command_noise"}},
  };
  for (const ErrorCase& c : cases) {
    const std::string e = ParseError(c.yaml);
    SCOPED_TRACE(c.yaml);
    ASSERT_FALSE(e.empty()) << "accepted";
    EXPECT_EQ(e.rfind("case.yaml: ", 0), 0u) << e;
    for (const std::string& s : c.expected) EXPECT_NE(e.find(s), std::string::npos) << e;
  }
}

TEST(Scenario, BadValuesNameTheField) {
  const std::string goal = "task: {goal: [1, 0]}\n";
  const std::vector<ErrorCase> cases = {
      {goal + "controller: {dt: 0}\n", {"controller.dt", "> 0", "got 0"}},
      {goal + "controller: {dt: -0.05}\n", {"controller.dt", "> 0"}},
      {goal + "controller: {dt: fast}\n", {"controller.dt", "expected a number", "'fast'"}},
      {goal + "controller: {dt: .nan}\n", {"controller.dt", "finite"}},
      {goal + "controller: {dt: [0.05]}\n", {"controller.dt", "expected a number", "a list"}},
      {goal + "controller: {backend: gurobi}\n",
       {"controller.backend", "alddp, ipopt, ipopt-ss, ceres, nlopt", "'gurobi'"}},
      {goal + "controller: {collision_form: spheres}\n",
       {"controller.collision_form", "alpha, faces"}},
      {goal + "controller: {alpha_method: sos}\n", {"controller.alpha_method", "sos-csdp"}},
      {goal + "controller: {region_method: iris}\n", {"controller.region_method", "ellipsoid"}},
      {goal + "controller: {max_iterations: 0}\n", {"controller.max_iterations", "integer"}},
      {goal + "controller: {max_iterations: 2.5}\n", {"controller.max_iterations", "integer"}},
      {goal + "controller: {control_weight: -1}\n", {"controller.control_weight", ">= 0"}},
      {goal + "controller: {region_margin: -0.01}\n", {"controller.region_margin", ">= 0"}},
      {goal + "controller: {tool_guide: maybe}\n", {"controller.tool_guide"}},
      {goal + "controller: {region_band_policy: clamp}\n",
       {"controller.region_band_policy", "keep_shift, hold_at_link"}},
      {goal + "controller: {tool_guide_resolution: 0}\n",
       {"controller.tool_guide_resolution", "> 0"}},
      {goal + "controller: {tool_guide_inflation: -0.1}\n",
       {"controller.tool_guide_inflation", ">= 0"}},
      {goal + "controller: {tool_guide_margin: .nan}\n", {"controller.tool_guide_margin"}},
      {goal + "simulation: {substeps: 4}\n", {"simulation.substeps", "[5,"}},
      {goal + "simulation: {seed: -1}\n", {"simulation.seed", "integer"}},
      {goal + "simulation: {delay_steps: -2}\n", {"simulation.delay_steps"}},
      {goal + "simulation: {command_noise: -0.1}\n", {"simulation.command_noise", ">= 0"}},
      {goal + "perception: {radius: 0}\n", {"perception.radius", "> 0"}},
      {goal + "perception: {resolution: -1}\n", {"perception.resolution"}},
      {goal + "world: {forest: {density: -0.5}}\n", {"world.forest.density", ">= 0"}},
      {goal + "world: {forest: {mode: stacked}}\n", {"world.forest.mode", "floating, columns"}},
      {goal + "world: {forest: {z_range: [2, 1]}}\n", {"world.forest.z_range"}},
      {goal + "world: {forest: {size: [20, 0]}}\n", {"world.forest.size"}},
      {goal + "world: {forest: {size: [20, 10, 3]}}\n", {"world.forest.size", "expected 2"}},
      {goal + "world: {forest: {seed: 1.5}}\n", {"world.forest.seed", "integer"}},
      {goal + "world: {forest: {keep_out: 50}}\n", {"world.forest", "keep_out"}},
      {"world: {multifaceted: {jitter: -0.1}}\n", {"world.multifaceted.jitter", ">= 0"}},
      {"world: {multifaceted: {bookcase_x: 3}}\n", {"world.multifaceted.bookcase_x"}},
      {"world: {multifaceted: {}, forest: {}}\n", {"world.multifaceted", "world.forest"}},
      {"world: {obstacles: {center: [0, 0, 0]}}\n", {"world.obstacles", "expected a list"}},
      {goal + "world: {obstacles: [{size: [1, 1, 1]}]}\n",
       {"world.obstacles[0].center", "required"}},
      {goal + "world: {obstacles: [{center: [0, 0, 0]}]}\n",
       {"world.obstacles[0].half_extents", "required"}},
      {goal + "world: {obstacles: [{center: [0, 0], size: [1, 1, 1]}]}\n",
       {"world.obstacles[0].center", "expected 3 numbers, got 2"}},
      {goal + "world: {obstacles: [{center: [0, 0, 0], size: [1, -1, 1]}]}\n",
       {"world.obstacles[0].size", "> 0"}},
      {goal +
           "world: {obstacles: [{center: [0, 0, 0], size: [1, 1, 1], half_extents: [1, 1, 1]}]}\n",
       {"world.obstacles[0].size", "not both"}},
      {goal + "world: {obstacles: [{center: [0, 0, x], size: [1, 1, 1]}]}\n",
       {"world.obstacles[0].center[2]", "'x'"}},
      {"task: {goal: [1, 0], goal_tolerance: -0.2}\n", {"task.goal_tolerance", "> 0"}},
      {"task: {goal: [1, 0, 0]}\n", {"task.goal", "expected 2 numbers, got 3"}},
      {"task: {goal: [1, 0], time_limit: 0}\n", {"task.time_limit"}},
      {"task: {goal: [1, 0], lookahead: -1}\n", {"task.lookahead"}},
      {"task: {kind: base_goal}\n", {"task.goal", "required for kind base_goal"}},
      {"task: {kind: manipulation}\n", {"task.kind", "base_goal, tool_targets"}},
      {"task: {kind: tool_targets}\n", {"task.targets", "required"}},
      {"task: {goal: [1, 0], start: {joints: [0, 0, 0]}}\n",
       {"task.start.joints", "expected 6 numbers, got 3"}},
      {"task: {goal: [1, 0], start: {joints: [0, 0, 3.0, 0, 0, 0]}}\n",
       {"task.start.joints[2]", "joint_3", "-2.57"}},
      {"task: {goal: [1, 0], start: {base: [0, 0]}}\n", {"task.start.base", "expected 3"}},
      {"task: {goal: [1, 0], reference: [[0, 0]]}\n", {"task.reference", "at least 2"}},
      {"task: {goal: [1, 0], reference: [[0, 0], [1]]}\n", {"task.reference[1]", "[x, y]"}},
      {"task: {targets: [{position: [1, 0, 1], position_tolerance: 0}]}\n",
       {"task.targets[0].position_tolerance", "> 0"}},
      {"task: {targets: [{position: [1, 0, 1], orientation_tolerance: -0.1}]}\n",
       {"task.targets[0].orientation_tolerance", "> 0"}},
      {"task: {targets: [{position: [1, 0, 1], quaternion: [0, 0, 0, 2]}]}\n",
       {"task.targets[0].quaternion", "unit"}},
      {"task: {targets: [{position: [1, 0, 1], rpy: [0, 0, 0], quaternion: [0, 0, 0, 1]}]}\n",
       {"task.targets[0].quaternion", "not both"}},
      {"task: {targets: [{rpy: [0, 0, 0]}]}\n", {"task.targets[0].position", "required"}},
      {"task: {targets: []}\n", {"task.targets", "non-empty"}},
      {"task: {goal: [1, 0], targets: [{position: [1, 0, 1]}], kind: base_goal}\n",
       {"task.targets", "tool_targets"}},
      {"world: {multifaceted: {}}\ntask: {targets: [{position: [1, 0, 1]}]}\n",
       {"task.targets", "generated by world.multifaceted"}},
      {"world: {multifaceted: {}}\ntask: {reference: [[0, 0], [1, 1]]}\n",
       {"task.reference", "generated by world.multifaceted"}},
      {"world: {multifaceted: {}}\ntask: {kind: base_goal, goal: [1, 0]}\n",
       {"task.kind", "tool_targets"}},
      {"robot: {urdf: no_such_robot.urdf}\n", {"robot.urdf", "file not found", "no_such_robot"}},
      {"robot: {urdf: robots/gen3_mobile.urdf, tip: no_such_link}\n", {"robot", "no_such_link"}},
      {"name: ''\n", {"name", "non-empty string"}},
      {"task: {goal: [1, 0]}\ntask: {goal: [2, 0]}\n", {"task", "duplicate key"}},
      {"- a\n- b\n", {"mapping at the top level"}},
  };
  for (const ErrorCase& c : cases) {
    const std::string e = ParseError(c.yaml);
    SCOPED_TRACE(c.yaml);
    ASSERT_FALSE(e.empty()) << "accepted";
    EXPECT_EQ(e.rfind("case.yaml", 0), 0u) << e;
    for (const std::string& s : c.expected) EXPECT_NE(e.find(s), std::string::npos) << e;
  }
}

TEST(Scenario, ErrorsCarryTheLine) {
  const std::string e =
      ParseError("task:\n  goal: [1, 0]\ncontroller:\n  dt: 0.05\n  backend: x\n");
  EXPECT_NE(e.find("controller.backend"), std::string::npos) << e;
  EXPECT_NE(e.find("(line 5)"), std::string::npos) << e;
  const std::string syntax = ParseError("task: {goal: [1, 0]\n");
  EXPECT_NE(syntax.find("case.yaml"), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("YAML syntax error"), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("line"), std::string::npos) << syntax;
}

TEST(Scenario, LoadScenarioNamesMissingFiles) {
  const std::string e = ErrorOf([] { LoadScenario("/nonexistent/dir/x.yaml"); });
  EXPECT_NE(e.find("/nonexistent/dir/x.yaml"), std::string::npos) << e;
}

TEST(Scenario, RobotPathsResolveAgainstTheFileThenData) {
  // Relative to the scenario's folder.
  const std::string in_scenarios = kScenarios + "virtual.yaml";
  Scenario sc = ParseScenario("robot: {urdf: ../robots/gen3_mobile.urdf}\ntask: {goal: [1, 0]}\n",
                              in_scenarios);
  EXPECT_TRUE(std::filesystem::equivalent(
      sc.robot_urdf, std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf"));
  // Not there: data/.
  sc = ParseScenario(
      "robot: {urdf: robots/gen3_mobile.urdf, sidecar: robots/gen3_mobile.sidecar.yaml}\n"
      "task: {goal: [1, 0]}\n",
      "/nonexistent/x.yaml");
  EXPECT_TRUE(std::filesystem::equivalent(sc.robot_urdf, DataPath("robots/gen3_mobile.urdf")));
  EXPECT_TRUE(
      std::filesystem::equivalent(sc.robot_sidecar, DataPath("robots/gen3_mobile.sidecar.yaml")));
  // "none" passes through (the loader then skips the sidecar).
  sc = ParseScenario("robot: {sidecar: none, tip: tool_frame}\ntask: {goal: [1, 0]}\n", "x.yaml");
  EXPECT_EQ(sc.robot_sidecar, "none");
  EXPECT_EQ(sc.robot_tip, "tool_frame");
}

TEST(Scenario, SeedOverrideReplacesEverySeed) {
  const Scenario base = LoadScenario(kScenarios + "forest_d04.yaml");
  const Scenario seeded = LoadScenario(kScenarios + "forest_d04.yaml", 7u);
  ASSERT_TRUE(seeded.forest.has_value());
  EXPECT_EQ(seeded.forest->seed, 7u);
  EXPECT_EQ(seeded.simulation.seed, 7u);
  EXPECT_EQ(base.forest->seed, 1u);
  EXPECT_FALSE(SameBoxes(base.obstacles, seeded.obstacles));
  ForestGenerator g = *base.forest;
  g.seed = 7;
  EXPECT_TRUE(SameBoxes(seeded.obstacles, GenerateForest(g, {0.5, 5.0}, {19.5, 5.0})));
  EXPECT_TRUE(
      SameBoxes(seeded.obstacles, LoadScenario(kScenarios + "forest_d04.yaml", 7u).obstacles));

  const Scenario mf = LoadScenario(kScenarios + "multifaceted.yaml");
  const Scenario mf9 = LoadScenario(kScenarios + "multifaceted.yaml", 9u);
  EXPECT_EQ(mf9.multifaceted->seed, 9u);
  EXPECT_EQ(mf9.simulation.seed, 9u);
  EXPECT_FALSE(SameBoxes(mf.obstacles, mf9.obstacles));
  EXPECT_FALSE(mf.task.targets[1].tool_pose.translation().isApprox(
      mf9.task.targets[1].tool_pose.translation()));
}

TEST(Scenario, OverridesChangeKeysBeforeValidation) {
  const std::string file = kScenarios + "forest_d04.yaml";
  const Scenario base = LoadScenario(file);
  const Scenario changed =
      LoadScenario(file, {}, {{"controller.collision_form", "faces"},
                              {"controller.guide_distance", "0"},
                              {"world.forest.density", "0.2"},
                              {"simulation.delay_steps", "2"}});
  EXPECT_EQ(changed.controller.collision_form, CollisionForm::kFaces);
  EXPECT_EQ(changed.controller.guide_distance, 0.0);
  EXPECT_EQ(changed.forest->density, 0.2);
  EXPECT_EQ(changed.simulation.delay_steps, 2);
  EXPECT_LT(changed.obstacles.size(), base.obstacles.size());
  EXPECT_NE(base.controller.collision_form, CollisionForm::kFaces);
  // Later overrides win; a missing section is created.
  const Scenario twice = ParseScenario("task: {goal: [3, 0]}\n", "case.yaml", {},
                                       {{"controller.dt", "0.2"}, {"controller.dt", "0.05"}});
  EXPECT_EQ(twice.controller.dt, 0.05);
  const Scenario mf = LoadScenario(kScenarios + "multifaceted.yaml", {},
                                   {{"controller.region_method", "box"}});
  EXPECT_EQ(mf.controller.region_method, RegionMethod::kBox);
}

TEST(Scenario, BadOverridesNameTheKey) {
  const std::string file = kScenarios + "forest_d04.yaml";
  auto error = [&](const std::string& key, const std::string& value) {
    return ErrorOf([&] { LoadScenario(file, {}, {{key, value}}); });
  };
  std::string e = error("controller.colision_form", "faces");
  EXPECT_NE(e.find("colision_form"), std::string::npos) << e;
  EXPECT_NE(e.find("with overrides controller.colision_form=faces"), std::string::npos) << e;
  e = error("controller.collision_form", "sometimes");
  EXPECT_NE(e.find("controller.collision_form"), std::string::npos) << e;
  e = error("controller.dt", "[1, 2");
  EXPECT_NE(e.find("override controller.dt=[1, 2: YAML syntax error"), std::string::npos) << e;
  e = error("name.x", "1");
  EXPECT_NE(e.find("name is 'forest_d04'"), std::string::npos) << e;
  e = error("controller..dt", "1");
  EXPECT_NE(e.find("empty part"), std::string::npos) << e;
  e = error("world.forest.size.5", "3");
  EXPECT_NE(e.find("'5' is not an index of a list of 2"), std::string::npos) << e;
  EXPECT_EQ(LoadScenario(file, {}, {{"world.forest.size.1", "8"}}).forest->size.y(), 8.0);
  EXPECT_NE(ErrorOf([] { ParseScenarioOverride("controller.dt"); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseScenarioOverride("=3"); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_EQ(ParseScenarioOverride("a.b=c=d").value, "c=d");
}

TEST(Scenario, SetBaseStartGoalRegeneratesTheForest) {
  Scenario sc = ParseScenario(R"(
world:
  obstacles: [{center: [10, 5, 1.5], size: [0.5, 0.5, 3], label: pillar}]
  forest: {density: 0.4, seed: 3}
task: {start: {base: [0.5, 5, 0]}, goal: [19.5, 5]}
)",
                              "pairs.yaml");
  ASSERT_EQ(sc.obstacles.size(), 81u);
  const auto pairs = ForestStartGoalPairs();
  const auto& [start, goal] = pairs[1];
  const double yaw = std::atan2(goal.y() - start.y(), goal.x() - start.x());
  SetBaseStartGoal(&sc, Eigen::Vector3d(start.x(), start.y(), yaw), goal);
  ASSERT_EQ(sc.obstacles.size(), 81u);
  EXPECT_EQ(sc.obstacles[0].label, "pillar");  // explicit obstacles stay
  const std::vector<WorldBox> cubes(sc.obstacles.begin() + 1, sc.obstacles.end());
  EXPECT_TRUE(SameBoxes(cubes, GenerateForest(*sc.forest, start, goal)));
  for (const WorldBox& b : cubes) {
    EXPECT_GE((b.center.head<2>() - start).norm(), 1.0);
    EXPECT_GE((b.center.head<2>() - goal).norm(), 1.0);
  }
  EXPECT_DOUBLE_EQ(sc.task.start_base.z(), yaw);
  EXPECT_TRUE(sc.task.goal.isApprox(goal));
  ASSERT_EQ(sc.task.reference.size(), 2u);
  EXPECT_TRUE(sc.task.reference[0].isApprox(Eigen::Vector3d(start.x(), start.y(), 0)));
  // And back again: the original forest.
  SetBaseStartGoal(&sc, Eigen::Vector3d(0.5, 5, 0), Eigen::Vector2d(19.5, 5));
  ForestGenerator g;
  g.density = 0.4;
  g.seed = 3;
  const std::vector<WorldBox> back(sc.obstacles.begin() + 1, sc.obstacles.end());
  EXPECT_TRUE(SameBoxes(back, GenerateForest(g, {0.5, 5}, {19.5, 5})));

  Scenario mf = LoadScenario(kScenarios + "multifaceted.yaml");
  EXPECT_THROW(SetBaseStartGoal(&mf, Eigen::Vector3d::Zero(), Eigen::Vector2d(1, 0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
