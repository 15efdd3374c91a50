// The SLQ-MPC baseline (Pankert & Hutter 2020, perceptive MPC on OCS2; BASELINES.md §2): a
// time-domain MPC over x = (x, y, yaw, q), u = (v_x, v_y, ω, q̇), 4 s at 0.1 s, with
//   tool pose tracking (Q = 10·I₆) in tool tasks, base pose tracking (10, ours) in base tasks,
//   control effort R = 5 (base) / 1 (joints), all × Δt (OCS2 integrates costs),
//   relaxed barriers on h_i = min(d(c_i), 2) − r_i − δ_map − clearance for every sphere of an
//   OCS2-style approximation of the link shapes (computed once per robot), d an ESDF of the
//   sensed cloud kept on a world-fixed grid (updated from each tick's cloud only),
//   relaxed joint-limit barriers (5° margin).
// Solved by the backend of ControllerSettings::backend (alddp ≈ SLQ by default; the barriers
// are scalar stage costs with OCS2's Gauss-Newton Hessian B″∇h∇hᵀ, so every backend takes
// them), 50 iterations on the first tick and 4 on every later one, warm-started from the last
// solution shifted by one period. The first control is the command; a failure stops the tick.
#pragma once

#include <memory>
#include <string>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/mpc_reference.h"
#include "spatialchain/control/receding_horizon.h"
#include "spatialchain/formulation/relaxed_barrier.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

struct SlqMpcOptions {
  double horizon_s = 4.0;
  double stage_dt = 0.1;
  RecedingHorizonOptions solve{50, 4, 0.05, 0.0, {}};
  MpcReferenceOptions reference;      // v_ref 0.4 (base) / 0.2 (tool) m/s
  double tool_weight = 10.0;          // Q = w·I₆
  double base_weight = 10.0;          // base tasks (ours): lag, contour and yaw
  double posture_weight = 1.0;        // base tasks (ours): arm towards the start posture
  double base_control_weight = 5.0;   // R on v_x, v_y, ω
  double joint_control_weight = 1.0;  // R on q̇
  RelaxedBarrier barrier{5e-3, 1e-4};
  double max_distance = 2.0;               // d clamped here [m]
  double clearance = 0.02;                 // our clearance for sphere methods (BASELINES §0) [m]
  JointLimitBarrierOptions joint_barrier;  // μ 1e-2, δ 1e-3, 5° margin
  Ocs2SphereOptions spheres;               // maxExcess 0.10 (base) / 0.05 (arm)
  // ESDF grid: the box of the task's start, goal, reference and targets, grown by
  // esdf_margin in x and y, from esdf_z_min to esdf_z_max; δ_map = 0.5·√3·resolution.
  double esdf_resolution = 0.05;
  double esdf_margin = 3.0;
  double esdf_z_min = -0.1;
  double esdf_z_max = 2.2;

  bool IsValid(std::string* why) const;
};

class SlqMpcController final : public Controller {
 public:
  static constexpr const char* kId = "slq-mpc";
  // Throws std::invalid_argument for bad settings or options, or an unavailable backend.
  SlqMpcController(const RobotModel& robot, const ControllerSettings& settings,
                   const PerceptionSettings& perception,
                   const SlqMpcOptions& options = SlqMpcOptions());
  ~SlqMpcController() override;
  std::string id() const override { return kId; }
  const SlqMpcOptions& options() const;

  // The sphere approximation of the robot (computed at construction, once per robot).
  const SphereSet& spheres() const;
  // Diagnostics of the last tick (null / empty before the first): problem, initial guess,
  // smallest h over the spheres at the measured configuration [m].
  // last_problem() reads the controller's live ESDF, which the next tick changes (and which
  // dies with the controller); SnapshotProblem() is the same problem on a frozen copy of this
  // tick's distances (null before the first tick), e.g. to solve it offline.
  const StagewiseProblem* last_problem() const;
  std::shared_ptr<const StagewiseProblem> SnapshotProblem() const;
  const Eigen::VectorXd& last_guess() const;
  double last_min_clearance() const;

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override;
  ControlCommand DoStep(const Observation& observation) override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
