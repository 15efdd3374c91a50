// The solver comparison: the same problems from the same initial guesses with every backend.
#pragma once

#include <string>
#include <vector>

#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {

struct ComparisonOptions {
  std::vector<std::string> backends = SolverIds();
  int repeats = 3;       // solves per (backend, problem); the time is their median
  SolverOptions solver;  // solver.profile: time our callbacks; solver.backend: backend options
  // true: a fresh solver object per solve (first solves); false: one object per backend kept
  // across all solves (its set-up reused: the steady state).
  bool cold = false;
  bool IsValid(std::string* why) const;
};

struct ProblemOutcome {
  std::string problem, backend;
  SolveStatus status = SolveStatus::kNumericalFailure;
  std::string message;
  double cost = 0.0, max_violation = 0.0, time_us = 0.0;
  int iterations = 0;
  int function_evaluations = 0;  // problem evaluations (common to every backend)
  double callback_us = -1.0;     // time in our callbacks (median over repeats); −1 unprofiled
  double cost_gap = 0.0;  // (cost − best solved cost) / max(|best|, 1e-9); NaN if not solved
  Eigen::VectorXd us;
};

struct BackendSummary {
  std::string id;
  bool available = true;
  int solved = 0, unsupported = 0, total = 0;
  double median_us = 0.0, p90_us = 0.0;  // over solved problems
  double mean_iterations = 0.0;
  double mean_function_evaluations = 0.0;
  double callback_share = -1.0;  // Σ callback time / Σ solve time over solved; −1 unprofiled
  double median_cost_gap = 0.0;
  double max_violation = 0.0;  // over solved problems
};

struct ComparisonReport {
  int problems = 0;
  std::vector<BackendSummary> backends;
  std::vector<ProblemOutcome> outcomes;  // problem-major
};

ComparisonReport RunComparison(const std::vector<NamedProblem>& problems,
                               const ComparisonOptions& options);

// A readable table (one row per backend) and, when `per_problem`, one line per outcome.
std::string FormatComparison(const ComparisonReport& report, bool per_problem);

}  // namespace spatialchain
