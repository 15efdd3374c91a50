// Helpers shared by the backend tests (tests/solvers/test_<backend>.cc): tight options for
// reference solves, a cached reference solution by other backends, the agreement and KKT checks
// every backend's example test applies, and a test-name sanitiser.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/example_problems.h"
#include "spatialchain/ocp/problem.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain::testing_util {

// Constraint and stationarity tolerance `tolerance`, cost change 1e-14 and `max_iterations`:
// options asking a backend for more than a comparison needs.
SolverOptions TightOptions(double tolerance, int max_iterations);

// Tolerances well below what the tests compare at: the reference solves.
SolverOptions Accurate();

// `ex` solved by backend `id` from its initial guess.
SolveResult SolveWith(const std::string& id, const examples::ExampleProblem& ex,
                      const SolverOptions& o, const WarmStart* warm = nullptr);

// High-accuracy solution of `ex` (Accurate()) by the first available backend of `ids` that
// solves it, else the last available one's result; cached per (ids, example).
const SolveResult& Reference(const examples::ExampleProblem& ex,
                             const std::vector<std::string>& ids);

// ‖u − Π_box(u − ∇_u(J + λᵀc))‖∞ of the condensed problem.
double KktResidual(const StagewiseProblem& p, const Eigen::VectorXd& us,
                   const Eigen::VectorXd& lambda);

// An example without a feasible point: reported infeasible, with a violation above 1e-3.
void ExpectReportedInfeasible(const SolveResult& r);

// `r` and `ref` both solved, `r` feasible to 1e-6, cost within 1e-6 relative and controls within
// 1e-4 of `ref`. Fatal failures (either not solved) end this function only: callers that must
// stop wrap it in ASSERT_NO_FATAL_FAILURE.
void ExpectAgrees(const SolveResult& r, const SolveResult& ref);

// Backend `id` given only the option `key` = `value` on `ex`: kInvalidInput, with a message that
// names `key` and every string of `also` (the known names, the bad value, ...).
void ExpectRejectedOption(const std::string& id, const examples::ExampleProblem& ex,
                          const std::string& key, const std::string& value,
                          const std::vector<std::string>& also = {});

// `s` with every character other than [A-Za-z0-9] replaced by '_': a valid GoogleTest name.
std::string Name(const std::string& s);

}  // namespace spatialchain::testing_util
