// `nlopt` backend: NLopt's SLSQP on the condensed (single-shooting) problem.
//
// Variables are the stacked controls (box = control bounds), scaled by the square root of the
// Gauss-Newton diagonal at the start ("nlopt.scaling"); the objective is the problem's cost
// with its condensed gradient, the inequality rows one vector constraint
// (add_inequality_mconstraint) with the condensed constraint Jacobian. Stopping: ftol_rel =
// cost_change_tolerance, xtol_rel ("nlopt.xtol_rel", 1e-10), maxeval = max_iterations (NLopt
// counts evaluations), maxtime = time_limit_s. SLSQP returns no multipliers: the reported
// stationarity and the warm start's multipliers are least-squares estimates at the final point.
// Options: nlopt.xtol_rel, nlopt.ftol_abs, nlopt.scaling (gauss-newton | none).
// Kept across solves: the nlopt::opt object while the number of controls stays (every setting,
// the objective and the constraint are set again each solve; NLopt keeps no other state).
#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/QR>
#include <nlopt.hpp>

#include "backend_options.h"
#include "backends.h"
#include "eval_profile.h"
#include "nlopt_problem.h"

namespace spatialchain::internal {
namespace {

const char* const kKnownOptions[] = {"xtol_rel", "ftol_abs", "scaling"};

struct NloptSettings {
  double xtol_rel = 1e-10;
  double ftol_abs = 0.0;  // 0 = off
  bool scale = true;      // "gauss-newton" (default) or "none", see DoSolve
};

NloptSettings ParseSettings(const SolverOptions& options) {
  RejectUnknownOptions(options, "nlopt", kKnownOptions);
  NloptSettings s;
  auto non_negative = [&](const char* name, double fallback) {
    return FiniteNumberOption(options, "nlopt", name, fallback, 0.0, true);
  };
  s.xtol_rel = non_negative("xtol_rel", s.xtol_rel);
  s.ftol_abs = non_negative("ftol_abs", s.ftol_abs);
  const std::string scaling =
      options.BackendOption("nlopt", "scaling", std::string("gauss-newton"));
  if (scaling != "gauss-newton" && scaling != "none") {
    throw std::invalid_argument("option 'nlopt.scaling': expected gauss-newton or none, got '" +
                                scaling + "'");
  }
  s.scale = scaling == "gauss-newton";
  return s;
}

// First-order optimality at (u, multipliers estimated from the active rows).
struct KktEstimate {
  Eigen::VectorXd constraint_multipliers, bound_multipliers;
  double stationarity = 0.0;
};

KktEstimate EstimateKkt(const StagewiseProblem& problem, const ProblemData& data,
                        const Eigen::VectorXd& u, double activity_tol) {
  const Eigen::VectorXd lo = problem.StackedLowerBounds(), hi = problem.StackedUpperBounds();
  const int nu = static_cast<int>(u.size()), nc = problem.nc_total();
  std::vector<int> free_vars, active_rows;
  for (int j = 0; j < nu; ++j) {
    const double tol = 1e-9 * std::max(1.0, std::abs(u[j]));
    if (u[j] > lo[j] + tol && u[j] < hi[j] - tol) free_vars.push_back(j);
  }
  for (int i = 0; i < nc; ++i) {
    if (data.constraints[i] >= -activity_tol) active_rows.push_back(i);
  }
  KktEstimate kkt;
  kkt.constraint_multipliers = Eigen::VectorXd::Zero(nc);
  if (!active_rows.empty() && !free_vars.empty()) {
    // min_λ ‖g_F + J_{A,F}ᵀ λ‖ over the free variables, then λ ≥ 0.
    Eigen::MatrixXd a(free_vars.size(), active_rows.size());
    Eigen::VectorXd b(free_vars.size());
    for (std::size_t r = 0; r < free_vars.size(); ++r) {
      b[r] = -data.gradient[free_vars[r]];
      for (std::size_t c = 0; c < active_rows.size(); ++c) {
        a(r, c) = data.constraint_jacobian(active_rows[c], free_vars[r]);
      }
    }
    const Eigen::VectorXd lambda_a = a.completeOrthogonalDecomposition().solve(b);
    for (std::size_t c = 0; c < active_rows.size(); ++c) {
      kkt.constraint_multipliers[active_rows[c]] = std::max(0.0, lambda_a[c]);
    }
  }
  Eigen::VectorXd g = data.gradient;
  if (nc > 0) g.noalias() += data.constraint_jacobian.transpose() * kkt.constraint_multipliers;
  const Eigen::VectorXd projected = (u - g).cwiseMax(lo).cwiseMin(hi);
  kkt.stationarity = nu == 0 ? 0.0 : (u - projected).cwiseAbs().maxCoeff();
  kkt.bound_multipliers = Eigen::VectorXd::Zero(nu);
  for (int j = 0; j < nu; ++j) {
    const double tol = 1e-9 * std::max(1.0, std::abs(u[j]));
    if ((u[j] >= hi[j] - tol && g[j] < 0.0) || (u[j] <= lo[j] + tol && g[j] > 0.0)) {
      kkt.bound_multipliers[j] = -g[j];
    }
  }
  return kkt;
}

const char* ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::FAILURE:
      return "FAILURE";
    case nlopt::INVALID_ARGS:
      return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    default:
      return "UNKNOWN";
  }
}

class NloptSolver final : public Solver {
 public:
  std::string id() const override { return "nlopt"; }
  std::vector<std::string> OptionNames() const override {
    return std::vector<std::string>(std::begin(kKnownOptions), std::end(kKnownOptions));
  }

  bool Supports(const StagewiseProblem& problem, std::string* why) const override {
    if (problem.nu_total() == 0) {
      if (why) *why = "nlopt: the problem has no controls to optimise";
      return false;
    }
    return true;
  }

 protected:
  void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
               const SolverOptions& options, const WarmStart* warm,
               SolveResult* result) const override {
    const NloptSettings settings = ParseSettings(options);
    const int nu = problem.nu_total(), nc = problem.nc_total();
    const Eigen::VectorXd lo = problem.StackedLowerBounds(), hi = problem.StackedUpperBounds();
    const Eigen::VectorXd u0 =
        warm ? Eigen::VectorXd(warm->us.cwiseMax(lo).cwiseMin(hi)) : initial_us;

    // SLSQP starts its BFGS model at the identity: in the scaled variables (see
    // nlopt_problem.h) that model is the right size in every direction; without it SLSQP
    // stalls on problems whose curvature spans several decades (effort-only directions next to
    // pose targets).
    ScaledCondensedProblem scaled(
        problem, settings.scale ? ScaledCondensedProblem::GaussNewtonScaling(problem, u0)
                                : Eigen::VectorXd::Ones(nu));
    const Eigen::VectorXd& scale = scaled.scale();
    const Eigen::VectorXd y_lo = lo.cwiseProduct(scale), y_hi = hi.cwiseProduct(scale);

    if (!opt_ || static_cast<int>(opt_->get_dimension()) != nu) {
      opt_ = std::make_unique<nlopt::opt>(nlopt::LD_SLSQP, static_cast<unsigned>(nu));
      ++builds_;
    } else {
      opt_->remove_inequality_constraints();
      ++reuses_;
    }
    nlopt::opt& opt = *opt_;
    // NLopt takes ±HUGE_VAL as "no bound", which is what ±infinity is.
    opt.set_lower_bounds(std::vector<double>(y_lo.data(), y_lo.data() + nu));
    opt.set_upper_bounds(std::vector<double>(y_hi.data(), y_hi.data() + nu));
    opt.set_min_objective(ScaledCondensedProblem::Objective, &scaled);
    if (nc > 0) {
      // NLopt's SLSQP returns the lowest-cost point among those it deems feasible within this
      // tolerance, and only tests cost change / step there. With our tolerance it returns
      // slightly infeasible points short of the optimum (a lower cost bought with violation);
      // a thousandth of it makes "best feasible" mean "on the constraints" (SLSQP drives the
      // violation to ~1e-12 near the solution).
      opt.add_inequality_mconstraint(ScaledCondensedProblem::Constraints, &scaled,
                                     std::vector<double>(nc, 1e-3 * options.constraint_tolerance));
    }
    opt.set_ftol_rel(options.cost_change_tolerance);
    opt.set_ftol_abs(settings.ftol_abs);  // 0 = off
    opt.set_xtol_rel(settings.xtol_rel);
    // NLopt counts objective evaluations, not SLSQP iterations.
    opt.set_maxeval(options.max_iterations);
    opt.set_maxtime(options.time_limit_s);  // 0 = no limit

    const Eigen::VectorXd y0 = u0.cwiseProduct(scale).cwiseMax(y_lo).cwiseMin(y_hi);
    std::vector<double> x(y0.data(), y0.data() + nu);
    nlopt::result code = nlopt::FAILURE;
    std::string error;
    try {
      double f = 0.0;
      code = opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      code = nlopt::ROUNDOFF_LIMITED;
    } catch (const nlopt::forced_stop&) {
      code = nlopt::FORCED_STOP;
    } catch (const std::invalid_argument& e) {
      code = nlopt::INVALID_ARGS;
      error = e.what();
    } catch (const std::bad_alloc&) {
      code = nlopt::OUT_OF_MEMORY;
    } catch (const std::runtime_error& e) {
      code = nlopt::FAILURE;
      error = e.what();
    }
    // Measures at the returned point (SLSQP returns the best point it found).
    const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(x.data(), nu)
                                  .cwiseQuotient(scale)
                                  .cwiseMax(lo)
                                  .cwiseMin(hi);
    ProblemData data = CreateProblemData(problem);
    {
      EvalScope scope(true, true);
      spatialchain::Evaluate(problem, u, &data, true, true);
    }
    const double violation = nc > 0 ? std::max(0.0, data.constraints.maxCoeff()) : 0.0;
    const KktEstimate kkt =
        EstimateKkt(problem, data, u, std::max(1e-7, 10.0 * options.constraint_tolerance));
    const bool feasible = violation <= options.constraint_tolerance;

    std::ostringstream msg;
    msg << "NLopt SLSQP: " << ResultName(code);
    switch (code) {
      case nlopt::SUCCESS:
      case nlopt::STOPVAL_REACHED:
      case nlopt::FTOL_REACHED:
      case nlopt::XTOL_REACHED:
        if (feasible) {
          result->status = SolveStatus::kSolved;
        } else {
          result->status = SolveStatus::kInfeasible;
          msg << "; converged to a point violating the constraints by " << violation;
        }
        break;
      case nlopt::MAXEVAL_REACHED:
        result->status = SolveStatus::kIterationLimit;
        msg << " (max_iterations counts objective evaluations)";
        break;
      case nlopt::MAXTIME_REACHED:
        result->status = SolveStatus::kTimeLimit;
        break;
      case nlopt::ROUNDOFF_LIMITED:
        // SLSQP reports this when its line search or QP can make no more progress; at a KKT
        // point it is success in all but name.
        if (feasible && kkt.stationarity <= options.stationarity_tolerance) {
          result->status = SolveStatus::kSolved;
          msg << "; accepted: the point meets the constraint and stationarity tolerances";
        } else if (!feasible) {
          result->status = SolveStatus::kInfeasible;
          msg << "; stopped at a point violating the constraints by " << violation
              << " (the linearised constraints may be incompatible: locally infeasible)";
        } else {
          result->status = SolveStatus::kNumericalFailure;
          msg << "; rounding errors stopped progress at stationarity " << kkt.stationarity;
        }
        break;
      case nlopt::INVALID_ARGS:
        result->status = SolveStatus::kInvalidInput;
        msg << ": " << error;
        break;
      case nlopt::FAILURE:
        // SLSQP's "inequality constraints incompatible" ends here.
        if (!error.empty()) msg << ": " << error;
        if (!feasible) {
          result->status = SolveStatus::kInfeasible;
          msg << "; stopped at a point violating the constraints by " << violation
              << " (linearised constraints incompatible: locally infeasible)";
        } else {
          result->status = SolveStatus::kNumericalFailure;
        }
        break;
      default:
        result->status = SolveStatus::kNumericalFailure;
        if (!error.empty()) msg << ": " << error;
        break;
    }
    result->message = msg.str();
    result->us = u;
    result->iterations = opt.get_numevals();
    result->stationarity = kkt.stationarity;
    result->details["nlopt_result"] = static_cast<double>(code);
    result->details["model_evaluations"] = scaled.evaluations();
    result->details["nlopt_opt_builds"] = builds_;
    result->details["nlopt_opt_reuses"] = reuses_;
    // `scaled` dies here: the objective is set again before the next optimize.
    opt.remove_inequality_constraints();
    WarmStart& ws = result->warm_start;
    ws.us = u;
    ws.constraint_multipliers = kkt.constraint_multipliers;
    ws.bound_multipliers = kkt.bound_multipliers;
  }

 private:
  // Solve() holds the object's mutex.
  mutable std::unique_ptr<nlopt::opt> opt_;
  mutable int builds_ = 0, reuses_ = 0;
};

}  // namespace

std::unique_ptr<Solver> MakeNloptSolver() { return std::make_unique<NloptSolver>(); }

}  // namespace spatialchain::internal
