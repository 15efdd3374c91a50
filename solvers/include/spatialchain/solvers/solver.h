// One interface for every optimisation backend of the stage-wise problem.
//
// Solve() is non-virtual: it validates the inputs, asks the backend whether it can handle the
// problem, times the backend's DoSolve(), and re-evaluates the returned controls with the
// problem itself, so that cost and violation mean the same for every backend.
//
// A Solver object keeps its backend's expensive set-up between solves, as a user of that
// library would: alddp its workspace, ipopt/ipopt-ss one IpoptApplication (re-optimised while
// the NLP structure stays), ceres its Problem, nlopt its nlopt::opt. A problem of a different
// structure is detected and the set-up rebuilt, so one object may serve any sequence of
// problems. Solve() serialises calls on one object (one mutex per object). A fresh object per
// solve measures first ("cold") solves; one object reused measures the steady state.
//
// What SolveResult::iterations counts, per backend:
//   alddp     iLQR iterations (one backward pass plus its line search) of all AL outer loops,
//             plus the polish's Newton steps.
//   ipopt(-ss) Ipopt's interior-point iterations (one KKT solve plus line search each).
//   ceres     Levenberg-Marquardt iterations over all AL / active-set rounds.
//   nlopt     NLopt's objective evaluations (what its maxeval counts; SLSQP exposes no
//             iteration count).
// The common measures beside it are function_evaluations and derivative_evaluations.
#pragma once

#include <map>
#include <memory>
#include <mutex>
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
// (e.g. "ipopt.hessian" = "finite-difference"); each backend rejects keys of its own prefix it does
// not know.
struct SolverOptions {
  double constraint_tolerance = 1e-6;    // max_i c_i(x, u) and bound violation
  double stationarity_tolerance = 1e-6;  // ‖∇ Lagrangian‖∞ (backend-measured)
  double cost_change_tolerance = 1e-10;  // relative cost change between iterations
  int max_iterations = 200;              // outer x inner, as each backend counts them
  double time_limit_s = 0.0;             // 0 = no limit
  bool warm_start = true;                // use WarmStart passed to Solve when given
  int verbosity = 0;                     // 0 silent, 1 summary, 2 per iteration
  bool profile = false;                  // time the problem evaluations (callback_time_s)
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
  double max_violation = 0.0;  // max(0, c_i) and bound violation, from the problem itself
  double stationarity = -1.0;  // as reported by the backend, −1 if unknown
  int iterations = 0;
  double solve_time_s = 0.0;  // wall time of DoSolve
  // Evaluations of the problem the backend asked for, counted alike for every backend: one
  // function evaluation = the cost and constraint values at one point (a rollout, or every
  // stage of a multiple-shooting point); one derivative evaluation = their first derivatives
  // there (gradients/Jacobians; the inner evaluations of a finite-difference Hessian are not
  // counted, their time is).
  int function_evaluations = 0;
  int derivative_evaluations = 0;
  // Wall time inside those evaluations (our callbacks) during DoSolve, ≤ solve_time_s; the
  // rest is the backend's own work. −1 unless SolverOptions::profile.
  double callback_time_s = -1.0;
  WarmStart warm_start;                   // feed into the next Solve
  std::map<std::string, double> details;  // per-backend figures (inner iterations, μ, …)

  bool solved() const { return status == SolveStatus::kSolved; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

class Solver {
 public:
  Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;
  virtual ~Solver();

  virtual std::string id() const = 0;
  virtual bool available() const { return true; }
  // Whether this backend can solve `problem`; when not, `why` says what it cannot do.
  virtual bool Supports(const StagewiseProblem& problem, std::string* why) const = 0;
  // Names of this backend's own options (keys "<id>.<name>" of SolverOptions::backend).
  virtual std::vector<std::string> OptionNames() const { return {}; }

  SolveResult Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                    const SolverOptions& options, const WarmStart* warm_start = nullptr) const;
  // The same into *result (not aliasing *warm_start), whose storage is reused when the backend
  // rewrites every field it reports on every solve (RewritesResult); otherwise *result starts
  // afresh. With alddp, solves of problems whose structure and models stay (a closed loop
  // updating one problem in place) allocate nothing once warm (issue #16).
  void Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
             const SolverOptions& options, const WarmStart* warm_start, SolveResult* result) const;

 protected:
  // True when DoSolve writes, on each of its returns, every field of the SolveResult that it
  // writes on any (so that a reused result keeps nothing of an earlier solve).
  virtual bool RewritesResult() const { return false; }
  // Fill status, message, us, iterations, stationarity, warm_start, details. `initial_us` is
  // already checked and clipped into the bounds; warm_start is null unless it fits.
  virtual void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                       const SolverOptions& options, const WarmStart* warm_start,
                       SolveResult* result) const = 0;

 private:
  mutable std::mutex mutex_;  // one Solve at a time per object (backends keep set-up state)
  // The evaluation buffers of the metrics (the returned controls rolled out through the
  // problem), kept for the next problem with the same models (solver.cc).
  struct Metrics;
  void Measure(const StagewiseProblem& problem, const SolverOptions& options, Metrics& m,
               SolveResult* result) const;
  std::unique_ptr<Metrics> metrics_;
};

// Every backend id this build knows, in a stable order: alddp, ipopt, ipopt-ss, ceres, nlopt.
std::vector<std::string> SolverIds();
// Throws std::invalid_argument listing the known ids when `id` is unknown.
std::unique_ptr<Solver> MakeSolver(const std::string& id);
// Throws std::invalid_argument when a key of options.backend names an unknown backend (listing
// the known ids) or an option its backend does not have (listing that backend's options).
void CheckBackendOptions(const SolverOptions& options);

}  // namespace spatialchain
