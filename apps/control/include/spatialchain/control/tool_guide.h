// Local guidance of the tool carrot: a shortest path on a 3-D grid between the tool and its
// goal through the perceived cloud, inflated by the gripper's clearance. The 3-D twin of
// local_guide.h. Without it the tool presses against any board that sits on the rough
// reference (the middle-layer move of the multifaceted task: the straight segment from the top
// layer crosses the 0.80 m board, and the tracking cost has its minimum on the board's top).
// It only shapes the reference; safety stays with the regions and the collision constraints.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

struct ToolGuideOptions {
  double resolution = 0.05;  // grid cell [m]
  // The grid spans the bounding box of tool and goal grown by this much on every side [m]
  // (the detour may leave the box of the two end points).
  double margin = 0.5;
  double floor = 0.0;  // cells below this height are not used [m]
  // A perceived point makes the cells within `inflation` dearer: entering a cell at depth
  // t ∈ (0, 1] (1 at the point) costs 1 + blocked_cost·t² per metre. Not forbidden: the tool
  // may legitimately be closer than the inflation (a target inside a narrow layer).
  double inflation = 0.1;
  double blocked_cost = 50.0;
  int max_cells = 400000;  // a larger box is coarsened to fit
  bool IsValid(std::string* why) const;
};

struct ToolGuideResult {
  bool ok = false;                                   // a plan was found (else carrot = the goal)
  Eigen::Vector3d carrot = Eigen::Vector3d::Zero();  // `lookahead` along the plan
  double cost_to_go = 0.0;                           // of the plan from the tool cell [m, weighted]
  double straight = 0.0;                             // |goal − tool| [m]
  bool start_blocked = false;                        // the tool cell lies in the inflation
  int cells = 0;                                     // grid size used
};

// Reused buffers (no allocation per tick once sized); the per-cell ones over the grid padded by
// one cell on every side.
struct ToolGuideWorkspace {
  std::vector<float> blocked;  // depth into the inflation per cell, 0 outside
  std::vector<double> cost;    // cost-to-go per cell (−∞ on the padding)
  std::vector<std::uint8_t> settled;
  std::vector<int> parent;                   // the cell each reached cell was reached from
  std::vector<std::pair<double, int>> heap;  // the search's open cells
  std::vector<int> grid_path;                // tool cell → goal cell (padded indices)
  std::vector<Eigen::Vector3d> path;         // tool → goal (world frame), strings pulled
};

// Plans from `tool` to `goal` and returns the carrot `lookahead` metres along the plan.
// Deterministic for a given input.
ToolGuideResult PlanToolGuide(const PointCloud& cloud, const Eigen::Vector3d& tool,
                              const Eigen::Vector3d& goal, double lookahead,
                              const ToolGuideOptions& options, ToolGuideWorkspace* workspace);

}  // namespace spatialchain
