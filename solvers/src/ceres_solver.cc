// `ceres` backend: Ceres least squares on the condensed (single-shooting) problem.
//
// Residuals are the problem's residuals as they are (scaled, see ceres_residuals.h); the
// controls are one parameter block and the control bounds are Ceres parameter bounds.
// Inequality constraints c ≤ 0 go through an augmented-Lagrangian outer loop over penalty
// residuals sqrt(ρ) max(0, c + λ/ρ): after each converged inner solve λ ← max(0, λ + ρ c), and
// ρ grows tenfold when the violation did not shrink to a quarter. Around Ceres' projected LM
// an active-set layer pins the bounds the Lagrangian gradient pushes against (see DoSolve).
// Solved when an inner solve converged at the common tolerances (Ceres' relative cost change
// ≤ cost_change_tolerance or projected gradient ≤ stationarity_tolerance / 10), the pinned set
// is stable, and ‖max(c, −λ/ρ)‖∞ (violation and complementarity) ≤ constraint_tolerance / 10.
//
// Kept across solves: the ceres::Problem with its one parameter block (a buffer the object
// owns) and its one residual block, while the number of controls and residual rows stay; only
// the bounds and the pinned-bound manifold are reset. The condensed least-squares evaluator is
// rebuilt per solve, since it holds the problem's model data (a few allocations). Ceres itself
// runs its preprocessor (program, evaluator, linear solver) inside every ceres::Solve call:
// its API offers no way to keep that between calls, so each AL round pays it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "backend_options.h"
#include "backends.h"
#include "ceres_residuals.h"
#include "eval_profile.h"

namespace spatialchain::internal {
namespace {

const char* const kKnownOptions[] = {"linear_solver", "penalty_initial", "penalty_factor",
                                     "penalty_max", "max_outer_iterations"};

struct CeresSettings {
  ceres::LinearSolverType linear_solver = ceres::DENSE_QR;
  double penalty_initial = 10.0;
  double penalty_factor = 10.0;
  double penalty_max = 1e9;
  int max_outer_iterations = 50;  // augmented-Lagrangian and active-bound rounds
};

CeresSettings ParseSettings(const SolverOptions& options) {
  const std::string id = "ceres";
  RejectUnknownOptions(options, id, kKnownOptions);
  CeresSettings s;
  const std::string ls = options.BackendOption(id, "linear_solver", std::string("dense_qr"));
  if (ls == "dense_qr") {
    s.linear_solver = ceres::DENSE_QR;
  } else if (ls == "dense_normal_cholesky") {
    s.linear_solver = ceres::DENSE_NORMAL_CHOLESKY;
  } else {
    throw std::invalid_argument(
        "option 'ceres.linear_solver': expected dense_qr or "
        "dense_normal_cholesky, got '" +
        ls + "'");
  }
  auto number = [&](const char* name, double fallback, double min_exclusive) {
    return FiniteNumberOption(options, id, name, fallback, min_exclusive, false);
  };
  s.penalty_initial = number("penalty_initial", s.penalty_initial, 0.0);
  s.penalty_factor = number("penalty_factor", s.penalty_factor, 1.0);
  s.penalty_max = number("penalty_max", s.penalty_max, 0.0);
  if (s.penalty_max < s.penalty_initial) {
    throw std::invalid_argument("option 'ceres.penalty_max' must be >= ceres.penalty_initial");
  }
  const double outer = number("max_outer_iterations", s.max_outer_iterations, 0.0);
  if (outer != std::floor(outer)) {
    throw std::invalid_argument("option 'ceres.max_outer_iterations': expected an integer >= 1");
  }
  s.max_outer_iterations = static_cast<int>(outer);
  return s;
}

// Ceres' view of CondensedLeastSquares at the current multipliers and penalty.
class CondensedCost final : public ceres::CostFunction {
 public:
  CondensedCost(int num_rows, int num_controls) {
    set_num_residuals(num_rows);
    mutable_parameter_block_sizes()->push_back(num_controls);
  }
  // The evaluator and AL state of the next solve (sizes as at construction).
  void Bind(CondensedLeastSquares* ls, const Eigen::VectorXd* lambda, const double* rho) {
    ls_ = ls;
    lambda_ = lambda;
    rho_ = rho;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double* jac = jacobians != nullptr ? jacobians[0] : nullptr;
    return ls_->Evaluate(parameters[0], *lambda_, *rho_, residuals, jac);
  }

 private:
  CondensedLeastSquares* ls_ = nullptr;
  const Eigen::VectorXd* lambda_ = nullptr;
  const double* rho_ = nullptr;
};

// The Ceres objects one solver object keeps (see the file comment).
struct CeresState {
  int num_rows = -1, num_controls = -1;
  Eigen::VectorXd u;  // the parameter block; never reallocated while `problem` lives
  std::unique_ptr<CondensedCost> cost;
  std::unique_ptr<ceres::Problem> problem;
  // Manifolds that pin active bounds (the problem does not own them), kept until the next
  // Prepare has detached them.
  std::vector<std::unique_ptr<ceres::Manifold>> manifolds;
  int builds = 0, reuses = 0;

  // Ready for a problem with these sizes and bounds, parameter block = u.
  void Prepare(int rows, int nu, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    if (problem && rows == num_rows && nu == num_controls) {
      ++reuses;
      problem->SetManifold(u.data(), nullptr);
      manifolds.clear();
    } else {
      ++builds;
      problem.reset();
      manifolds.clear();
      num_rows = rows;
      num_controls = nu;
      u = Eigen::VectorXd::Zero(nu);
      cost = std::make_unique<CondensedCost>(rows, nu);
      ceres::Problem::Options po;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      problem = std::make_unique<ceres::Problem>(po);
      problem->AddResidualBlock(cost.get(), nullptr, u.data());
    }
    constexpr double kNone = std::numeric_limits<double>::max();  // Ceres' "no bound"
    for (int i = 0; i < nu; ++i) {
      problem->SetParameterLowerBound(u.data(), i, std::isfinite(lo[i]) ? lo[i] : -kNone);
      problem->SetParameterUpperBound(u.data(), i, std::isfinite(hi[i]) ? hi[i] : kNone);
    }
  }
};

// Stops an inner solve when a variable reaches a bound it was not on at the start.
class BoundHitCallback final : public ceres::IterationCallback {
 public:
  BoundHitCallback(const Eigen::VectorXd* u, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi)
      : u_(u), lo_(lo), hi_(hi), at_start_(u->size(), false) {}

  void Start() {
    for (int i = 0; i < u_->size(); ++i) at_start_[i] = AtBound(i);
  }

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration == 0 || !s.step_is_successful) return ceres::SOLVER_CONTINUE;
    for (int i = 0; i < u_->size(); ++i) {
      if (!at_start_[i] && AtBound(i)) return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  bool AtBound(int i) const {
    const double v = (*u_)[i];
    return v <= lo_[i] + 1e-9 * std::max(1.0, std::abs(lo_[i])) ||
           v >= hi_[i] - 1e-9 * std::max(1.0, std::abs(hi_[i]));
  }

  const Eigen::VectorXd* u_;
  const Eigen::VectorXd& lo_;
  const Eigen::VectorXd& hi_;
  std::vector<bool> at_start_;
};

// ‖u − Π_box(u − g)‖∞: the first-order optimality measure of a box-constrained problem.
double ProjectedGradientNorm(const Eigen::VectorXd& u, const Eigen::VectorXd& g,
                             const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  const Eigen::VectorXd projected = (u - g).cwiseMax(lo).cwiseMin(hi);
  return u.size() == 0 ? 0.0 : (u - projected).cwiseAbs().maxCoeff();
}

// Bound multipliers (+ upper active, − lower active) from the Lagrangian gradient g.
Eigen::VectorXd BoundMultipliers(const Eigen::VectorXd& u, const Eigen::VectorXd& g,
                                 const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(u.size());
  for (int i = 0; i < u.size(); ++i) {
    const double tol = 1e-9 * std::max(1.0, std::abs(u[i]));
    if (u[i] >= hi[i] - tol && g[i] < 0.0) mu[i] = -g[i];
    if (u[i] <= lo[i] + tol && g[i] > 0.0) mu[i] = -g[i];
  }
  return mu;
}

class CeresSolver final : public Solver {
 public:
  std::string id() const override { return "ceres"; }
  std::vector<std::string> OptionNames() const override {
    return std::vector<std::string>(std::begin(kKnownOptions), std::end(kKnownOptions));
  }

  bool Supports(const StagewiseProblem& problem, std::string* why) const override {
    if (problem.nu_total() == 0) {
      if (why) *why = "ceres: the problem has no controls to optimise";
      return false;
    }
    int rows = problem.nc_total();
    for (int k = 0; k < problem.num_stages(); ++k) {
      for (const auto& t : problem.stage(k).costs) rows += t.residual->nr();
    }
    for (const auto& t : problem.terminal().costs) rows += t.residual->nr();
    if (!CondensedLeastSquares::ScalarCostsBounded(problem, why)) return false;
    for (int k = 0; k <= problem.num_stages(); ++k) {
      rows += static_cast<int>(problem.scalar_costs(k).size());
    }
    if (rows == 0) {
      if (why) *why = "ceres: the problem has neither cost residuals nor constraints to minimise";
      return false;
    }
    return true;
  }

 protected:
  void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
               const SolverOptions& options, const WarmStart* warm,
               SolveResult* result) const override {
    const CeresSettings settings = ParseSettings(options);
    const auto t_start = std::chrono::steady_clock::now();
    const int nc = problem.nc_total(), nu = problem.nu_total();
    const Eigen::VectorXd lo = problem.StackedLowerBounds(), hi = problem.StackedUpperBounds();
    CondensedLeastSquares ls(problem);
    if (!state_) state_ = std::make_unique<CeresState>();
    state_->Prepare(ls.num_rows(), nu, lo, hi);
    Eigen::VectorXd& u = state_->u;
    u = warm ? Eigen::VectorXd(warm->us.cwiseMax(lo).cwiseMin(hi)) : initial_us;
    Eigen::VectorXd lambda = Eigen::VectorXd::Zero(nc);
    if (warm && warm->constraint_multipliers.size() == nc) {
      lambda = warm->constraint_multipliers.cwiseMax(0.0);
    }
    double rho = settings.penalty_initial;

    ProblemData& data = ls.data();
    state_->cost->Bind(&ls, &lambda, &rho);
    ceres::Problem& cp = *state_->problem;
    std::vector<std::unique_ptr<ceres::Manifold>>& manifolds = state_->manifolds;

    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = settings.linear_solver;
    so.logging_type = options.verbosity >= 2 ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
    so.minimizer_progress_to_stdout = options.verbosity >= 2;
    so.num_threads = 1;
    so.function_tolerance = options.cost_change_tolerance;
    // The final inner solve a little tighter than the outer test, so that the multiplier
    // estimates are not polluted by inner inexactness.
    const double final_gradient_tol = 0.1 * options.stationarity_tolerance;
    so.gradient_tolerance = final_gradient_tol;
    so.parameter_tolerance = 1e-12;

    // Ceres handles bounds by projecting LM steps, which stalls when bounds are active (the
    // step of the free variables is computed as if the blocked ones moved). An inner solve is
    // therefore stopped as soon as a variable reaches a new bound, and between inner solves
    // the bounds that the Lagrangian gradient pushes against are pinned with a SubsetManifold
    // (released when the gradient turns): each inner solve is then an LM in the free
    // variables, an active-set method around Ceres.
    std::vector<int> held;
    BoundHitCallback bound_hits(&u, lo, hi);
    so.update_state_every_iteration = true;
    so.callbacks.push_back(&bound_hits);
    auto at_lower = [&](int i) { return u[i] <= lo[i] + 1e-9 * std::max(1.0, std::abs(lo[i])); };
    auto at_upper = [&](int i) { return u[i] >= hi[i] - 1e-9 * std::max(1.0, std::abs(hi[i])); };

    int iterations = 0, outer = 0, stalled = 0;
    double last_feas = std::numeric_limits<double>::infinity();
    double prev_violation = std::numeric_limits<double>::infinity();
    double violation = 0.0, stationarity = -1.0, relative_change = 0.0;
    Eigen::VectorXd lambda_new = lambda, grad_l(nu);
    SolveStatus status = SolveStatus::kNumericalFailure;
    std::string message;
    ceres::Solver::Summary summary;
    for (outer = 1;; ++outer) {
      // With every variable pinned there is nothing to solve: a converged, tight round.
      bool inner_converged = true, at_limit = false, tight_round = true;
      if (static_cast<int>(held.size()) < nu) {
        so.max_num_iterations = std::max(1, options.max_iterations - iterations);
        if (options.time_limit_s > 0.0) {
          const double used =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
          so.max_solver_time_in_seconds = std::max(1e-6, options.time_limit_s - used);
        }
        // Inexact inner solves (a looser projected-gradient test) while the multipliers are
        // still far off; the full stationarity tolerance once the violation is small.
        so.gradient_tolerance = nc > 0
                                    ? std::max(final_gradient_tol, std::min(1e-3, 0.1 * last_feas))
                                    : final_gradient_tol;
        tight_round = so.gradient_tolerance <= final_gradient_tol;
        std::string why;
        if (!so.IsValid(&why)) throw std::logic_error("ceres options: " + why);
        bound_hits.Start();
        ceres::Solve(so, &cp, &summary);
        iterations += static_cast<int>(summary.iterations.size()) - 1;  // entry 0 = start
        if (summary.termination_type == ceres::FAILURE ||
            summary.termination_type == ceres::USER_FAILURE) {
          status = SolveStatus::kNumericalFailure;
          message = "Ceres failed: " + summary.message;
          break;
        }
        // USER_SUCCESS = stopped by BoundHitCallback: neither converged nor at a limit.
        inner_converged = summary.termination_type == ceres::CONVERGENCE;
        at_limit = summary.termination_type == ceres::NO_CONVERGENCE;
        relative_change = std::abs(summary.initial_cost - summary.final_cost) /
                          std::max(summary.final_cost, 1e-300);
      }
      for (int i = 0; i < nu; ++i) {  // snap to a bound it is numerically on
        if (at_lower(i)) u[i] = lo[i];
        if (at_upper(i)) u[i] = hi[i];
      }
      // Outer-loop measures at the inner solution (condensed derivatives for stationarity).
      {
        EvalScope scope(true, true);
        spatialchain::Evaluate(problem, u, &data, true, true);
      }
      const Eigen::VectorXd& c = data.constraints;
      violation = nc > 0 ? std::max(0.0, c.maxCoeff()) : 0.0;
      double feas_compl = 0.0;  // ‖max(c, −λ/ρ)‖∞: violation and complementarity in one
      for (int i = 0; i < nc; ++i) {
        feas_compl = std::max(feas_compl, std::abs(std::max(c[i], -lambda[i] / rho)));
      }
      lambda_new = (lambda + rho * c).cwiseMax(0.0);
      grad_l = data.gradient;
      if (nc > 0) grad_l.noalias() += data.constraint_jacobian.transpose() * lambda_new;
      stationarity = ProjectedGradientNorm(u, grad_l, lo, hi);
      std::vector<int> new_held;
      for (int i = 0; i < nu; ++i) {
        if ((at_lower(i) && grad_l[i] > 0.0) || (at_upper(i) && grad_l[i] < 0.0)) {
          new_held.push_back(i);
        }
      }
      const bool held_changed = new_held != held;
      if (options.verbosity >= 1) {
        std::fprintf(stderr,
                     "ceres round %d: %d LM iterations (%s), violation %.3e, |max(c,-l/r)| "
                     "%.3e, rho %.1e, stationarity %.3e, pinned %zu -> %zu, gtol %.1e\n",
                     outer, static_cast<int>(summary.iterations.size()) - 1,
                     inner_converged ? "converged" : "not converged", violation, feas_compl, rho,
                     stationarity, held.size(), new_held.size(), so.gradient_tolerance);
        std::fprintf(stderr, "   %s\n", summary.message.c_str());
      }
      // A round stopped by a bound hit only updates the pinned set; multipliers and penalty
      // move after inner solves that converged (or hit no new bound).
      const bool interrupted = !inner_converged && !at_limit;
      if (!interrupted) {
        lambda = lambda_new;
        last_feas = feas_compl;
      }
      // A tenth of the tolerance: the cost error of an AL solution grows with λ · violation.
      if (inner_converged && tight_round && !held_changed &&
          feas_compl <= 0.1 * options.constraint_tolerance) {
        status = SolveStatus::kSolved;
        message = outer == 1 && static_cast<int>(held.size()) < nu
                      ? "Ceres: " + summary.message
                      : "Ceres (augmented Lagrangian / active bounds, " + std::to_string(outer) +
                            " rounds): " + summary.message;
        break;
      }
      if (at_limit) {
        const bool timed_out =
            options.time_limit_s > 0.0 && summary.message.find("time") != std::string::npos;
        status = timed_out ? SolveStatus::kTimeLimit : SolveStatus::kIterationLimit;
        message = "Ceres stopped at the " + std::string(timed_out ? "time" : "iteration") +
                  " limit (violation " + std::to_string(violation) + "): " + summary.message;
        break;
      }
      if (!interrupted && nc > 0) {
        // Infeasibility: twice in a row the violation fell by less than 10% although the
        // penalty grew tenfold in between (on a feasible problem it falls roughly with 1/ρ).
        stalled = violation > options.constraint_tolerance && violation > 0.9 * prev_violation
                      ? stalled + 1
                      : 0;
        if (stalled >= 2 || (rho >= settings.penalty_max && stalled > 0)) {
          status = SolveStatus::kInfeasible;
          message = "the constraint violation " + std::to_string(violation) +
                    " stopped decreasing while the penalty grew to " + std::to_string(rho) +
                    " (locally infeasible)";
          break;
        }
        // Penalty update: the violation must shrink to a quarter per round.
        if (violation > 0.25 * prev_violation) {
          rho = std::min(rho * settings.penalty_factor, settings.penalty_max);
        }
        prev_violation = violation;
      }
      if (outer >= settings.max_outer_iterations) {
        status = violation > options.constraint_tolerance ? SolveStatus::kInfeasible
                                                          : SolveStatus::kIterationLimit;
        message = "outer loop reached ceres.max_outer_iterations = " +
                  std::to_string(settings.max_outer_iterations) + " (violation " +
                  std::to_string(violation) + ")";
        break;
      }
      if (held_changed) {
        held = std::move(new_held);
        if (held.empty() || static_cast<int>(held.size()) == nu) {
          cp.SetManifold(u.data(), nullptr);
        } else {
          manifolds.push_back(std::make_unique<ceres::SubsetManifold>(nu, held));
          cp.SetManifold(u.data(), manifolds.back().get());
        }
      }
    }

    state_->cost->Bind(nullptr, nullptr, nullptr);  // ls, lambda and rho die here
    result->details["ceres_problem_builds"] = state_->builds;
    result->details["ceres_problem_reuses"] = state_->reuses;
    result->status = status;
    result->message = message;
    result->us = u;
    result->iterations = iterations;
    result->stationarity = stationarity;
    result->details["outer_iterations"] = outer;
    result->details["pinned_bounds"] = static_cast<double>(held.size());
    result->details["penalty"] = rho;
    result->details["last_relative_cost_change"] = relative_change;
    result->details["al_violation"] = violation;
    WarmStart& ws = result->warm_start;
    ws.us = u;
    ws.constraint_multipliers = lambda;
    ws.bound_multipliers = BoundMultipliers(u, grad_l, lo, hi);
    ws.scalars["ceres.penalty"] = rho;
  }

 private:
  mutable std::unique_ptr<CeresState> state_;  // Solve() holds the object's mutex
};

}  // namespace

std::unique_ptr<Solver> MakeCeresSolver() { return std::make_unique<CeresSolver>(); }

}  // namespace spatialchain::internal
