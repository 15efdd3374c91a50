// Least-squares form of the stage-wise problem for the `ceres` backend (no Ceres types, so
// that its Jacobian can be tested against finite differences without the solver).
//
// Rows: every cost residual r_i of every stage scaled by sqrt(2 w_i) — so that ½‖ρ‖² equals
// the problem's Σ w r² — then one row per scalar (non-residual) cost ℓ with a finite lower
// bound ℓ_lo, sqrt(2 (ℓ − ℓ_lo)) with Jacobian ∇ℓ / row (so ½ of the cost rows' squared norm is
// the cost minus cost_offset() = Σ ℓ_lo), then one augmented-Lagrangian penalty row per
// inequality row,
//     sqrt(ρ) · max(0, c_i + λ_i / ρ),
// whose ½ρ_i² is the AL term (ρ/2) max(0, c_i + λ_i/ρ)². Functions of the stacked controls U
// through the rollout; the Jacobian is analytic: (Rx S_k + Ru) with S_k = dx_k/dU.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/problem.h"

namespace spatialchain::internal {

class CondensedLeastSquares {
 public:
  explicit CondensedLeastSquares(const StagewiseProblem& problem);

  int num_cost_rows() const { return num_cost_rows_; }
  double cost_offset() const { return cost_offset_; }
  // Whether every scalar cost has a finite lower bound (else it has no least-squares form).
  static bool ScalarCostsBounded(const StagewiseProblem& problem, std::string* why);
  int num_rows() const { return num_cost_rows_ + problem_.nc_total(); }
  int num_controls() const { return problem_.nu_total(); }

  // residuals: num_rows(); jacobian: null or num_rows() x num_controls() row-major.
  // Uses the internal ProblemData; returns false on non-finite values.
  bool Evaluate(const double* u, const Eigen::VectorXd& lambda, double rho, double* residuals,
                double* jacobian);

  // The ProblemData of the last Evaluate (rollout, constraints, condensed derivatives when a
  // Jacobian was asked for).
  ProblemData& data() { return data_; }

 private:
  const StagewiseProblem& problem_;
  ProblemData data_;
  std::vector<Eigen::VectorXd> scale_;  // sqrt(2 w) per cost term, stage order
  std::vector<double> scalar_lower_;    // lower bound per scalar cost, stage order
  int num_cost_rows_ = 0;
  double cost_offset_ = 0.0;
};

}  // namespace spatialchain::internal
