// Finite-difference twins for the derivative tests, over the library's checker
// (spatialchain/ocp/numdiff_check.h, the one implementation behind `spatialchain gradcheck`):
// no test keeps a central-difference loop or an error measure of its own.
#pragma once

#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "spatialchain/ocp/numdiff_check.h"
#include "spatialchain/ocp/state_space.h"

namespace spatialchain::testing_util {

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

// Differences of f: R^n → R^m around x (the checker's stencils: ±h, ±h/2 per coordinate).
inline FiniteDifferences EuclideanDifferences(const VectorFunction& f, const Eigen::VectorXd& x,
                                              double step = 1e-6) {
  const EuclideanSpace space(static_cast<int>(x.size()));
  const int m = static_cast<int>(f(x).size());
  return NumDiff(space, nullptr, x, m,
                 [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) { *v = f(xx); }, step);
}

// Options with relative tolerance `tol` (errors relative to max(1, ‖row‖∞), the rest default).
inline NumDiffOptions Tolerance(double tol) {
  NumDiffOptions o;
  o.tolerance = tol;
  return o;
}

// Passes when every entry is within the tolerance and, unless allowed, no entry needed the kink
// exemption (smooth models must match everywhere).
inline ::testing::AssertionResult Matches(const JacobianCheck& c, bool allow_kinks = false) {
  if (!c.pass) {
    return ::testing::AssertionFailure()
           << "worst entry " << c.worst << ": relative error " << c.max_rel_error;
  }
  if (!allow_kinks && c.kinks > 0) {
    return ::testing::AssertionFailure() << c.kinks << " entries only match at a kink";
  }
  return ::testing::AssertionSuccess();
}

// The analytic Jacobian of f at x against the checker's central differences.
inline ::testing::AssertionResult MatchesDifferences(const Eigen::MatrixXd& analytic,
                                                     const VectorFunction& f,
                                                     const Eigen::VectorXd& x,
                                                     const NumDiffOptions& options,
                                                     bool allow_kinks = false,
                                                     const std::string& what = "J") {
  return Matches(
      CompareJacobian(analytic, EuclideanDifferences(f, x, options.step), options, what),
      allow_kinks);
}
inline ::testing::AssertionResult MatchesDifferences(const Eigen::MatrixXd& analytic,
                                                     const VectorFunction& f,
                                                     const Eigen::VectorXd& x, double tol,
                                                     bool allow_kinks = false,
                                                     const std::string& what = "J") {
  return MatchesDifferences(analytic, f, x, Tolerance(tol), allow_kinks, what);
}

// Tolerance `tol` relative to max(1, |entry|) per entry (stricter than the row measure: small
// entries next to large ones, and structural zeros, are held to their own scale).
inline NumDiffOptions EntryTolerance(double tol) {
  NumDiffOptions o = Tolerance(tol);
  o.entry_scale = true;
  return o;
}

}  // namespace spatialchain::testing_util
