// Active-set Newton polish of the AL-DDP solution (ALTRO's "projected Newton" phase, here as a
// Gauss-Newton SQP step on the condensed problem with the working set the AL loop identified).
//
// The augmented-Lagrangian loop converges the multipliers only linearly; once it has found the
// active set, a few Newton steps on the KKT system of
//   min J(U)  s.t.  c_A(U) = 0,  U_B fixed at their bounds
// reach the requested tolerances at a fraction of the cost. Private to solvers/; every buffer is
// allocated once in the constructor.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/problem.h"

namespace spatialchain::internal {

class PolishWorkspace {
 public:
  explicit PolishWorkspace(const StagewiseProblem& p);

  // Condensed cost gradient g, Gauss-Newton Hessian H and constraint Jacobian J with respect to
  // the stacked controls, from the stage derivatives in `d` (cost only, no AL terms).
  void Condense(const StagewiseProblem& p, const ProblemData& d);

  // Newton step on the working set: rows with active_row[i] != 0 held at c_i + J_i δ = 0,
  // controls with fixed[j] != 0 held (δ_j = 0); minimises ½δᵀ(H + εI)δ + gᵀδ. Fills delta and
  // row_multiplier (zero off the working set). Rows that depend on more violated ones leave the
  // working set first. False when H_ff is not positive definite.
  bool SolveStep(const Eigen::VectorXd& c, double hessian_shift);

  // r = g + Jᵀλ (the Lagrangian gradient with row_multiplier).
  void LagrangianGradient();
  // ((H + B) δ)_j.
  double HessianRow(int j) const { return H_.row(j).dot(delta) + B_.row(j).dot(delta); }

  // Structured quasi-Newton correction B of the Gauss-Newton Hessian: GN misses the residual
  // and constraint curvature (Σ w r ∇²r + Σ λ ∇²c), which makes GN-SQP converge only linearly
  // when residuals or multipliers are large. B follows the secant condition
  // (H_GN(U⁺) + B) s = ∇L(U⁺, λ⁺) − ∇L(U, λ⁺) by Powell-symmetric-Broyden updates.
  void ResetCurvature() { B_.setZero(); }
  // Before stepping from U (after SolveStep): remembers ∇L(U, λ⁺) and the step s.
  void RememberPoint(const Eigen::VectorXd& step);
  // After Condense at U⁺ (before the next SolveStep): the secant update of B.
  void UpdateCurvature();

  const Eigen::MatrixXd& J() const { return J_; }
  const Eigen::VectorXd& g() const { return g_; }

  Eigen::VectorXi fixed;                // per control
  Eigen::VectorXi active_row;           // per constraint row
  Eigen::VectorXd delta;                // per control
  Eigen::VectorXd row_multiplier;       // per constraint row
  Eigen::VectorXd lagrangian_gradient;  // per control
  Eigen::VectorXd backup_us;            // per control (state kept by the caller)

 private:
  // Takes the rows of rows_[0..m) that depend on earlier ones out of the working set; fills Y,
  // S and vm for the rows it keeps (kept_, at most nf of them) and returns their count.
  int KeepIndependentRows(const Eigen::VectorXd& c, int nf, int m);

  int nt_, nc_;
  std::vector<Eigen::MatrixXd> sens_;  // dx_k/dU, ndx_k x nt
  Eigen::MatrixXd tmp_;                // ndx_max x nt
  Eigen::MatrixXd H_, J_, B_;
  Eigen::VectorXd gl_old_, step_, y_sharp_;
  Eigen::VectorXd g_;
  Eigen::MatrixXd hff_, y_, s_, ls_;
  Eigen::VectorXd vf_, vm_;
  Eigen::VectorXi free_, rows_;
  Eigen::VectorXi kept_;  // the kept rows (constraint indices)
};

}  // namespace spatialchain::internal
