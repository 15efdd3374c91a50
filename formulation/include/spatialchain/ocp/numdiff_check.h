// Derivative checks: analytic Jacobians against central finite differences in the tangent
// spaces of the state manifolds (Integrate / Difference), with kinks told apart from errors.
//
// The one implementation behind `spatialchain gradcheck` and the derivative tests.
//
// Error measure: entry (i, j) has relative error |A_ij − C_ij| / max(scale_floor, ‖C_i‖∞), C the
// central difference with step h, ‖C_i‖∞ the largest entry of its row. An entry above the
// tolerance is a kink, not a failure, when its stencil is not smooth and the analytic value is
// one of the one-sided slopes (what an envelope-theorem derivative at the active face or support
// point gives) and the slope jump is large enough to explain the discrepancy. "Not smooth": the
// one-sided slopes jump and the jump does not shrink with the step (a kink at the point: a tie
// between faces, a support point switching), or the central differences with steps h and h/2
// disagree (a kink inside the stencil). At a smooth point the jump is h f'' (halves with h) and
// the two central differences agree to O(h²) up to rounding, below which nothing is a kink.
#pragma once

#include <functional>
#include <string>

#include <Eigen/Core>

#include "spatialchain/ocp/models.h"
#include "spatialchain/ocp/problem.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain {

struct NumDiffOptions {
  double step = 1e-6;            // h, in tangent coordinates
  double tolerance = 1e-5;       // an entry passes at relative error ≤ tolerance
  double kink_tolerance = 1e-3;  // at a kink: analytic vs the nearer one-sided slope
  double scale_floor = 1.0;      // errors are relative to max(scale_floor, ‖row‖∞)
  bool entry_scale = false;      // … or to max(scale_floor, |entry|) (stricter)
  bool IsValid(std::string* why) const;
};

// value = f(x) for a point x of a state space; `value` is sized by the caller.
using PointFunction = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd* value)>;

// Tangent differences of f along ±h e_j and ±h/2 e_j (column j), each taken at f(x): in the
// tangent of `out` at f(x) when `out` is given (manifold-valued f), else as plain differences.
struct FiniteDifferences {
  double step = 0.0;
  double noise = 0.0;  // rounding level of the slopes: 64 ε max(1, max |f|) / h
  Eigen::MatrixXd plus, minus, plus_half, minus_half;  // f(x ⊕ ±s e_j) ⊖ f(x)
  Eigen::MatrixXd Central() const;                     // (plus − minus) / 2h
  FiniteDifferences Rows(int start, int n) const;      // rows [start, start + n) of each
};

// Throws std::invalid_argument for a point of the wrong size or a step ≤ 0.
FiniteDifferences NumDiff(const StateSpace& in, const StateSpace* out, const Eigen::VectorXd& x,
                          int value_size, const PointFunction& f, double step);

// The worst entry of one Jacobian (or of several merged).
struct JacobianCheck {
  double max_rel_error = 0.0;  // worst entry that is not a kink
  std::string worst;           // e.g. "Cx(2,4)"; empty when every entry is exact
  int entries = 0;
  int kinks = 0;  // entries above the tolerance at a kink (not failures)
  bool pass = true;
  // Worse error wins `worst`; counts add up; pass only if both pass.
  void Merge(const JacobianCheck& other);
};

// `what` names the matrix in `worst`. Sizes must match (throws std::invalid_argument).
JacobianCheck CompareJacobian(const Eigen::MatrixXd& analytic, const FiniteDifferences& fd,
                              const NumDiffOptions& options, const std::string& what = "J");
// Against a reference matrix without stencils (no kink classification).
JacobianCheck CompareMatrices(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& reference,
                              const NumDiffOptions& options, const std::string& what = "J");

// Model checks at one point (x on the model's state space, u its controls): Calc + CalcDiff
// against finite differences of Calc in x (tangent) and u. Fx/Fu are in the tangent of the
// next state at f(x, u).
JacobianCheck CheckDynamics(const DynamicsModel& model, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& u, const NumDiffOptions& options);
JacobianCheck CheckResidual(const ResidualModel& model, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& u, const NumDiffOptions& options);
JacobianCheck CheckConstraint(const ConstraintModel& model, const Eigen::VectorXd& x,
                              const Eigen::VectorXd& u, const NumDiffOptions& options);

// The condensed derivatives of the whole problem at the stacked controls us: gradient dJ/dU,
// Gauss-Newton Hessian 2 J_rᵀ J_r (J_r: finite differences of the weighted residuals √w r) and
// constraint Jacobian dc/dU.
struct CondensedCheck {
  JacobianCheck gradient, hessian_gn, constraint_jacobian;
};
CondensedCheck CheckCondensed(const StagewiseProblem& problem, const Eigen::VectorXd& us,
                              const NumDiffOptions& options);

// √w_i r_i of every cost term of every stage and the terminal, stacked in stage order, from
// residual values already in `data`.
Eigen::VectorXd StackedWeightedResiduals(const StagewiseProblem& problem, const ProblemData& data);

}  // namespace spatialchain
