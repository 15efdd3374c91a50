// Ours (SPEC §2–§5): each control period, the observed cloud → one free region per shaped
// link → the spatial-chain problem with the collision constraints of every link → backend →
// a command that is known to keep every link inside its region (else a scaled or no motion).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/ocp/problem.h"
#include "spatialchain/regions/region.h"

namespace spatialchain {

class SpatialChainController final : public Controller {
 public:
  static constexpr const char* kId = "spatial-chain";
  // Throws std::invalid_argument for bad settings (unknown backend, guide settings, …).
  SpatialChainController(const RobotModel& robot, const ControllerSettings& settings,
                         const PerceptionSettings& perception);
  ~SpatialChainController() override;
  std::string id() const override { return kId; }

  // Test hook: force every solve to fail (exercises the safe fallback).
  void set_force_failure(bool on) { force_failure_ = on; }

  // The spatial-chain problem of the last tick and the initial guess its solve started from
  // (null / empty when the tick stopped before building it). The problem is the controller's
  // live one, which the next tick updates in place (its collision rows padded to capacities);
  // SnapshotProblem() is a self-contained copy of it as a fresh build (rows for the regions'
  // faces only; null when the tick built none), e.g. to snap problems from a closed-loop run
  // for the backend comparison.
  const StagewiseProblem* last_problem() const;
  std::shared_ptr<const StagewiseProblem> SnapshotProblem() const;
  const Eigen::VectorXd& last_guess() const;
  // The free regions of the last tick and the robot body of each (for replays).
  const std::vector<Region>& last_regions() const;
  const std::vector<int>& last_region_bodies() const;

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override;
  ControlCommand DoStep(const Observation& observation) override;
  void DoStepInto(const Observation& observation, ControlCommand* cmd) override;
  void Solve(std::chrono::steady_clock::time_point tick_start);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool force_failure_ = false;
};

}  // namespace spatialchain
