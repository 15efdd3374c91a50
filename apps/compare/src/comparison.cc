#include "spatialchain/compare/comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "spatialchain/sim/statistics.h"

namespace spatialchain {

bool ComparisonOptions::IsValid(std::string* why) const {
  if (backends.empty()) {
    if (why) *why = "no backends given";
    return false;
  }
  if (repeats < 1) {
    if (why) *why = "repeats must be >= 1";
    return false;
  }
  for (const auto& id : backends) {
    const auto ids = SolverIds();
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
      std::string known;
      for (const auto& s : ids) known += (known.empty() ? "" : ", ") + s;
      if (why) *why = "unknown backend '" + id + "' (known: " + known + ")";
      return false;
    }
  }
  try {
    CheckBackendOptions(solver);
  } catch (const std::invalid_argument& e) {
    if (why) *why = e.what();
    return false;
  }
  return solver.IsValid(why);
}

ComparisonReport RunComparison(const std::vector<NamedProblem>& problems,
                               const ComparisonOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("comparison options: " + why);
  ComparisonReport report;
  report.problems = static_cast<int>(problems.size());
  std::vector<std::unique_ptr<Solver>> solvers;
  for (const auto& id : options.backends) solvers.push_back(MakeSolver(id));

  for (const auto& p : problems) {
    const std::size_t first = report.outcomes.size();
    double best = std::numeric_limits<double>::infinity();
    for (const auto& solver : solvers) {
      ProblemOutcome o;
      o.problem = p.name;
      o.backend = solver->id();
      std::vector<double> times, callbacks;
      for (int r = 0; r < options.repeats; ++r) {
        const SolveResult res =
            options.cold
                ? MakeSolver(solver->id())->Solve(*p.problem, p.initial_guess, options.solver)
                : solver->Solve(*p.problem, p.initial_guess, options.solver);
        times.push_back(res.solve_time_s * 1e6);
        callbacks.push_back(res.callback_time_s * 1e6);
        o.function_evaluations = res.function_evaluations;
        o.status = res.status;
        o.message = res.message;
        o.cost = res.cost;
        o.max_violation = res.max_violation;
        o.iterations = res.iterations;
        o.us = res.us;
        if (res.status == SolveStatus::kUnsupported || res.status == SolveStatus::kUnavailable) {
          break;
        }
      }
      o.time_us = Quantile(times, 0.5);
      if (options.solver.profile) o.callback_us = Quantile(callbacks, 0.5);
      if (o.status == SolveStatus::kSolved) best = std::min(best, o.cost);
      report.outcomes.push_back(o);
    }
    for (std::size_t i = first; i < report.outcomes.size(); ++i) {
      ProblemOutcome& o = report.outcomes[i];
      o.cost_gap = o.status == SolveStatus::kSolved
                       ? (o.cost - best) / std::max(std::abs(best), 1e-9)
                       : std::numeric_limits<double>::quiet_NaN();
    }
  }

  for (const auto& solver : solvers) {
    BackendSummary s;
    s.id = solver->id();
    s.available = solver->available();
    std::vector<double> times, gaps;
    double iterations = 0, evaluations = 0, callback_us = 0, solve_us = 0;
    for (const auto& o : report.outcomes) {
      if (o.backend != s.id) continue;
      ++s.total;
      if (o.status == SolveStatus::kUnsupported || o.status == SolveStatus::kUnavailable) {
        ++s.unsupported;
        continue;
      }
      if (o.status != SolveStatus::kSolved) continue;
      ++s.solved;
      times.push_back(o.time_us);
      gaps.push_back(o.cost_gap);
      iterations += o.iterations;
      evaluations += o.function_evaluations;
      callback_us += o.callback_us;
      solve_us += o.time_us;
      s.max_violation = std::max(s.max_violation, o.max_violation);
    }
    s.median_us = Quantile(times, 0.5);
    s.p90_us = Quantile(times, 0.9);
    s.mean_iterations = s.solved ? iterations / s.solved : std::numeric_limits<double>::quiet_NaN();
    s.mean_function_evaluations =
        s.solved ? evaluations / s.solved : std::numeric_limits<double>::quiet_NaN();
    if (options.solver.profile && s.solved > 0) s.callback_share = callback_us / solve_us;
    s.median_cost_gap = Quantile(gaps, 0.5);
    report.backends.push_back(s);
  }
  return report;
}

std::string FormatComparison(const ComparisonReport& report, bool per_problem) {
  // "mean fev": problem evaluations per solve (the common measure beside each backend's own
  // iteration count); "callbacks": share of the solve time spent in them (--profile).
  std::string out =
      fmt::format("{} problems\n{:<10} {:>8} {:>11} {:>11} {:>10} {:>9} {:>9} {:>12} {:>12}\n",
                  report.problems, "backend", "solved", "median[us]", "p90[us]", "mean it",
                  "mean fev", "callbacks", "cost gap", "max viol");
  auto num = [](double v, const char* f) {
    return std::isnan(v) ? std::string("-") : fmt::format(fmt::runtime(f), v);
  };
  for (const auto& b : report.backends) {
    const std::string solved =
        b.available ? fmt::format("{}/{}", b.solved, b.total - b.unsupported) : std::string("n/a");
    const std::string share =
        b.callback_share >= 0.0 ? fmt::format("{:.0f}%", 100.0 * b.callback_share) : "-";
    out += fmt::format("{:<10} {:>8} {:>11} {:>11} {:>10} {:>9} {:>9} {:>12} {:>12}\n", b.id,
                       solved, num(b.median_us, "{:.1f}"), num(b.p90_us, "{:.1f}"),
                       num(b.mean_iterations, "{:.1f}"), num(b.mean_function_evaluations, "{:.1f}"),
                       share, num(b.median_cost_gap, "{:.2e}"), num(b.max_violation, "{:.1e}"));
  }
  if (per_problem) {
    out += fmt::format("\n{:<18} {:<10} {:<18} {:>14} {:>10} {:>10} {:>6}\n", "problem", "backend",
                       "status", "cost", "viol", "time[us]", "iter");
    for (const auto& o : report.outcomes) {
      out += fmt::format("{:<18} {:<10} {:<18} {:>14.8g} {:>10.1e} {:>10.1f} {:>6}{}\n", o.problem,
                         o.backend, ToString(o.status), o.cost, o.max_violation, o.time_us,
                         o.iterations, o.message.empty() ? "" : "  " + o.message);
    }
  }
  return out;
}

}  // namespace spatialchain
