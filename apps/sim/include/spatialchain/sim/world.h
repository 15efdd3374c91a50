// The true world of the simulator (SPEC §5): box obstacles, moving with constant velocity, and
// the generators of the paper's protocols. Only apps/sim and its users see it; controllers get
// sensor output only.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/control/task.h"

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
  // Tool position in the base frame at the robot's start posture: the under_bar stage asks for
  // it again with the base 0.8 m past the bar. The scenario loader sets it from the forward
  // kinematics of `task.start`; the default is gen3_mobile's folded posture of multifaceted.yaml.
  Eigen::Vector3d folded_tool = Eigen::Vector3d(0.8583256918, 0.00135, 0.2618311044);

  bool IsValid(std::string* why) const;
};

// People crossing the base's way (issue "moving obstacles"): the base drives `length` m along
// +x from the start; `people` boxes of `person_size` cross the x axis at random x in
// [2, length − 1] m, from random sides, at random speeds in [min_speed, max_speed] (below the
// base's), timed to meet the base ± `timing_jitter` s (the base at `nominal_speed`); `cubes`
// static floating cubes at arm height (z ∈ arm_z) within ±lateral of the way, none within
// 1 m of start or goal.
struct CrossingGenerator {
  int people = 3;
  double length = 12.0;
  Eigen::Vector3d person_size = Eigen::Vector3d(0.45, 0.45, 1.6);
  double min_speed = 0.15, max_speed = 0.4;
  double nominal_speed = 0.45;
  double timing_jitter = 2.0;
  int cubes = 4;
  double cube = 0.2;
  Eigen::Vector2d arm_z = Eigen::Vector2d(0.8, 1.4);
  double lateral = 1.0;
  unsigned seed = 1;
  bool IsValid(std::string* why) const;
};

// The generators (deterministic for a given seed).
std::vector<WorldBox> GenerateForest(const ForestGenerator& g, const Eigen::Vector2d& start,
                                     const Eigen::Vector2d& goal);
// The crossing people and cubes for a base starting at `start` (x, y; driving along +x).
std::vector<WorldBox> GenerateCrossing(const CrossingGenerator& g, const Eigen::Vector2d& start);
// Fills obstacles and the tool targets/reference of `task` for the multifaceted protocol.
std::vector<WorldBox> GenerateMultifaceted(const MultifacetedGenerator& g, Task* task);

// The forest protocol's three start–goal pairs on the 20 × 10 m map's edges (paper Table I).
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> ForestStartGoalPairs();

}  // namespace spatialchain
