#include "ceres_residuals.h"

#include <cmath>
#include <string>

#include "eval_profile.h"

namespace spatialchain::internal {

CondensedLeastSquares::CondensedLeastSquares(const StagewiseProblem& problem)
    : problem_(problem), data_(CreateProblemData(problem)) {
  for (int k = 0; k <= problem.num_stages(); ++k) {
    const auto& costs =
        k < problem.num_stages() ? problem.stage(k).costs : problem.terminal().costs;
    for (const CostTerm& t : costs) {
      scale_.push_back((2.0 * t.weights).cwiseSqrt());
      num_cost_rows_ += t.residual->nr();
    }
    for (const auto& c : problem.scalar_costs(k)) {
      scalar_lower_.push_back(c->LowerBound());
      cost_offset_ += c->LowerBound();
      ++num_cost_rows_;
    }
  }
}

bool CondensedLeastSquares::ScalarCostsBounded(const StagewiseProblem& problem, std::string* why) {
  for (int k = 0; k <= problem.num_stages(); ++k) {
    for (const auto& c : problem.scalar_costs(k)) {
      if (std::isfinite(c->LowerBound())) continue;
      if (why) {
        *why = "ceres: scalar cost '" + c->name() + "' of " +
               (k < problem.num_stages() ? "stage " + std::to_string(k) : std::string("terminal")) +
               " has no finite lower bound, so it has no least-squares form sqrt(2 (l - bound))";
      }
      return false;
    }
  }
  return true;
}

bool CondensedLeastSquares::Evaluate(const double* u_ptr, const Eigen::VectorXd& lambda, double rho,
                                     double* residuals, double* jacobian) {
  using RowMajorMap =
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  const int nu = problem_.nu_total(), n = problem_.num_stages();
  const Eigen::Map<const Eigen::VectorXd> u(u_ptr, nu);
  const bool jac = jacobian != nullptr;
  EvalScope scope(true, jac);
  const double cost = spatialchain::Evaluate(problem_, u, &data_, jac, jac);
  if (!std::isfinite(cost) || !data_.constraints.allFinite()) return false;
  Eigen::Map<Eigen::VectorXd> res(residuals, num_rows());
  RowMajorMap J(jacobian, jac ? num_rows() : 0, jac ? nu : 0);
  int row = 0, term = 0, scalar = 0;
  for (int k = 0; k <= n; ++k) {
    const StageData& sd = data_.stages[k];
    for (std::size_t t = 0; t < sd.residuals.size(); ++t, ++term) {
      const ResidualData& rd = *sd.residuals[t];
      const Eigen::VectorXd& s = scale_[term];
      const int nr = static_cast<int>(rd.r.size());
      res.segment(row, nr) = s.cwiseProduct(rd.r);
      if (jac) {
        auto block = J.middleRows(row, nr);
        block.noalias() = rd.Rx * data_.sensitivity[k];
        if (k < n && problem_.nu(k) > 0) {
          block.middleCols(problem_.control_offset(k), problem_.nu(k)) += rd.Ru;
        }
        block = s.asDiagonal() * block;
      }
      row += nr;
    }
    for (std::size_t t = 0; t < sd.scalar_costs.size(); ++t, ++row) {
      const ScalarCostData& cd = *sd.scalar_costs[t];
      const double excess = cd.value - scalar_lower_[scalar++];
      if (!(excess > 0.0)) return false;  // the model broke its own bound
      res[row] = std::sqrt(2.0 * excess);
      if (jac) {
        auto jr = J.row(row);
        jr.noalias() = cd.Lx.transpose() * data_.sensitivity[k];
        if (k < n && problem_.nu(k) > 0) {
          jr.segment(problem_.control_offset(k), problem_.nu(k)) += cd.Lu.transpose();
        }
        jr /= res[row];
      }
    }
  }
  const double sqrt_rho = std::sqrt(rho);
  for (int i = 0; i < problem_.nc_total(); ++i, ++row) {
    const double shifted = data_.constraints[i] + lambda[i] / rho;
    const bool active = shifted > 0.0;
    res[row] = active ? sqrt_rho * shifted : 0.0;
    if (jac) {
      if (active) {
        J.row(row) = sqrt_rho * data_.constraint_jacobian.row(i);
      } else {
        J.row(row).setZero();
      }
    }
  }
  if (jac && !J.allFinite()) return false;
  return res.allFinite();
}

}  // namespace spatialchain::internal
