// The NEO baseline (Haviland & Corke 2021, "NEO: A Novel Expeditious Optimisation Algorithm
// for Reactive Motion Control of Manipulators"; BASELINES.md §4): one QP per tick over
// x = (u ∈ R^(3+n) — base body v_x, v_y, ω, then q̇ —, δ slack of the servo task),
//
//   min ½xᵀQx + cᵀx   s.t.   J u + δ = ν,   velocity dampers,   bounds,
//
// Q = diag(Y·I, I/e) with e = Σ|task error| (floored), c = [0₃; −∇m(q); 0] (arm
// manipulability), ν = gain · error (0 once Σ|error| < arrived), the velocity limits tightened by
// the joint-limit dampers, |δ| ≤ slack_bound, and one velocity-damper row per (link shape,
// cloud point) pair closer than d_i (velocity_dampers.h).
//
// Tasks: tool targets — the tool pose servo to the carrot on the reference (position) with the
// stage target's orientation (δ ∈ R⁶). Base goal (ours: NEO has no such task) — a base pose
// servo to the carrot (xy, holding the start yaw) plus an arm posture servo to the start
// posture, each with its slack (δ ∈ R^(3+n)).
//
// The QP is dense Goldfarb–Idnani (sc_qp), warm-started from the last tick's active set
// (rows matched by meaning: task rows, bounds by variable, damper rows by shape and cloud point).
// An infeasible QP (or any other solver failure) stops the robot for that tick, reason logged.
#pragma once

#include <memory>
#include <string>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/velocity_dampers.h"

namespace spatialchain {

struct NeoOptions {
  double gain = 0.5;             // ν = gain · error (p_servo gain)
  double arrived = 0.01;         // Σ|error| below this: ν = 0 (NEO's "arrived")
  double control_weight = 0.01;  // Y
  double error_floor = 1e-3;     // e in I/e is at least this
  double slack_bound = 10.0;
  double manipulability_weight = 1.0;  // c = −weight · ∇m (0: no manipulability term)
  VelocityDamperOptions dampers;       // d_i = 0.3, d_s = 0.05, ξ = 1
  double joint_influence = 0.9;        // rad
  double joint_stop = 0.05;            // rad
  double joint_gain = 1.0;             // rad/s
  int max_iterations = 1000;           // QP active-set changes
  bool warm_start = true;
  bool IsValid(std::string* why) const;
};

class NeoController final : public Controller {
 public:
  static constexpr const char* kId = "neo";
  static constexpr const char* kSolverId = "goldfarb-idnani";
  // Throws std::invalid_argument for bad settings or options.
  NeoController(const RobotModel& robot, const ControllerSettings& settings,
                const PerceptionSettings& perception, const NeoOptions& options = NeoOptions());
  ~NeoController() override;
  std::string id() const override { return kId; }
  const NeoOptions& options() const;

  // Diagnostics of the last tick (tests): the damper rows and the QP's variables.
  const VelocityDampers& dampers() const;
  const Eigen::VectorXd& last_solution() const;
  int last_active_rows() const;  // active constraints of the last solved QP
  bool last_warm_started() const;

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override;
  ControlCommand DoStep(const Observation& observation) override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
