// The whole control step (perception, regions, local guide, problem set-up with the collision
// rows, solve, safety check) in closed loop, on every shipped protocol: the first 300 ticks
// (15 s) of forest, columns and crossing episodes (pair 0, seed 1) and the whole multifaceted
// one, with alddp. Each benchmark iteration runs the episode; the counters are the
// medians and 99th percentiles of the step time over its ticks (the figures of issue 6: median
// ≤ 1 ms on one core at 0.7 cubes/m²). Run single-threaded, with --benchmark_repetitions=N.
#include <benchmark/benchmark.h>

#include <string>

#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

// Runs the episode once per iteration; the counters are of the last run.
void RunControlSteps(benchmark::State& state, const Scenario& sc, const EpisodeOptions& o) {
  EpisodeResult r;
  for (auto _ : state) {
    r = RunEpisode(sc, o);
    benchmark::DoNotOptimize(r.steps);
  }
  state.counters["step_p50_ms"] = r.step_p50_ms;
  state.counters["step_p99_ms"] = r.step_p99_ms;
  state.counters["solve_p50_ms"] = r.solve_p50_ms;
  state.counters["ticks"] = r.steps;
  if (r.contact) state.SkipWithError("the episode touched an obstacle");
}

void BM_ForestControlStep(benchmark::State& state) {
  const std::string file = state.range(0) == 4 ? "forest_d04.yaml" : "forest_d07.yaml";
  Scenario sc = LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/" + file, 1u);
  SetForestEpisode(&sc, 0.0, 0);
  EpisodeOptions o;
  o.max_steps = 300;
  o.record_steps = false;
  RunControlSteps(state, sc, o);
}
// Argument: density × 10.
BENCHMARK(BM_ForestControlStep)->Arg(4)->Arg(7)->Unit(benchmark::kMillisecond)->Iterations(3);

// The same on the whole multifaceted episode (seed 1, 196 ticks; issue 16).
void BM_MultifacetedControlStep(benchmark::State& state) {
  const Scenario sc =
      LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/multifaceted.yaml", 1u);
  EpisodeOptions o;
  o.record_steps = false;
  RunControlSteps(state, sc, o);
}
BENCHMARK(BM_MultifacetedControlStep)->Unit(benchmark::kMillisecond)->Iterations(3);

// The columns forest (walls for base and arm alike), pair 0, seed 1, first 300 ticks.
void BM_ColumnsControlStep(benchmark::State& state) {
  Scenario sc =
      LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/forest_columns.yaml", 1u);
  SetForestEpisode(&sc, 0.0, 0);
  EpisodeOptions o;
  o.max_steps = 300;
  o.record_steps = false;
  RunControlSteps(state, sc, o);
}
BENCHMARK(BM_ColumnsControlStep)->Unit(benchmark::kMillisecond)->Iterations(3);

// Moving people crossing the base's way (argument: how many), seed 1, first 300 ticks.
void BM_CrossingControlStep(benchmark::State& state) {
  Scenario sc = LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/crossing.yaml", 1u);
  sc.crossing->people = static_cast<int>(state.range(0));
  RegenerateCrossing(&sc);
  EpisodeOptions o;
  o.max_steps = 300;
  o.record_steps = false;
  RunControlSteps(state, sc, o);
}
BENCHMARK(BM_CrossingControlStep)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace spatialchain
