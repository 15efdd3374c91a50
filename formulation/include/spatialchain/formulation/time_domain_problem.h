// The time-domain MPC problem of the baselines (BASELINES §2–§3) as a stage-wise problem:
// knots s_k = (x, y, yaw, q) at t_k = Σ_{j<k} Δt_j, controls u_k = (v_x, v_y, ω, q̇ [, σ]) held
// over Δt_k. Costs are integrated like OCS2 does (rectangle rule): the control terms of stage k
// carry Δt_k, the state terms of knot k ≥ 1 carry Δt_{k−1} (knot 0 is fixed, so it has none;
// knot N's go to the terminal).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/relaxed_barrier.h"
#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/formulation/sphere_plane_constraint.h"
#include "spatialchain/formulation/sphere_set.h"
#include "spatialchain/formulation/time_domain_dynamics.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

// What knot k tracks; absent parts cost nothing.
struct TimeDomainReference {
  std::optional<Eigen::Isometry3d> tool;  // tip pose
  std::optional<Eigen::Vector3d> base;    // (x, y, yaw)
  double path_heading = 0.0;              // θ of the base error's lag/contour split
};

// Weights per unit time (the builder multiplies them by Δt).
struct TimeDomainWeights {
  Eigen::VectorXd tool;  // 6: position, orientation (BASELINES §2: 10·I₆). Empty: zeros
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // lag, contour, yaw
  double posture = 0.0;                            // every joint, towards TimeDomainTask::posture
  Eigen::VectorXd control;  // 3 + n (BASELINES §2: 5 base, 1 joints). Empty: 1e-3
  double slack = 1e4;       // σ² weight (not scaled by Δt: it prices a violation)
};

struct TimeDomainTask {
  std::vector<double> dts;  // Δt_k per stage; the horizon is dts.size()
  TimeIntegrator integrator = TimeIntegrator::kExact;
  TimeDomainWeights weights;
  // references[k] for knot k = 0 … N (entry 0 unused); one entry = the same for every knot.
  std::vector<TimeDomainReference> references;
  Eigen::VectorXd posture;  // arm posture reference (n), needed when weights.posture > 0

  // Coupled-MPC: sphere-plane rows on every knot k ≥ 1 (written on stage k−1, relaxed by its
  // slack σ ≥ 0 when `slack` is set).
  std::shared_ptr<const SphereSet> plane_spheres;
  std::vector<SpherePlanes> planes;  // per sphere; shared by every knot (frozen for the tick)
  double plane_margin = 0.02;
  bool slack = false;

  // SLQ-MPC: relaxed barrier on the distance field of every sphere at knots k ≥ 1, weight Δt.
  std::shared_ptr<const SphereSet> barrier_spheres;
  DistanceField distance_field;
  SphereBarrierOptions sphere_barrier;                    // its weight is replaced by Δt
  std::optional<JointLimitBarrierOptions> joint_barrier;  // weight replaced by Δt

  bool IsValid(const RobotModel& robot, std::string* why) const;
};

// Non-uniform horizon: `first_count` stages of `first_dt`, then `rest_count` of `rest_dt`
// (Coupled-MPC: 4 × 0.2 s then 11 × 1.0 s).
std::vector<double> NonUniformHorizon(int first_count, double first_dt, int rest_count,
                                      double rest_dt);

// Time-domain state (x, y, yaw, q) of a configuration, and back.
Eigen::VectorXd TimeDomainState(const ChainConfiguration& config);
ChainConfiguration TimeDomainConfiguration(const ConstVectorRef& state);

// Control boxes: the robot's base limits, its joint velocity limits (±∞ when absent) and
// σ ∈ [0, ∞). Throws std::invalid_argument for an invalid task, a state of the wrong size or
// NaN.
StagewiseProblem BuildTimeDomainProblem(std::shared_ptr<const RobotModel> robot,
                                        const Eigen::VectorXd& x0, const TimeDomainTask& task);

// Shift of a stacked-control solution by `shift_s` seconds for the next tick's warm start
// (controls of the stage containing t_k + shift_s; the last stage's repeated, slack kept).
Eigen::VectorXd ShiftControls(const StagewiseProblem& problem, const std::vector<double>& dts,
                              const Eigen::VectorXd& us, double shift_s);

}  // namespace spatialchain
