// A small interface for dense convex quadratic programs
//
//   min ½ xᵀQx + cᵀx   s.t.   A_eq x = b_eq,   A_in x ≤ b_in,   lower ≤ x ≤ upper,
//
// with Q symmetric positive definite. Constraints are numbered in one list, used for the active
// set, the multipliers and warm starts: [equality rows | inequality rows | lower bounds (n) |
// upper bounds (n)], i.e. index me + mi + j is "x_j ≥ lower_j" and me + mi + n + j is
// "x_j ≤ upper_j".
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

enum class QpStatus {
  kSolved,         // KKT point found (within the tolerances)
  kInfeasible,     // the constraints admit no point (detected by the dual method)
  kMaxIterations,  // stopped at QpOptions::max_iterations
  kNonConvex,      // Q is not (numerically) positive definite
  kInvalidInput,   // sizes disagree or data is not finite; message says which
};
const char* ToString(QpStatus status);

struct QpProblem {
  Eigen::MatrixXd Q;      // n×n, symmetric positive definite
  Eigen::VectorXd c;      // n
  Eigen::MatrixXd A_eq;   // me×n (0×n or empty: none)
  Eigen::VectorXd b_eq;   // me
  Eigen::MatrixXd A_in;   // mi×n, rows A_in x ≤ b_in
  Eigen::VectorXd b_in;   // mi
  Eigen::VectorXd lower;  // empty (none) or n entries, −∞ allowed
  Eigen::VectorXd upper;  // empty (none) or n entries, +∞ allowed

  int num_variables() const { return static_cast<int>(c.size()); }
  int num_equalities() const { return static_cast<int>(b_eq.size()); }
  int num_inequalities() const { return static_cast<int>(b_in.size()); }
  // Length of the constraint numbering: me + mi + 2n.
  int num_constraints() const {
    return num_equalities() + num_inequalities() + 2 * num_variables();
  }
  // Sizes agree, data finite (bounds may be infinite, never NaN), Q symmetric to 1e-9 relative.
  bool IsValid(std::string* why) const;
};

struct QpOptions {
  int max_iterations = 1000;  // active-set changes (additions + drops)
  // Row i counts as satisfied when its violation / ‖a_i‖ ≤ this × max(1, |b_i| / ‖a_i‖);
  // a zero row with |b_i| (or b_i < 0 for an inequality) above it is infeasible.
  double feasibility_tolerance = 1e-9;
  // A new normal is linearly dependent on the active ones when the part of it outside their
  // span (in the metric of Q⁻¹) is below this fraction of its length.
  double dependency_tolerance = 1e-10;
  // Q counts as not positive definite when min L_ii² < this × max L_ii² (L: Cholesky factor).
  double definiteness_tolerance = 1e-14;
  bool warm_start = true;  // use the warm active set passed to Solve

  bool IsValid(std::string* why) const;
};

struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  std::string message;  // empty when solved
  Eigen::VectorXd x;
  double objective = 0.0;  // ½xᵀQx + cᵀx
  // Per constraint (numbering above) of the Lagrangian ½xᵀQx + cᵀx + Σ λ_i g_i(x) with every
  // row written g_i(x) ≤ 0 (equalities g = A_eq x − b_eq, λ of either sign): Qx + c +
  // A_eqᵀλ_eq + A_inᵀλ_in − λ_lower + λ_upper = 0, λ ≥ 0 except for the equalities.
  Eigen::VectorXd multipliers;
  std::vector<int> active_set;  // constraint indices, equalities first; feed to the next Solve
  int iterations = 0;           // active-set changes made by the dual method
  bool warm_started = false;    // the warm set was used (false: cold start or fallback)

  bool solved() const { return status == QpStatus::kSolved; }
};

class QpSolver {
 public:
  virtual ~QpSolver() = default;
  virtual const char* name() const = 0;
  // Solves `problem`. `warm_active_set` (constraint indices, e.g. the previous result's
  // active_set; may be empty) seeds the active set when options.warm_start. `result`'s storage
  // is reused. Throws std::invalid_argument for invalid options; problem defects are statuses.
  virtual void Solve(const QpProblem& problem, const QpOptions& options,
                     const std::vector<int>& warm_active_set, QpResult* result) = 0;
  // Convenience: cold start, fresh result.
  QpResult Solve(const QpProblem& problem, const QpOptions& options = QpOptions()) {
    QpResult result;
    Solve(problem, options, {}, &result);
    return result;
  }
};

}  // namespace spatialchain
