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
  // Reference point further ahead that the local guide plans towards (base tasks; optional).
  std::optional<Eigen::Vector2d> base_guide_goal;
  // Reference point further ahead that the tool guide plans towards (tool tasks; optional).
  std::optional<Eigen::Vector3d> tool_guide_goal;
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
  Eigen::Vector2d carrot = Eigen::Vector2d::Zero();  // base carrot used (after the local guide)
  double detour_deg = 0.0;  // angle between the guided and the plain carrot, seen from the base
                            // (or from the tool, for the tool guide)
  Eigen::Vector3d tool_carrot = Eigen::Vector3d::Zero();  // tool carrot used (after the guide)
  int relaxed_links = 0;  // links already crossing their new region (rows relaxed, see Step)
  int clamped_planes = 0;  // region planes held back by a link (closer than the safety shift)
  double region_clearance = 0.0;  // min over links of the regions' guaranteed clearance [m]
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

  // The spatial-chain problem of the last tick and the initial guess its solve started from
  // (null / empty when the tick stopped before building it), e.g. to snap problems from a
  // closed-loop run for the backend comparison.
  const StagewiseProblem* last_problem() const;
  const Eigen::VectorXd& last_guess() const;

 private:
  struct Impl;
  const RobotModel& robot_;
  std::unique_ptr<Impl> impl_;
  bool force_failure_ = false;
};

}  // namespace spatialchain
