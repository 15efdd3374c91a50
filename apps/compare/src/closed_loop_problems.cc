#include "spatialchain/compare/closed_loop_problems.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "spatialchain/control/coupled_mpc_controller.h"
#include "spatialchain/control/slq_mpc_controller.h"
#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain {
namespace {

// A self-contained copy of the last tick's problem (null when the tick built none) and the
// guess its solve started from, for a controller that solves one; false for other controllers.
// The SLQ-MPC's problem reads the controller's live distance field: it is rebuilt on a frozen
// copy of that tick's field.
bool LastProblem(const Controller& controller, std::shared_ptr<const StagewiseProblem>* problem,
                 const Eigen::VectorXd** guess) {
  auto copy = [](const StagewiseProblem* p) {
    return p ? std::make_shared<const StagewiseProblem>(*p) : nullptr;
  };
  if (const auto* c = dynamic_cast<const SpatialChainController*>(&controller)) {
    *problem = c->SnapshotProblem();  // its live problem is updated in place by the next tick
    *guess = &c->last_guess();
  } else if (const auto* c = dynamic_cast<const CoupledMpcController*>(&controller)) {
    *problem = copy(c->last_problem());
    *guess = &c->last_guess();
  } else if (const auto* c = dynamic_cast<const SlqMpcController*>(&controller)) {
    *problem = c->SnapshotProblem();
    *guess = &c->last_guess();
  } else {
    return false;
  }
  return true;
}

bool IsSnappable(const Controller& c) {
  return dynamic_cast<const SpatialChainController*>(&c) != nullptr ||
         dynamic_cast<const CoupledMpcController*>(&c) != nullptr ||
         dynamic_cast<const SlqMpcController*>(&c) != nullptr;
}

}  // namespace

std::vector<std::string> SnappableControllerIds() {
  return {SpatialChainController::kId, SlqMpcController::kId, CoupledMpcController::kId};
}

bool SnapOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (every < 1) return fail("every must be >= 1, got " + std::to_string(every));
  if (first < 0) return fail("first must be >= 0, got " + std::to_string(first));
  if (max_problems < 1)
    return fail("max_problems must be >= 1, got " + std::to_string(max_problems));
  const auto ids = SnappableControllerIds();
  if (!controller.empty() && std::find(ids.begin(), ids.end(), controller) == ids.end()) {
    return fail(
        "controller must be one of spatial-chain, slq-mpc, coupled-mpc (a stage-wise "
        "problem per tick), got '" +
        controller + "'");
  }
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
  if (!options.controller.empty()) eo.controller = options.controller;
  eo.on_step = [&](int step, const Controller& controller, const ControlCommand&) {
    if (!IsSnappable(controller)) {  // stops the episode at its first tick
      throw std::invalid_argument("controller '" + controller.id() +
                                  "' solves no stage-wise problem (snappable: spatial-chain, "
                                  "slq-mpc, coupled-mpc)");
    }
    if (step < options.first || (step - options.first) % options.every != 0) return;
    if (static_cast<int>(out.size()) >= options.max_problems) return;
    std::shared_ptr<const StagewiseProblem> p;
    const Eigen::VectorXd* guess = nullptr;
    LastProblem(controller, &p, &guess);
    if (p == nullptr) return;
    NamedProblem np;
    np.name = fmt::format("t={:.2f}s", step * dt);
    np.description = scenario.name + " " + controller.id() + " tick " + std::to_string(step);
    np.problem = std::move(p);
    np.initial_guess = *guess;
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
