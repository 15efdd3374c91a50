// Closed-loop scenarios (SPEC §5): the world, the task, perception, controller and simulation
// settings of one episode, read from YAML (schema in README "Scenario files").
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/control/settings.h"
#include "spatialchain/control/task.h"
#include "spatialchain/sim/sensor_settings.h"
#include "spatialchain/sim/world.h"

namespace spatialchain {

struct SimulationSettings {
  int substeps = 5;  // min. ground-truth samples per period of pairs that could touch (≥ 5)
  double command_noise = 0.0;  // std of additive Gaussian noise on each command [unit/s]
  int delay_steps = 0;         // commands applied this many periods late
  unsigned seed = 1;
};

struct Scenario {
  std::string name;
  std::string source;      // file it came from
  std::string robot_urdf;  // resolved path
  std::string robot_sidecar;
  std::string robot_tip;
  std::vector<WorldBox> obstacles;  // explicit + generated
  std::optional<ForestGenerator> forest;
  std::optional<MultifacetedGenerator> multifaceted;
  std::optional<CrossingGenerator> crossing;
  Task task;
  // `task.start.posture`: the robot's named sidecar posture the task starts in (empty: the
  // explicit `task.start.joints`, else home). Kept by name so that another robot
  // (SetScenarioRobot) starts in its own posture of that name.
  std::string start_posture;
  PerceptionSettings perception;  // what the controller assumes (radius, resolution)
  SensorSettings sensor;          // what the simulator's sensor does
  ControllerSettings controller;
  SimulationSettings simulation;
};

// One change to a scenario file before it is read: `key` is a dotted path into the YAML tree
// ("controller.collision_form", "world.forest.density", "task.targets.0.position"; numbers index
// lists), `value` YAML text ("alpha", "0.7", "[1, 2, 0.5]", "{enabled: false}"). Missing maps on
// the path are created; the result is validated like the file itself.
struct ScenarioOverride {
  std::string key;
  std::string value;
};
using ScenarioOverrides = std::vector<ScenarioOverride>;

// "KEY=VALUE" → override (the command line's --set). Throws std::invalid_argument without '='
// or with an empty key.
ScenarioOverride ParseScenarioOverride(const std::string& text);

// Reads and validates a scenario (unknown keys and bad values → std::invalid_argument naming the
// file and the field). Relative robot paths resolve against the scenario file's folder, then
// against data/. Generators run here with their seeds: `seed_override` (when set) replaces every
// generator and simulation seed, so that repetitions differ only by seed. `overrides` apply in
// order before validation; an error caused by one names it.
Scenario LoadScenario(const std::string& path, std::optional<unsigned> seed_override = {},
                      const ScenarioOverrides& overrides = {});
Scenario ParseScenario(const std::string& yaml, const std::string& source,
                       std::optional<unsigned> seed_override = {},
                       const ScenarioOverrides& overrides = {});

// Moves a base_goal scenario to another start–goal pair (e.g. one of ForestStartGoalPairs()):
// sets start base and goal, resets the reference to the straight segment start → goal and
// regenerates the forest (same seed) for the new keep-out discs; explicit obstacles stay.
// Throws std::invalid_argument for a tool_targets scenario.
void SetBaseStartGoal(Scenario* scenario, const Eigen::Vector3d& start_base,
                      const Eigen::Vector2d& goal);

// One episode of the forest protocol from a forest scenario: the density (when > 0) replaces the
// generator's, the start–goal pair `pair` of ForestStartGoalPairs() replaces the task's (base
// facing the goal; −1 keeps the task's), explicit obstacles stay. Throws std::invalid_argument when
// the scenario has no forest generator or `pair` is out of range.
void SetForestEpisode(Scenario* scenario, double density, int pair);

// Puts another robot into a scenario: `urdf` (a path), `sidecar` ("" = beside the URDF,
// "none", or a path) and `tip` ("" = the default). The robot is loaded once here, so a bad file
// throws std::invalid_argument naming it. The scenario's start joints belonged to its own robot:
// the new one starts in its posture of the scenario's `start_posture` name (error when its
// sidecar has none), else in its home posture (ChainConfiguration::Neutral, the sidecar's
// `home`). The world and the task (start base, goal, targets, reference) stay, except that a
// multifaceted task's under_bar target and reference are regenerated for the new robot's start
// posture (MultifacetedGenerator::folded_tool).
void SetScenarioRobot(Scenario* scenario, const std::string& urdf, const std::string& sidecar = "",
                      const std::string& tip = "");

// Regenerates the crossing people and cubes after a change of scenario->crossing (they are the
// tail of the obstacles). Throws std::invalid_argument without a crossing generator.
void RegenerateCrossing(Scenario* scenario);

}  // namespace spatialchain
