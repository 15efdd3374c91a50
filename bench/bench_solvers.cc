// Solve time per backend id x example problem (Google Benchmark).
//
//   sc_bench --benchmark_filter='^solve/' --benchmark_repetitions=5 \
//            --benchmark_report_aggregates_only=true
//
// "solve/<id>/<example>" times one Solve() from the example's initial guess (what the solver
// comparison measures); "solve_warm/<id>/<example>" from the warm start of the previous solve of
// the same problem (what a control loop sees when its problem changes little between ticks).
// Backends that are unavailable or do not support a problem are skipped with the reason.
// Counters: iterations and solved (1/0) of the last solve, backend_us = the backend's own
// DoSolve time (Solve() adds input checks and the re-evaluation of the result).
#include <benchmark/benchmark.h>

#include <string>

#include "common/example_problems.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using examples::ExampleProblem;

void Report(benchmark::State& state, const SolveResult& r) {
  state.counters["iterations"] = r.iterations;
  state.counters["solved"] = r.solved() ? 1.0 : 0.0;
  state.counters["backend_us"] = r.solve_time_s * 1e6;
}

bool Declined(benchmark::State& state, const SolveResult& r) {
  if (r.status == SolveStatus::kUnavailable || r.status == SolveStatus::kUnsupported) {
    const std::string why = std::string(ToString(r.status)) + ": " + r.message;
    state.SkipWithError(why.c_str());
    return true;
  }
  return false;
}

void BM_Solve(benchmark::State& state, const std::string& id, const ExampleProblem& ex) {
  const auto solver = MakeSolver(id);
  const SolverOptions options;
  SolveResult r = solver->Solve(*ex.problem, ex.initial_guess, options);
  if (Declined(state, r)) return;
  for (auto _ : state) {
    r = solver->Solve(*ex.problem, ex.initial_guess, options);
    const double cost_copy =
        r.cost;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(cost_copy);
  }
  Report(state, r);
}

void BM_SolveWarm(benchmark::State& state, const std::string& id, const ExampleProblem& ex) {
  const auto solver = MakeSolver(id);
  const SolverOptions options;
  const SolveResult first = solver->Solve(*ex.problem, ex.initial_guess, options);
  if (Declined(state, first)) return;
  SolveResult r;
  for (auto _ : state) {
    r = solver->Solve(*ex.problem, ex.initial_guess, options, &first.warm_start);
    const double cost_copy =
        r.cost;  // a const copy: libbenchmark 1.7.1 + GCC 12 can clobber a non-const double
    benchmark::DoNotOptimize(cost_copy);
  }
  Report(state, r);
}

// Registered at start-up: every id of SolverIds() on every generic example.
const bool kRegistered = [] {
  for (const ExampleProblem& ex : examples::GenericExampleProblems()) {
    for (const std::string& id : SolverIds()) {
      benchmark::RegisterBenchmark(("solve/" + id + "/" + ex.name).c_str(), BM_Solve, id, ex)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("solve_warm/" + id + "/" + ex.name).c_str(), BM_SolveWarm, id,
                                   ex)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}();

}  // namespace
}  // namespace spatialchain
