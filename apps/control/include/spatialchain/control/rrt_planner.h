// The RRT baseline's planner (BASELINES.md §1): OMPL RRTConnect in the whole-body space
// SE(2) × joints, validity by MapClearance (the ground truth's URDF collision geometry against
// the prior map, the floor and non-allowed self pairs), then path simplification.
// OMPL stays inside rrt_planner.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/map_clearance.h"
#include "spatialchain/control/prior_map.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct RrtPlannerOptions {
  double min_clearance = 0.01;    // validity: MapClearance ≥ this [m] (boxes, floor, self)
  double longest_segment = 0.01;  // longest valid segment, in state-space distance
  double range = 0.5;             // RRTConnect's maximum extension
  double time_budget = 60.0;      // s per attempt
  int attempts = 3;               // fresh RRTConnect runs before giving up ("3 restarts")
  double simplify_time = 5.0;     // PathSimplifier::simplify budget [s]
  double bounds_margin = 1.0;     // base xy bounds: map, start and goals' box + this [m]
  unsigned seed = 1;              // uniform sampler (OMPL's other RNGs are its own)
  bool IsValid(std::string* why) const;
};

struct PlanResult {
  bool success = false;
  std::string reason;  // failure: "start in collision", "no path within budget", ...
  // Vertices of the simplified path from the start to one of the goals. Yaw is unwrapped
  // (consecutive differences are the short way round, as OMPL interpolates SO(2)).
  std::vector<ChainConfiguration> path;
  int goal_index = -1;  // which goal was reached
  int attempts = 0;
  double plan_ms = 0.0, simplify_ms = 0.0;
};

class RrtPlanner {
 public:
  // The state space: base xy within `base_lower`–`base_upper`, yaw as SO(2), each joint within
  // its limits, continuous joints within `joint_centre` ± π. Throws std::invalid_argument for
  // bad options or sizes.
  RrtPlanner(const RobotModel& robot, const PriorMap& map, const Eigen::Vector2d& base_lower,
             const Eigen::Vector2d& base_upper, const Eigen::VectorXd& joint_centre,
             const RrtPlannerOptions& options);
  ~RrtPlanner();

  // The planner's validity test of a configuration (through the OMPL state: bounds, then
  // clearance), as the planner calls it.
  bool IsValid(const ChainConfiguration& config) const;
  const MapClearance& clearance() const;
  // Plans from `start` to any of `goals` (invalid goals are dropped; none left is a failure).
  PlanResult Plan(const ChainConfiguration& start, const std::vector<ChainConfiguration>& goals);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
