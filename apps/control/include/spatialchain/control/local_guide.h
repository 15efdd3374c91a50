// Local guidance of the base carrot: a shortest path on a 2-D grid around the base through the
// perceived cloud, inflated by the robot's footprint (base) and arm width above it. It only
// shapes the reference the spatial-chain problem tracks; safety stays with the regions and the
// collision constraints. Without it a reactive controller stalls in front of any obstacle that
// sits right on the rough reference (a local minimum of the tracking cost).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

struct LocalGuideOptions {
  double resolution = 0.1;  // grid cell [m]
  double radius = 3.0;      // the grid spans the square base ± radius [m]
  // Inflation: a perceived point below low_top blocks the cells within low_half_width (the
  // base footprint), one between low_top and high_top those within high_half_width (the arm).
  double low_top = 0.5, low_half_width = 0.6, high_top = 1.6, high_half_width = 0.2;
  // Cells inside the inflation are not forbidden, only dearer: a move into a cell at depth
  // t ∈ (0, 1] of the inflation (1 at the point) costs 1 + blocked_cost·t² per metre. The base
  // may legitimately be closer to an obstacle than the inflation, and then still needs a way on.
  double blocked_cost = 50.0;
  // Hysteresis: the previous plan (kept in the workspace) is followed on while its cost from
  // the base is within this factor (+ switch_slack metres) of the new optimum; re-planning from
  // scratch every tick makes the carrot jump between routes of nearly equal length.
  double switch_factor = 1.15, switch_slack = 0.3;
  // Dwell time: for this many calls after a switch of route, switching again needs the wider
  // margin below. Without it a base on the ridge between two routes of nearly equal cost
  // (each dearer once the base moves along it, as it meets that route's inflation) turns back
  // and forth for good.
  int dwell_calls = 40;
  double dwell_factor = 1.5, dwell_slack = 1.0;
  bool IsValid(std::string* why) const;
};

struct LocalGuideResult {
  bool ok = false;  // a plan was found (else carrot = the goal direction)
  Eigen::Vector2d carrot = Eigen::Vector2d::Zero();  // `lookahead` along the plan
  double cost_to_go = 0.0;                           // of the plan from the base cell [m, weighted]
  bool start_blocked = false;                        // the base cell lies in the inflation
  bool kept_previous = false;  // the previous plan was followed on (hysteresis)
  bool switched = false;       // a previous plan existed and was dropped for the new one
};

// Reused buffers (no allocation per tick once sized).
struct LocalGuideWorkspace {
  std::vector<float> blocked;  // depth into the inflation per cell, 0 outside
  std::vector<double> cost;
  std::vector<std::pair<double, int>> heap;
  std::vector<Eigen::Vector2d> path, previous;  // plans (world frame), base → goal
  int calls_since_switch = 1 << 20;
  struct StencilCell {
    int dx, dy;
    float depth;
  };
  // Inflation stencils per radius in cells: the cells within it and their depth.
  std::vector<std::pair<double, std::vector<StencilCell>>> stencils;
};

// Plans from `base` to `goal` (clipped into the grid) and returns the carrot `lookahead` metres
// along the plan. Deterministic for a given input.
LocalGuideResult PlanLocalGuide(const Eigen::Ref<const PointCloud>& cloud,
                                const Eigen::Vector2d& base, const Eigen::Vector2d& goal,
                                double lookahead, const LocalGuideOptions& options,
                                LocalGuideWorkspace* workspace);

}  // namespace spatialchain
