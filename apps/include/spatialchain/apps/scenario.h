// Closed-loop scenarios (SPEC §5): the world, the task, perception, controller and simulation
// settings of one episode, read from YAML (schema in README "Scenario files").
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace spatialchain {

// A box obstacle of the true world, moving with constant velocity (zero for static ones).
struct WorldBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.1);
  double yaw = 0.0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s, world frame
  std::string label;                                   // "cube", "bar", "board", ...
  Eigen::Vector3d CenterAt(double t) const { return center + t * velocity; }
};

struct ForestGenerator {
  double density = 0.7;  // cubes per m² of floor area
  Eigen::Vector2d size = Eigen::Vector2d(20.0, 10.0);  // x ∈ [0, size.x], y ∈ [0, size.y]
  double height = 3.0;
  double cube = 0.2;  // edge length
  Eigen::Vector2d z_range = Eigen::Vector2d(0.1, 2.9);  // cube centres (floating mode)
  bool columns = false;  // columns mode: stacks of cubes from the floor up to `height`
  double keep_out = 1.0;  // no cube centre within this distance (xy) of start or goal
  unsigned seed = 1;

  bool IsValid(std::string* why) const;
};

struct MultifacetedGenerator {
  // Placement jitter (uniform ±) applied per repetition to bar and bookcase.
  double jitter = 0.05;
  unsigned seed = 1;
  // Nominal layout: a floating bar across the way at x = bar_x, then the bookcase at
  // x = bookcase_x facing −x (SPEC §5 sizes).
  double bar_x = 2.5;
  double bar_bottom = 0.75;  // underside height of the bar
  double bookcase_x = 5.2;  // x of the bookcase's open front face (centred on y = 0)

  bool IsValid(std::string* why) const;
};

// Per-episode task. Base reference: straight segment start → goal (forest). End-effector
// reference: waypoints through the stage targets (multifaceted).
struct TaskTarget {
  std::string name;
  Eigen::Isometry3d tool_pose = Eigen::Isometry3d::Identity();
  double position_tolerance = 0.05;
  double orientation_tolerance = 0.1;
};

struct ScenarioTask {
  enum class Kind { kBaseGoal, kToolTargets } kind = Kind::kBaseGoal;
  // Start: base (x, y, yaw) and joints (empty: the robot's neutral configuration).
  Eigen::Vector3d start_base = Eigen::Vector3d::Zero();
  Eigen::VectorXd start_joints;
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // kBaseGoal
  double goal_tolerance = 0.2;
  std::vector<Eigen::Vector3d> reference;  // rough path (base xy+0 or tool xyz)
  std::vector<TaskTarget> targets;         // kToolTargets, in order
  double lookahead = 0.6;                  // carrot distance along the reference [m]
  double time_limit = 120.0;               // s
};

struct PerceptionSettings {
  double radius = 3.0;
  double resolution = 0.05;
};

struct ControllerSettings {
  double dt = 0.05;
  std::string backend = "alddp";
  std::string collision_form = "vertices";  // alpha | faces | vertices
  std::string alpha_method = "closed";   // closed | sos-csdp | sos-dsdp
  double alpha_margin = 0.0;
  // Faces form: smooth over-estimate of the link shapes' support functions [m] (removes the
  // kinks of boxes, capsules and cylinders that stall smooth solvers; see sos/support.h).
  double collision_smoothing = 0.0;
  std::string region_method = "ellipsoid";
  double region_margin = 0.02;  // m between true surfaces and regions
  // Regions keep the link's whole present shape inside (LinkSeed keep balls), not only its
  // skeleton segment: standing still then stays feasible whenever the link clears the cloud.
  bool keep_link_inside = true;
  // A link already within the planes' shift of a cloud point (regions/region_options.h
  // BandPolicy): keep_shift (the region keeps its clearance, the link is held where it is
  // across the plane) | hold_at_link (the plane is held at the link; ablation).
  std::string region_band_policy = "keep_shift";
  // Local guide of the base carrot (local_guide.h): grid path through the perceived cloud to
  // the reference point this far ahead [m] (0: off, the plain carrot on the reference).
  double guide_distance = 2.5;
  double guide_resolution = 0.1;     // grid cell [m]
  double guide_margin = 0.1;         // added to the base radius and the heights [m]
  double guide_arm_half_width = 0.2;  // inflation of points above the base [m]
  double guide_memory = 30.0;  // the guide remembers perceived obstacles this long [s]
  // Local guide of the tool carrot (tool_guide.h, tool tasks): 3-D grid path through the
  // perceived cloud to the reference point guide_distance ahead (within the present stage).
  bool tool_guide = true;
  double tool_guide_resolution = 0.05;  // grid cell [m]
  double tool_guide_inflation = 0.1;    // clearance the plan keeps from perceived points [m]
  double tool_guide_margin = 0.5;       // grid box beyond tool and goal [m]
  int max_iterations = 100;
  // Weights: carrot tracking of the base (xy) or of the tool (pose), control effort.
  double base_weight = 50.0;
  double tool_position_weight = 200.0;
  double tool_orientation_weight = 10.0;
  double control_weight = 1e-3;
  double posture_weight = 0.0;  // pull of the joints towards the start posture
};

struct SimulationSettings {
  int substeps = 5;          // ground-truth checks per control period (≥ 5)
  double command_noise = 0.0;  // std of additive Gaussian noise on each command [unit/s]
  int delay_steps = 0;       // commands applied this many periods late
  unsigned seed = 1;
};

struct Scenario {
  std::string name;
  std::string source;  // file it came from
  std::string robot_urdf;  // resolved path
  std::string robot_sidecar;
  std::string robot_tip;
  std::vector<WorldBox> obstacles;  // explicit + generated
  std::optional<ForestGenerator> forest;
  std::optional<MultifacetedGenerator> multifaceted;
  ScenarioTask task;
  PerceptionSettings perception;
  ControllerSettings controller;
  SimulationSettings simulation;
};

// Reads and validates a scenario (unknown keys and bad values → std::invalid_argument naming the
// file and the field). Relative robot paths resolve against the scenario file's folder, then
// against data/. Generators run here with their seeds: `seed_override` (when set) replaces every
// generator and simulation seed, so that repetitions differ only by seed.
Scenario LoadScenario(const std::string& path, std::optional<unsigned> seed_override = {});
Scenario ParseScenario(const std::string& yaml, const std::string& source,
                       std::optional<unsigned> seed_override = {});

// Moves a base_goal scenario to another start–goal pair (e.g. one of ForestStartGoalPairs()):
// sets start base and goal, resets the reference to the straight segment start → goal and
// regenerates the forest (same seed) for the new keep-out discs; explicit obstacles stay.
// Throws std::invalid_argument for a tool_targets scenario.
void SetBaseStartGoal(Scenario* scenario, const Eigen::Vector3d& start_base,
                      const Eigen::Vector2d& goal);

// The generators (deterministic for a given seed).
std::vector<WorldBox> GenerateForest(const ForestGenerator& g, const Eigen::Vector2d& start,
                                     const Eigen::Vector2d& goal);
// Fills obstacles and the tool targets/reference of `task` for the multifaceted protocol.
std::vector<WorldBox> GenerateMultifaceted(const MultifacetedGenerator& g, ScenarioTask* task);

// The forest protocol's three start–goal pairs on the 20 × 10 m map's edges (paper Table I).
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ForestStartGoalPairs();

// One episode of the forest protocol from a forest scenario: the density (when > 0) replaces the
// generator's, the start–goal pair `pair` of ForestStartGoalPairs() replaces the task's (base
// facing the goal; −1 keeps the task's), explicit obstacles stay. Throws std::invalid_argument when the scenario has
// no forest generator or `pair` is out of range.
void SetForestEpisode(Scenario* scenario, double density, int pair);

}  // namespace spatialchain
