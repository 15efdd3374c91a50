// spatialchain simulate: one closed-loop episode of a scenario.
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>

#include "command.h"
#include "set_option.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain::cli {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string controller;
  std::string backend;
  int seed = -1;
  std::string out;
  int max_steps = -1;
  int pair = -1;
  double density = 0.0;
  std::vector<std::string> set;
};

void Run(const SimulateArgs& a) {
  std::optional<unsigned> seed;
  if (a.seed >= 0) seed = static_cast<unsigned>(a.seed);
  Scenario sc;
  try {
    sc = LoadScenario(a.scenario, seed, ScenarioOverridesOf(a.set));
    if (a.pair != -1 || a.density > 0.0) SetForestEpisode(&sc, a.density, a.pair);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  EpisodeOptions options;
  if (!a.controller.empty()) options.controller = a.controller;
  if (!a.backend.empty()) options.backend = a.backend;
  options.max_steps = a.max_steps;
  options.record_replay = !a.out.empty();
  const EpisodeResult r = RunEpisode(sc, options);
  std::cout << FormatEpisodeSummary(r);
  if (!a.out.empty()) {
    std::string warning;
    const std::string page = WriteEpisodeFolder(r, a.out, &warning);
    std::cout << "wrote " << a.out << "/summary.json, steps.csv, replay.json\n";
    if (page.empty()) {
      std::cerr << "warning: no report page: " << warning << "\n";
    } else {
      std::cout << "open " << page << "\n";
    }
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = top.add_subcommand("simulate", "Run one closed-loop episode of a scenario");
  cmd->add_option("--scenario", args->scenario, "scenario YAML (see data/scenarios/)")->required();
  cmd->add_option("--controller", args->controller,
                  "controller id (default: the scenario's controller.id, spatial-chain)");
  cmd->add_option("--backend", args->backend, "backend id (default: the scenario's)");
  cmd->add_option("--seed", args->seed, "replaces every generator and simulation seed");
  cmd->add_option("--out", args->out, "folder for summary.json, steps.csv, replay.json and report.html");
  cmd->add_option("--pair", args->pair,
                  "forest scenarios: start-goal pair 0-2 of the forest protocol (base facing the goal)");
  cmd->add_option("--density", args->density,
                  "forest scenarios: cubes per m^2 (replaces world.forest.density)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-steps", args->max_steps, "stop after this many control periods");
  AddSetOption(cmd, &args->set);
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(simulate, "simulate", Setup);

}  // namespace spatialchain::cli
