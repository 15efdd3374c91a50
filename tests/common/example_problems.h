// Example stage-wise problems shared by every backend test and benchmark.
//
// The generic list exercises what solvers/ must not assume: different control sizes per stage,
// knots on different manifolds (R^n and poses), different horizons, stage, mixed state/control
// and terminal constraints, active bounds, infeasible initial guesses and an infeasible problem.
// The models used here (a pose "joint step", linear dynamics, half-space constraints) are
// defined in this library with analytic Jacobians so that the problems do not depend on the
// spatial-chain formulation.
#pragma once

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/ocp/models.h"
#include "spatialchain/ocp/problem.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain::examples {

struct ExampleProblem {
  std::string name;
  std::shared_ptr<const StagewiseProblem> problem;
  Eigen::VectorXd initial_guess;  // stacked controls, inside the bounds unless stated
  bool expect_feasible = true;    // false: no backend may report kSolved
  std::string description;
};

// GoogleTest prints parameters with this (names instead of bytes).
inline void PrintTo(const ExampleProblem& p, std::ostream* os) { *os << p.name; }

// The generic examples (no robot model), in this order:
//   chain9_reach             9-stage pose chain (3 base + 6 revolute, nu = 1), reachable target
//   chain9_bounds            same, tight control boxes active at the optimum
//   chain9_halfspaces        half-spaces on knots 5, 7 and the terminal knot, active
//   chain9_infeasible_start  the same problem from a guess that violates the half-spaces
//   chain9_out_of_reach      target 1.35 m away: speed bounds active, non-zero final cost
//   double_integrator        R^4, nu = 2, 20 steps: bounds, speed limit, mixed state/control row
//   double_integrator_infeasible  terminal row that no control can meet (expect_feasible false)
//   mixed_spaces             R^2 knots then pose knots, nu = 2,3,3,1,1,3,0,2 (a zero-control
//                            stage), mixed, ball and terminal constraints
std::vector<ExampleProblem> GenericExampleProblems();
// The one named `name` from GenericExampleProblems(); throws std::invalid_argument if unknown.
ExampleProblem GenericExampleProblem(const std::string& name);

// ---------------------------------------------------------------------------------------------
// Models of the examples (public so that their Jacobians can be finite-difference tested).

// Pose step on R^3 x SO(3):  x_{k+1} = x_k · T_fixed · Motion(u Δt),
// Motion(v) = (translation B_t v, rotation Exp(B_r v)), B_t, B_r: 3 x nu, v = u Δt.
// A revolute joint is B_t = 0, B_r = axis; a prismatic joint B_t = axis, B_r = 0; a planar base
// step (vx, vy, ω) has nu = 3.
class PoseStepDynamics final : public DynamicsModel {
 public:
  PoseStepDynamics(const Eigen::Isometry3d& t_fixed, Eigen::Matrix3Xd b_translation,
                   Eigen::Matrix3Xd b_rotation, double dt);
  static std::shared_ptr<PoseStepDynamics> Revolute(const Eigen::Isometry3d& t_fixed,
                                                    const Eigen::Vector3d& axis, double dt);
  static std::shared_ptr<PoseStepDynamics> Prismatic(const Eigen::Isometry3d& t_fixed,
                                                     const Eigen::Vector3d& axis, double dt);

  void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::Vector3d t_f_;
  Eigen::Quaterniond q_f_;
  Eigen::Matrix3d r_f_;  // q_f_ as a matrix
  Eigen::Matrix3Xd bt_, br_;
  double dt_;
};

// Linear dynamics on R^n -> R^m: x_{k+1} = A x_k + B u_k + d (different n and m allowed).
class LinearDynamics final : public DynamicsModel {
 public:
  LinearDynamics(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::VectorXd d);
  void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::MatrixXd a_, b_;
  Eigen::VectorXd d_;
};

// Lifts a planar point x ∈ R^2 to a pose: position (x_0 + u_0 Δt, x_1 + u_1 Δt, height),
// orientation Rz(u_2 Δt) — a manifold change in the middle of a horizon (R^2 -> pose, nu = 3).
class PlanarLiftDynamics final : public DynamicsModel {
 public:
  PlanarLiftDynamics(double height, double dt);
  void Calc(DynamicsData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  double height_, dt_;
};

// Half-spaces on the position of a pose knot: c = A p - b ≤ 0 (A: nc x 3).
class PositionHalfSpaceConstraint final : public ConstraintModel {
 public:
  PositionHalfSpaceConstraint(Eigen::MatrixX3d a, Eigen::VectorXd b, int nu, std::string name);
  std::string name() const override { return name_; }
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::MatrixX3d a_;
  Eigen::VectorXd b_;
  std::string name_;
};

// Linear constraints on a vector-space knot and its control: c = Cx x + Cu u - b ≤ 0.
class LinearConstraint final : public ConstraintModel {
 public:
  LinearConstraint(Eigen::MatrixXd cx, Eigen::MatrixXd cu, Eigen::VectorXd b, std::string name);
  std::string name() const override { return name_; }
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::MatrixXd cx_, cu_;
  Eigen::VectorXd b_;
  std::string name_;
};

// Smooth convex keep-inside-a-ball constraint on a pose knot: ‖p - centre‖² - r² ≤ 0.
class PositionBallConstraint final : public ConstraintModel {
 public:
  PositionBallConstraint(Eigen::Vector3d centre, double radius, int nu, std::string name);
  std::string name() const override { return name_; }
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

 private:
  Eigen::Vector3d centre_;
  double r2_;
  std::string name_;
};

// Pose [px py pz qx qy qz qw] of an isometry (quaternion last).
Eigen::VectorXd PoseVector(const Eigen::Isometry3d& t);

}  // namespace spatialchain::examples
