#include "spatialchain/solvers/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "backends.h"
#include "eval_profile.h"

namespace spatialchain {

namespace internal {
EvalProfile*& ActiveEvalProfile() {
  thread_local EvalProfile* active = nullptr;
  return active;
}
}  // namespace internal

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kIterationLimit:
      return "iteration_limit";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kNumericalFailure:
      return "numerical_failure";
    case SolveStatus::kUnsupported:
      return "unsupported";
    case SolveStatus::kInvalidInput:
      return "invalid_input";
    case SolveStatus::kUnavailable:
      return "unavailable";
  }
  return "?";
}

bool SolverOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(constraint_tolerance > 0.0)) return fail("constraint_tolerance must be > 0");
  if (!(stationarity_tolerance > 0.0)) return fail("stationarity_tolerance must be > 0");
  if (!(cost_change_tolerance >= 0.0)) return fail("cost_change_tolerance must be >= 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(time_limit_s >= 0.0)) return fail("time_limit_s must be >= 0 (0 = no limit)");
  if (verbosity < 0 || verbosity > 2) return fail("verbosity must be 0, 1 or 2");
  for (const auto& [key, value] : backend) {
    if (key.find('.') == std::string::npos) {
      return fail("backend option '" + key + "' must be written '<backend>.<name>'");
    }
  }
  return true;
}

std::string SolverOptions::BackendOption(const std::string& id, const std::string& name,
                                         const std::string& fallback) const {
  auto it = backend.find(id + "." + name);
  return it == backend.end() ? fallback : it->second;
}

double SolverOptions::BackendOption(const std::string& id, const std::string& name,
                                    double fallback) const {
  auto it = backend.find(id + "." + name);
  if (it == backend.end()) return fallback;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument("backend option '" + it->first + "' = '" + it->second +
                                "' is not a number");
  }
}

std::string SolveResult::BriefReport() const {
  std::ostringstream os;
  os << solver_id << ": " << ToString(status) << ", cost " << cost << ", max violation "
     << max_violation << ", " << iterations << " iterations, " << solve_time_s * 1e6 << " us";
  if (!message.empty()) os << " (" << message << ")";
  return os.str();
}

std::string SolveResult::FullReport() const {
  std::ostringstream os;
  os << "solver          " << solver_id << "\n"
     << "status          " << ToString(status) << "\n"
     << "message         " << message << "\n"
     << "cost            " << cost << "\n"
     << "max violation   " << max_violation << "\n"
     << "stationarity    " << stationarity << "\n"
     << "iterations      " << iterations << "\n"
     << "solve time [us] " << solve_time_s * 1e6 << "\n"
     << "evaluations     " << function_evaluations << " function, " << derivative_evaluations
     << " derivative\n";
  if (callback_time_s >= 0.0) os << "callbacks [us]  " << callback_time_s * 1e6 << "\n";
  os << "controls        " << us.transpose() << "\n";
  for (const auto& [k, v] : details) os << "  " << k << " = " << v << "\n";
  return os.str();
}

SolveResult Solver::Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                          const SolverOptions& options, const WarmStart* warm_start) const {
  SolveResult result;
  result.solver_id = id();
  std::string why;
  if (!available()) {
    result.status = SolveStatus::kUnavailable;
    result.message = "backend '" + id() + "' is not available in this build";
    return result;
  }
  if (!options.IsValid(&why)) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "options: " + why;
    return result;
  }
  if (initial_us.size() != problem.nu_total()) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "initial guess has " + std::to_string(initial_us.size()) +
                     " controls, expected " + std::to_string(problem.nu_total());
    return result;
  }
  if (!initial_us.allFinite()) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "initial guess contains NaN or infinity";
    return result;
  }
  if (!Supports(problem, &why)) {
    result.status = SolveStatus::kUnsupported;
    result.message = why;
    return result;
  }
  const Eigen::VectorXd lo = problem.StackedLowerBounds();
  const Eigen::VectorXd hi = problem.StackedUpperBounds();
  const Eigen::VectorXd guess = initial_us.cwiseMax(lo).cwiseMin(hi);
  const WarmStart* warm = nullptr;
  if (options.warm_start && warm_start && warm_start->us.size() == problem.nu_total()) {
    warm = warm_start;
  }

  std::unique_lock<std::mutex> lock(mutex_);
  internal::EvalProfile profile;
  profile.timed = options.profile;
  internal::EvalProfile*& active = internal::ActiveEvalProfile();
  internal::EvalProfile* const outer = active;  // a solve inside a callback of another
  active = &profile;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    DoSolve(problem, guess, options, warm, &result);
  } catch (const std::invalid_argument& e) {
    result.status = SolveStatus::kInvalidInput;
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = SolveStatus::kNumericalFailure;
    result.message = std::string("backend threw: ") + e.what();
  }
  const auto t1 = std::chrono::steady_clock::now();
  active = outer;
  lock.unlock();
  result.solve_time_s = std::chrono::duration<double>(t1 - t0).count();
  result.function_evaluations = profile.function_evaluations;
  result.derivative_evaluations = profile.derivative_evaluations;
  if (options.profile)
    result.callback_time_s = std::min(profile.callback_time_s, result.solve_time_s);

  // Same metrics for every backend: roll the returned controls out through the problem.
  if (result.us.size() != problem.nu_total() || !result.us.allFinite()) {
    if (result.status == SolveStatus::kSolved) {
      result.status = SolveStatus::kNumericalFailure;
      result.message = "backend returned no finite controls";
    }
    result.us = guess;
  }
  ProblemData data = CreateProblemData(problem);
  result.cost = Evaluate(problem, result.us, &data, false);
  result.xs = data.xs;
  const double bound_violation =
      std::max(0.0, std::max((lo - result.us).maxCoeff(), (result.us - hi).maxCoeff()));
  result.max_violation = std::max(MaxConstraintViolation(data), bound_violation);
  if (!std::isfinite(result.cost) && result.status == SolveStatus::kSolved) {
    result.status = SolveStatus::kNumericalFailure;
    result.message = "cost is not finite at the returned controls";
  }
  if (result.status == SolveStatus::kSolved &&
      result.max_violation > 10.0 * options.constraint_tolerance) {
    result.status = SolveStatus::kInfeasible;
    result.message = "backend reported success but the problem's own check finds violation " +
                     std::to_string(result.max_violation);
  }
  if (result.warm_start.us.size() == 0) result.warm_start.us = result.us;
  return result;
}

std::vector<std::string> SolverIds() { return {"alddp", "ipopt", "ipopt-ss", "ceres", "nlopt"}; }

namespace {
// Stands in for a backend that this build was configured without (its library was not found).
class UnavailableSolver final : public Solver {
 public:
  explicit UnavailableSolver(std::string id) : id_(std::move(id)) {}
  std::string id() const override { return id_; }
  bool available() const override { return false; }
  bool Supports(const StagewiseProblem&, std::string* why) const override {
    if (why)
      *why = "backend '" + id_ + "' was not built (its library was missing at configure time)";
    return false;
  }

 protected:
  void DoSolve(const StagewiseProblem&, const Eigen::VectorXd&, const SolverOptions&,
               const WarmStart*, SolveResult* result) const override {
    result->status = SolveStatus::kUnavailable;
  }

 private:
  std::string id_;
};
}  // namespace

void CheckBackendOptions(const SolverOptions& options) {
  const std::vector<std::string> ids = SolverIds();
  for (const auto& [key, value] : options.backend) {
    const std::size_t dot = key.find('.');
    const std::string id = key.substr(0, dot);
    if (dot == std::string::npos || std::find(ids.begin(), ids.end(), id) == ids.end()) {
      std::string known;
      for (const auto& s : ids) known += (known.empty() ? "" : ", ") + s;
      throw std::invalid_argument("backend option '" + key + "': expected <backend>.<name> with " +
                                  "backend one of " + known);
    }
    const std::vector<std::string> names = MakeSolver(id)->OptionNames();
    if (std::find(names.begin(), names.end(), key.substr(dot + 1)) == names.end()) {
      std::string known;
      for (const auto& s : names) known += (known.empty() ? "" : ", ") + id + "." + s;
      throw std::invalid_argument("unknown option '" + key + "' for backend '" + id +
                                  "' (known: " + (known.empty() ? "none" : known) + ")");
    }
  }
}

std::unique_ptr<Solver> MakeSolver(const std::string& id) {
#ifdef SC_WITH_ALDDP
  if (id == "alddp") return internal::MakeAlddpSolver();
#endif
#ifdef SC_WITH_IPOPT
  if (id == "ipopt") return internal::MakeIpoptSolver(false);
  if (id == "ipopt-ss") return internal::MakeIpoptSolver(true);
#endif
#ifdef SC_WITH_CERES
  if (id == "ceres") return internal::MakeCeresSolver();
#endif
#ifdef SC_WITH_NLOPT
  if (id == "nlopt") return internal::MakeNloptSolver();
#endif
  for (const auto& known_id : SolverIds()) {
    if (id == known_id) return std::make_unique<UnavailableSolver>(id);
  }
  std::string known;
  for (const auto& s : SolverIds()) known += (known.empty() ? "" : ", ") + s;
  throw std::invalid_argument("unknown backend '" + id + "' (known: " + known + ")");
}

}  // namespace spatialchain
