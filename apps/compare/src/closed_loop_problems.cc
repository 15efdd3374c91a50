#include "spatialchain/compare/closed_loop_problems.h"

#include <fmt/format.h>

#include <memory>
#include <stdexcept>

#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain {

bool SnapOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (every < 1) return fail("every must be >= 1, got " + std::to_string(every));
  if (first < 0) return fail("first must be >= 0, got " + std::to_string(first));
  if (max_problems < 1) return fail("max_problems must be >= 1, got " + std::to_string(max_problems));
  return true;
}

std::vector<NamedProblem> SnapClosedLoopProblems(const Scenario& scenario,
                                                 const SnapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("closed-loop snapshots: " + why);
  std::vector<NamedProblem> out;
  EpisodeOptions eo;
  if (!options.backend.empty()) eo.backend = options.backend;
  eo.record_steps = false;
  const double dt = scenario.controller.dt;
  // Enough ticks for max_problems snaps; the episode may end earlier (goal, contact).
  eo.max_steps = options.first + options.every * options.max_problems;
  eo.on_step = [&](int step, const Controller& controller, const ControlCommand&) {
    const auto* c = dynamic_cast<const SpatialChainController*>(&controller);
    if (c == nullptr) return;
    if (step < options.first || (step - options.first) % options.every != 0) return;
    if (static_cast<int>(out.size()) >= options.max_problems) return;
    const StagewiseProblem* p = c->last_problem();
    if (p == nullptr) return;
    NamedProblem np;
    np.name = fmt::format("t={:.2f}s", step * dt);
    np.description = scenario.name + " tick " + std::to_string(step);
    np.problem = std::make_shared<const StagewiseProblem>(*p);
    np.initial_guess = c->last_guess();
    out.push_back(std::move(np));
  };
  RunEpisode(scenario, eo);
  return out;
}

Scenario DefaultClosedLoopScenario(unsigned seed, int pair) {
  Scenario sc = LoadScenario(DataPath("scenarios/forest_d07.yaml"), seed);
  SetForestEpisode(&sc, 0.0, pair);
  return sc;
}

}  // namespace spatialchain
