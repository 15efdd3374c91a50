// The condensed problem as the `nlopt` backend's callbacks see it, in scaled variables
// y = D u (D diagonal, positive). No NLopt types: the callbacks have NLopt's C signatures
// (nlopt_func, nlopt_mfunc) and can be tested against finite differences on their own.
#pragma once

#include <Eigen/Core>

#include "spatialchain/ocp/problem.h"

namespace spatialchain::internal {

class ScaledCondensedProblem {
 public:
  ScaledCondensedProblem(const StagewiseProblem& problem, Eigen::VectorXd scale);

  // D = sqrt(diag of the Gauss-Newton Hessian at u0), floored at 1e-3 of its largest entry
  // (ones when that Hessian is zero): SLSQP's initial identity BFGS model then has the right
  // size in every direction.
  static Eigen::VectorXd GaussNewtonScaling(const StagewiseProblem& problem,
                                            const Eigen::VectorXd& u0);

  const Eigen::VectorXd& scale() const { return scale_; }
  int evaluations() const { return evaluations_; }

  // f(y) = J(y / D) with df/dy = D⁻¹ ∇J; grad may be null.
  static double Objective(unsigned n, const double* y, double* grad, void* self);
  // c(y / D) ≤ 0 with grad[i n + j] = ∂c_i/∂y_j (row-major); grad may be null.
  static void Constraints(unsigned m, double* result, unsigned n, const double* y, double* grad,
                          void* self);

 private:
  // Evaluates at y unless the last evaluation was there (SLSQP asks for f and c at each point).
  void Update(const double* y, bool derivatives);

  const StagewiseProblem& problem_;
  ProblemData data_;
  Eigen::VectorXd scale_, y_, u_;
  bool valid_ = false, derivatives_ = false;
  int evaluations_ = 0;
};

}  // namespace spatialchain::internal
