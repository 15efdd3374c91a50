#include "spatialchain/solvers/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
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
  if (backend.empty()) return fallback;  // no key to build (a control tick asks for many)
  auto it = backend.find(id + "." + name);
  return it == backend.end() ? fallback : it->second;
}

double SolverOptions::BackendOption(const std::string& id, const std::string& name,
                                    double fallback) const {
  if (backend.empty()) return fallback;  // no key to build (a control tick asks for many)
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

// The metrics' evaluation buffers: kept while the problem has the very same models (held, so
// that no other model can take an address meanwhile), since model data may be model-specific.
struct Solver::Metrics {
  std::vector<std::shared_ptr<const void>> models;
  std::optional<ProblemData> data;
  Eigen::VectorXd lo, hi, guess;

  ProblemData& For(const StagewiseProblem& p) {
    std::size_t i = 0;
    bool same = data.has_value();
    ForEachModel(p, [&](const std::shared_ptr<const void>& m) {
      same = same && i < models.size() && models[i].get() == m.get();
      ++i;
    });
    if (same && i == models.size()) return *data;
    models.clear();
    ForEachModel(p, [&](const std::shared_ptr<const void>& m) { models.push_back(m); });
    data.emplace(CreateProblemData(p));
    return *data;
  }
  // Every model in stage order, with a null after each group so that the same models grouped
  // differently do not match.
  template <class F>
  static void ForEachModel(const StagewiseProblem& p, F f) {
    const int n = p.num_stages();
    for (int k = 0; k <= n; ++k) {
      const auto& costs = k < n ? p.stage(k).costs : p.terminal().costs;
      const auto& cons = k < n ? p.stage(k).constraints : p.terminal().constraints;
      if (k < n) f(p.stage(k).dynamics);
      for (const auto& t : costs) f(t.residual);
      f(nullptr);
      for (const auto& c : cons) f(c);
      f(nullptr);
      for (const auto& c : p.scalar_costs(k)) f(c);
      f(nullptr);
    }
  }
};

Solver::Solver() : metrics_(std::make_unique<Metrics>()) {}
Solver::~Solver() = default;

SolveResult Solver::Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                          const SolverOptions& options, const WarmStart* warm_start) const {
  SolveResult result;
  Solve(problem, initial_us, options, warm_start, &result);
  return result;
}

namespace {

// The checks before a backend runs; false with *result set (afresh) when one fails.
bool CheckSolveInputs(const Solver& solver, const StagewiseProblem& problem,
                      const Eigen::VectorXd& initial_us, const SolverOptions& options,
                      SolveResult* result) {
  std::string why;
  auto fail = [&](SolveStatus status, std::string message) {
    *result = SolveResult{};
    result->solver_id = solver.id();
    result->status = status;
    result->message = std::move(message);
    return false;
  };
  if (!solver.available()) {
    return fail(SolveStatus::kUnavailable,
                "backend '" + solver.id() + "' is not available in this build");
  }
  if (!options.IsValid(&why)) return fail(SolveStatus::kInvalidInput, "options: " + why);
  if (initial_us.size() != problem.nu_total()) {
    return fail(SolveStatus::kInvalidInput,
                "initial guess has " + std::to_string(initial_us.size()) + " controls, expected " +
                    std::to_string(problem.nu_total()));
  }
  if (!initial_us.allFinite()) {
    return fail(SolveStatus::kInvalidInput, "initial guess contains NaN or infinity");
  }
  if (!solver.Supports(problem, &why)) return fail(SolveStatus::kUnsupported, why);
  return true;
}

// A reused result back to the defaults, keeping the storage of what the backend rewrites.
void ResetKeepingStorage(SolveResult* r) {
  r->status = SolveStatus::kNumericalFailure;
  r->message.clear();
  r->cost = r->max_violation = 0.0;
  r->stationarity = -1.0;
  r->iterations = 0;
  r->solve_time_s = 0.0;
  r->function_evaluations = r->derivative_evaluations = 0;
  r->callback_time_s = -1.0;
}

}  // namespace

void Solver::Solve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
                   const SolverOptions& options, const WarmStart* warm_start,
                   SolveResult* out) const {
  if (!CheckSolveInputs(*this, problem, initial_us, options, out)) return;
  SolveResult& result = *out;
  if (RewritesResult()) {
    ResetKeepingStorage(&result);
  } else {
    result = SolveResult{};
  }
  result.solver_id = id();
  const WarmStart* warm = nullptr;
  if (options.warm_start && warm_start && warm_start->us.size() == problem.nu_total()) {
    warm = warm_start;
  }

  std::lock_guard<std::mutex> lock(mutex_);  // the metrics' buffers too
  Metrics& m = *metrics_;
  problem.StackedBounds(&m.lo, &m.hi);
  m.guess = initial_us.cwiseMax(m.lo).cwiseMin(m.hi);
  internal::EvalProfile profile;
  profile.timed = options.profile;
  internal::EvalProfile*& active = internal::ActiveEvalProfile();
  internal::EvalProfile* const outer = active;  // a solve inside a callback of another
  active = &profile;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    DoSolve(problem, m.guess, options, warm, &result);
  } catch (const std::exception& e) {
    const bool invalid = dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
    if (RewritesResult()) {  // nothing of an earlier solve stays in a reused result
      result.us.resize(0);
      result.warm_start = WarmStart{};
      result.details.clear();
    }
    result.status = invalid ? SolveStatus::kInvalidInput : SolveStatus::kNumericalFailure;
    result.message = invalid ? std::string(e.what()) : std::string("backend threw: ") + e.what();
  }
  const auto t1 = std::chrono::steady_clock::now();
  active = outer;
  result.solve_time_s = std::chrono::duration<double>(t1 - t0).count();
  result.function_evaluations = profile.function_evaluations;
  result.derivative_evaluations = profile.derivative_evaluations;
  if (options.profile)
    result.callback_time_s = std::min(profile.callback_time_s, result.solve_time_s);
  Measure(problem, options, m, &result);
}

// Same metrics for every backend: the returned controls rolled out through the problem.
void Solver::Measure(const StagewiseProblem& problem, const SolverOptions& options, Metrics& m,
                     SolveResult* out) const {
  SolveResult& result = *out;
  if (result.us.size() != problem.nu_total() || !result.us.allFinite()) {
    if (result.status == SolveStatus::kSolved) {
      result.status = SolveStatus::kNumericalFailure;
      result.message = "backend returned no finite controls";
    }
    result.us = m.guess;
  }
  ProblemData& data = m.For(problem);
  result.cost = Evaluate(problem, result.us, &data, false);
  result.xs = data.xs;
  const double bound_violation =
      std::max(0.0, std::max((m.lo - result.us).maxCoeff(), (result.us - m.hi).maxCoeff()));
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
