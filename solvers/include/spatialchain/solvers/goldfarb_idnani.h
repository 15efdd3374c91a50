// Dense Goldfarb–Idnani dual active-set QP solver (D. Goldfarb, A. Idnani, "A numerically
// stable dual method for solving strictly convex quadratic programs", Math. Prog. 27, 1983).
//
// Starts from the unconstrained minimum −Q⁻¹c and adds violated rows one at a time, dropping
// active rows whose multiplier would turn negative; every iterate is optimal for the rows in its
// active set, so an empty step (the new row depends on the active ones and no multiplier bounds
// the dual step) proves infeasibility. Numerics follow the paper: Q = LLᵀ once per Q, and
// J = L⁻ᵀ 𝒬 with L⁻¹N_A = 𝒬[R; 0] is updated by Givens rotations as rows enter and leave.
//
// Warm start: the warm rows are factored in (dependent ones skipped), x and the multipliers are
// computed for that active set, rows with negative multipliers are dropped, then the dual
// iteration continues; on any numerical trouble the solve restarts cold.
//
// All storage lives in the solver: after the first solve with given sizes, further solves with
// the same (or smaller) sizes do not allocate (except the result's message on failure).
#pragma once

#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "spatialchain/solvers/qp.h"

namespace spatialchain {

class GoldfarbIdnaniSolver final : public QpSolver {
 public:
  const char* name() const override { return "goldfarb_idnani"; }
  using QpSolver::Solve;
  void Solve(const QpProblem& problem, const QpOptions& options,
             const std::vector<int>& warm_active_set, QpResult* result) override;

 private:
  enum class Outcome { kOk, kInfeasible, kMaxIterations, kNumerical };

  void Reserve(int n, int rows);
  bool Factor(const Eigen::MatrixXd& Q, double tolerance);
  Outcome BuildRows(const QpProblem& problem);
  void ColdStart(const Eigen::VectorXd& c);
  Outcome AddEqualities();
  bool WarmStart(const std::vector<int>& warm, const Eigen::VectorXd& c);
  bool SolveActiveSystem(const Eigen::VectorXd& c);
  Outcome Iterate();
  Outcome StepTowards(int p);
  void ComputeDirection(int p);
  void AddRow(int row);
  void DropActive(int position);
  bool Dependent() const;
  void WriteResult(const QpProblem& problem, QpResult* result);

  // Options of the current solve.
  double feasibility_tolerance_ = 1e-9;
  double dependency_tolerance_ = 1e-10;
  int max_iterations_ = 0;
  int iterations_ = 0;

  // Factor of Q, kept while Q is unchanged.
  int n_ = 0;
  Eigen::MatrixXd factored_q_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::MatrixXd l_inv_t_;  // L⁻ᵀ
  bool factor_ok_ = false;

  // Rows in the form n_iᵀx ≥ b_i (equalities first); zero rows and infinite bounds dropped.
  int rows_ = 0;
  int equalities_ = 0;
  Eigen::MatrixXd normals_;  // n × capacity, one column per row
  Eigen::VectorXd rhs_, norms_, slack_;
  std::vector<int> source_;  // row → constraint index of QpProblem's numbering
  std::vector<int> row_of_;  // constraint index → row, −1 when dropped
  std::vector<char> active_flag_;

  // Dual iteration state.
  int q_ = 0;  // active rows
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd x_, u_, d_, z_, r_, tmp_;
  double u_new_ = 0.0;  // multiplier of the row being added
  std::vector<int> active_;
};

}  // namespace spatialchain
