#include "nlopt_problem.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "eval_profile.h"

namespace spatialchain::internal {

ScaledCondensedProblem::ScaledCondensedProblem(const StagewiseProblem& problem,
                                               Eigen::VectorXd scale)
    : problem_(problem),
      data_(CreateProblemData(problem)),
      scale_(std::move(scale)),
      y_(Eigen::VectorXd::Zero(problem.nu_total())),
      u_(Eigen::VectorXd::Zero(problem.nu_total())) {
  if (scale_.size() != problem.nu_total() || !(scale_.array() > 0.0).all()) {
    throw std::invalid_argument("ScaledCondensedProblem: expected " +
                                std::to_string(problem.nu_total()) +
                                " positive scale factors, got " + std::to_string(scale_.size()));
  }
}

Eigen::VectorXd ScaledCondensedProblem::GaussNewtonScaling(const StagewiseProblem& problem,
                                                           const Eigen::VectorXd& u0) {
  ProblemData data = CreateProblemData(problem);
  {
    EvalScope scope(true, true);
    Evaluate(problem, u0, &data, true, true);
  }
  const Eigen::VectorXd diag = data.hessian_gn.diagonal().cwiseMax(0.0);
  const double top = diag.size() > 0 ? diag.maxCoeff() : 0.0;
  if (!(top > 0.0) || !std::isfinite(top)) return Eigen::VectorXd::Ones(u0.size());
  return diag.cwiseMax(1e-3 * top).cwiseSqrt();
}

void ScaledCondensedProblem::Update(const double* y, bool derivatives) {
  const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(y_.size());
  const bool fresh = !valid_ || std::memcmp(y, y_.data(), bytes) != 0;
  if (fresh) {
    std::memcpy(y_.data(), y, bytes);
    u_ = y_.cwiseQuotient(scale_);
    valid_ = true;
    derivatives_ = false;
  } else if (derivatives_ || !derivatives) {
    return;
  }
  EvalScope scope(fresh, derivatives);  // values at y are counted once
  Evaluate(problem_, u_, &data_, derivatives, derivatives);
  derivatives_ = derivatives;
  ++evaluations_;
}

double ScaledCondensedProblem::Objective(unsigned n, const double* y, double* grad, void* self) {
  auto* p = static_cast<ScaledCondensedProblem*>(self);
  p->Update(y, grad != nullptr);
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = p->data_.gradient.cwiseQuotient(p->scale_);
  return p->data_.cost;
}

void ScaledCondensedProblem::Constraints(unsigned m, double* result, unsigned n, const double* y,
                                         double* grad, void* self) {
  auto* p = static_cast<ScaledCondensedProblem*>(self);
  p->Update(y, grad != nullptr);
  Eigen::Map<Eigen::VectorXd>(result, m) = p->data_.constraints;
  if (grad) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(grad, m,
                                                                                           n);
    jac = p->data_.constraint_jacobian * p->scale_.cwiseInverse().asDiagonal();
  }
}

}  // namespace spatialchain::internal
