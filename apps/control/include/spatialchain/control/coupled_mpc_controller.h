// The Coupled-MPC baseline (Spahn et al. 2021, maxspahn/mobile_mpc; BASELINES.md §3): a
// time-domain MPC over x = (x, y, yaw, q), u = (v_x, v_y, ω, q̇, σ), 4 stages of 0.2 s then
// 10 of 1.0 s (15 knots, 10.8 s), RK4, with
//   base tasks: lag 5.5, contour 10, yaw 2 against the path; tool tasks (ours): tool position
//   10 and orientation 2 instead; arm posture 0.7 towards the start posture; q̇ 15, base
//   velocities 31, 31, 1.9 (Spahn's wheel-speed weight mapped); slack 1e4·σ²;
//   one bounding sphere per arm link and two for the base (RoughSphereApproximation), each
//   kept behind the planes of one free region per sphere and tick (RegionBuilder on the
//   tick's cloud, seeded by a 0.2 m vertical segment at the sphere's centre, at most the 15
//   planes nearest the centre): n_jᵀc_i − b_j + r_i + m ≤ σ, m = 0.02, on every knot.
// Solved by the backend of ControllerSettings::backend (the paper's setting is ipopt; every
// backend works), warm-started from the shifted last solution; the first control is the
// command, a failed solve stops the tick.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/mpc_reference.h"
#include "spatialchain/control/receding_horizon.h"
#include "spatialchain/formulation/sphere_plane_constraint.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

struct CoupledMpcOptions {
  int first_count = 4;  // stages of first_dt, then rest_count of rest_dt
  double first_dt = 0.2;
  int rest_count = 10;
  double rest_dt = 1.0;
  // ipopt keeps its default finite-difference Hessian: gauss-newton (1.5 s) and limited-memory
  // (7 s per tick) were far slower on forest ticks than it (0.25 s).
  RecedingHorizonOptions solve{200, 200, 0.05, 0.0, {}};
  MpcReferenceOptions reference;
  double lag_weight = 5.5, contour_weight = 10.0, yaw_weight = 2.0;   // base tasks
  double tool_position_weight = 10.0, tool_orientation_weight = 2.0;  // tool tasks (ours)
  double posture_weight = 0.7;
  double joint_control_weight = 15.0;
  Eigen::Vector3d base_control_weight = Eigen::Vector3d(31.0, 31.0, 1.9);
  double slack_weight = 1e4;
  double plane_margin = 0.02;  // m of the rows
  int max_planes = 15;         // per sphere, nearest to its centre first
  double seed_length = 0.2;    // vertical seed segment through each sphere centre [m]
  double base_box = 2.5;       // region box edge around a base / arm sphere's seed [m]
  double arm_box = 1.0;

  bool IsValid(std::string* why) const;
  std::vector<double> Horizon() const;
};

class CoupledMpcController final : public Controller {
 public:
  static constexpr const char* kId = "coupled-mpc";
  // Throws std::invalid_argument for bad settings or options, or an unavailable backend.
  CoupledMpcController(const RobotModel& robot, const ControllerSettings& settings,
                       const PerceptionSettings& perception,
                       const CoupledMpcOptions& options = CoupledMpcOptions());
  ~CoupledMpcController() override;
  std::string id() const override { return kId; }
  const CoupledMpcOptions& options() const;

  // The rough sphere model (computed at construction, once per robot).
  const SphereSet& spheres() const;
  // Diagnostics of the last tick: problem, initial guess, the planes of each sphere (spheres
  // without a usable region have none), the largest slack of the solution.
  const StagewiseProblem* last_problem() const;
  const Eigen::VectorXd& last_guess() const;
  const std::vector<SpherePlanes>& last_planes() const;
  double last_max_slack() const;

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override;
  ControlCommand DoStep(const Observation& observation) override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
