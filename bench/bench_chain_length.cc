// Solve time against the chain length (issue #16): "chain/<id>/<N>" solves the `reach` problem
// of the default problem set on a generic N-joint arm on the default base (tests/common/
// generic_arm.h; stages 3 + N), N = 6, 12, 24, 48, for every id of SolverIds().
//
//   sc_bench --benchmark_filter='^chain/' --benchmark_repetitions=5 \
//            --benchmark_report_aggregates_only=true        (bench/chain_length.py fits it)
//
// Steady state, as solve/<id>/<example>: one solver object per run, one untimed solve first
// (the backend's set-up), then every iteration solves from the same zero initial guess.
// Skipped with the reason (SkipWithError), never dropped: a backend that declines the problem,
// and one whose untimed first solve takes longer than kMaxFirstSolveS (a run of the family must
// stay within minutes on one core). Each run lasts at least kMinTimeS (Google Benchmark's
// default is 0.5 s) and at least one solve. Counters: stages, iterations, solved (1/0) and cost of
// the last solve (the backends should agree on it), backend_us = the backend's own DoSolve time.
#include <benchmark/benchmark.h>

#include <chrono>
#include <map>
#include <string>

#include "common/generic_arm.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

constexpr int kChainJoints[] = {6, 12, 24, 48};
constexpr double kMaxFirstSolveS = 5.0;
constexpr double kMinTimeS = 0.2;

// One problem per arm length, built on first use (not at start-up: filtered runs skip it).
const examples::ExampleProblem& ChainProblem(int joints) {
  static std::map<int, examples::ExampleProblem> cache;
  auto it = cache.find(joints);
  if (it == cache.end()) it = cache.emplace(joints, examples::GenericArmReach(joints)).first;
  return it->second;
}

void BM_ChainLength(benchmark::State& state, const std::string& id, int joints) {
  const examples::ExampleProblem& ex = ChainProblem(joints);
  const auto solver = MakeSolver(id);
  const SolverOptions options;
  const auto start = std::chrono::steady_clock::now();
  SolveResult r = solver->Solve(*ex.problem, ex.initial_guess, options);
  const double first_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.status == SolveStatus::kUnavailable || r.status == SolveStatus::kUnsupported) {
    state.SkipWithError((std::string(ToString(r.status)) + ": " + r.message).c_str());
    return;
  }
  if (first_s > kMaxFirstSolveS) {
    state.SkipWithError(("first solve took " + std::to_string(first_s) + " s, over the " +
                         std::to_string(kMaxFirstSolveS) + " s limit of this family")
                            .c_str());
    return;
  }
  for (auto _ : state) {
    r = solver->Solve(*ex.problem, ex.initial_guess, options);
    // A const copy: Debian 12's libbenchmark 1.7.1 with GCC 12 (-O2) overwrites a non-const
    // double passed to DoNotOptimize (its "+m,r" constraint); r.cost is reported below.
    const double cost = r.cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["stages"] = ex.problem->num_stages();
  state.counters["iterations"] = r.iterations;
  state.counters["solved"] = r.solved() ? 1.0 : 0.0;
  state.counters["cost"] = r.cost;
  state.counters["backend_us"] = r.solve_time_s * 1e6;
}

const bool kRegistered = [] {
  for (const std::string& id : SolverIds()) {
    for (int n : kChainJoints) {
      benchmark::RegisterBenchmark(("chain/" + id + "/" + std::to_string(n)).c_str(),
                                   BM_ChainLength, id, n)
          ->Unit(benchmark::kMicrosecond)
          ->MinTime(kMinTimeS);
    }
  }
  return true;
}();

}  // namespace
}  // namespace spatialchain
