// One interface for every optimisation backend of the stage-wise problem.
//
// Solve() is non-virtual: it validates the inputs, asks the backend whether it can handle the
// problem, times the backend's DoSolve(), and re-evaluates the returned controls with the
// problem itself, so that cost and violation mean the same for every backend.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/problem.h"

namespace spatialchain {

enum class SolveStatus {
  kSolved,            // every tolerance met
  kIterationLimit,    // stopped at max_iterations
  kTimeLimit,         // stopped at time_limit_s
  kInfeasible,        // the backend reports (local) infeasibility
  kNumericalFailure,  // NaN, failed factorisation, line search breakdown...
  kUnsupported,       // Supports() said no; message says why
  kInvalidInput,      // bad options or initial guess; message says which
  kUnavailable,       // backend not compiled in / its library missing
};
const char* ToString(SolveStatus status);

// Options common to all backends. Per-backend options are strings keyed "<id>.<name>"
// (e.g. "ipopt.hessian" = "exact"); each backend rejects keys of its own prefix it does not know.
struct SolverOptions {
  double constraint_tolerance = 1e-6;    // max_i c_i(x, u) and bound violation
  double stationarity_tolerance = 1e-6;  // ‖∇ Lagrangian‖∞ (backend-measured)
  double cost_change_tolerance = 1e-10;  // relative cost change between iterations
  int max_iterations = 200;              // outer x inner, as each backend counts them
  double time_limit_s = 0.0;             // 0 = no limit
  bool warm_start = true;                // use WarmStart passed to Solve when given
  int verbosity = 0;                     // 0 silent, 1 summary, 2 per iteration
  std::map<std::string, std::string> backend;

  bool IsValid(std::string* why) const;
  // Value of "<id>.<name>" or `fallback`.
  std::string BackendOption(const std::string& id, const std::string& name,
                            const std::string& fallback) const;
  double BackendOption(const std::string& id, const std::string& name, double fallback) const;
};

// Primal and dual state carried from one control tick to the next.
struct WarmStart {
  Eigen::VectorXd us;                      // stacked controls
  std::vector<Eigen::VectorXd> xs;         // knots (multiple-shooting backends)
  Eigen::VectorXd constraint_multipliers;  // λ ≥ 0 per inequality row (nc_total)
  Eigen::VectorXd bound_multipliers;       // per control, + upper active, − lower active
  Eigen::VectorXd dynamics_multipliers;    // per propagation row (multiple shooting)
  std::map<std::string, double> scalars;   // backend-specific (penalties, barrier μ …)
  bool empty() const { return us.size() == 0; }
};

struct SolveResult {
  std::string solver_id;
  SolveStatus status = SolveStatus::kNumericalFailure;
  std::string message;

  Eigen::VectorXd us;               // stacked controls
  std::vector<Eigen::VectorXd> xs;  // rolled-out knots from us
  double cost = 0.0;
  double max_violation = 0.0;       // max(0, c_i) and bound violation, from the problem itself
  double stationarity = -1.0;       // as reported by the backend, −1 if unknown
  int iterations = 0;
  double solve_time_s = 0.0;        // wall time of DoSolve
  WarmStart warm_start;             // feed into the next Solve
  std::map<std::string, double> details;  // per-backend figures (inner iterations, μ, …)

  bool solved() const { return status == SolveStatus::kSolved; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

class Solver {
 public:
  virtual ~Solver() = default;

  virtual std::string id() const = 0;
  virtual bool available() const { return true; }
  // Whether this backend can solve `problem`; when not, `why` says what it cannot do.
  virtual bool Supports(const StagewiseProblem& problem, std::string* why) const = 0;

  SolveResult Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                    const SolverOptions& options, const WarmStart* warm_start = nullptr) const;

 protected:
  // Fill status, message, us, iterations, stationarity, warm_start, details. `initial_us` is
  // already checked and clipped into the bounds; warm_start is null unless it fits.
  virtual void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                       const SolverOptions& options, const WarmStart* warm_start,
                       SolveResult* result) const = 0;
};

// Every backend id this build knows, in a stable order: alddp, ipopt, ipopt-ss, ceres, nlopt.
std::vector<std::string> SolverIds();
// Throws std::invalid_argument listing the known ids when `id` is unknown.
std::unique_ptr<Solver> MakeSolver(const std::string& id);

}  // namespace spatialchain
