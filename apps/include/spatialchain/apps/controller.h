// The reactive controller (SPEC §5): each control period, perceive → free regions → spatial-chain
// problem with collision constraints → backend → a command that is known to be safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/apps/scenario.h"
#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {

// What to track this tick.
struct TrackingTarget {
  std::optional<Eigen::Vector2d> base_xy;       // base carrot (forest)
  std::optional<Eigen::Isometry3d> tool_pose;   // end-effector carrot (multifaceted)
  Eigen::VectorXd posture;                      // joint posture to pull towards (may be empty)
};

struct ControlCommand {
  Eigen::VectorXd u;       // stacked controls to apply for dt (zeros when stopped)
  bool stopped = false;    // safe fallback taken
  double scale = 1.0;      // fraction of the solver's command applied
  std::string reason;      // why stopped / scaled
  SolveStatus status = SolveStatus::kNumericalFailure;
  int iterations = 0;
  double max_violation = 0.0;    // of the solved problem
  double cost = 0.0;
  // Timing of the control step [µs]: perception, regions, problem + α set-up, solve, total.
  double perception_us = 0.0, regions_us = 0.0, setup_us = 0.0, solve_us = 0.0, total_us = 0.0;
  int cloud_points = 0;
  int unusable_regions = 0;
};

class ReactiveController {
 public:
  // Throws std::invalid_argument for bad settings (unknown backend, collision form, …).
  ReactiveController(const RobotModel& robot, const ControllerSettings& controller,
                     const PerceptionSettings& perception);
  ~ReactiveController();

  // One control tick from the measured configuration and the true obstacles (sampled into the
  // perceived point cloud here, as a sensor would). Never throws for numerical trouble: the
  // fallback is a stop.
  ControlCommand Step(const ChainConfiguration& measured, const std::vector<WorldBox>& obstacles,
                      double time, const TrackingTarget& target);

  // Test hook: force every solve to fail (exercises the safe fallback).
  void set_force_failure(bool on) { force_failure_ = on; }
  const RobotModel& robot() const { return robot_; }

 private:
  struct Impl;
  const RobotModel& robot_;
  std::unique_ptr<Impl> impl_;
  bool force_failure_ = false;
};

}  // namespace spatialchain
