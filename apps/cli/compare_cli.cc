#include "compare_cli.h"

#include <algorithm>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>

#include "command.h"
#include "spatialchain/compare/closed_loop_problems.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain::cli {

void AddCompareOptions(CLI::App* cmd, CompareArgs* a) {
  cmd->add_option("--robot", a->robot, "URDF (default: data/robots/gen3_mobile.urdf)");
  cmd->add_option("--problems", a->problems,
                  "problem set: default, collision, all, closed-loop (snapped from a closed-loop "
                  "run) or mpc (closed-loop with --controller slq-mpc)")
      ->capture_default_str();
  cmd->add_option("--scenario", a->scenario,
                  "closed-loop: scenario to run (default: forest_d07.yaml, pair 0, seed 1)");
  cmd->add_option("--seed", a->seed, "closed-loop: replaces the scenario's seeds");
  cmd->add_option("--controller", a->controller,
                  "closed-loop: controller whose problems are snapped: spatial-chain (the "
                  "scenario's default), slq-mpc or coupled-mpc");
  cmd->add_option("--snap-backend", a->snap_backend,
                  "closed-loop: backend of the run the problems are snapped from (default: the "
                  "scenario's), so that the problems do not depend on the backends compared");
  cmd->add_option("--pair", a->pair, "closed-loop, forest scenarios: start-goal pair 0-2");
  cmd->add_option("--every", a->every, "closed-loop: snap every N-th control tick")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--first", a->first, "closed-loop: first tick to snap")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--snaps", a->snaps, "closed-loop: number of problems")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--backends", a->backends,
                  "comma-separated backend ids (default: alddp,ipopt,ipopt-ss,ceres,nlopt)");
  cmd->add_option("--repeats", a->repeats, "solves per (backend, problem); time = median")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-iterations", a->max_iterations, "iteration limit of every backend")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--cold", a->cold,
                "a fresh solver object per solve (first solves); default: one object per "
                "backend reused (steady state)");
  cmd->add_flag("--profile", a->profile,
                "report the time spent in the problem's evaluations (our callbacks)");
  cmd->add_option("--verbosity", a->verbosity,
                  "backends' trace on stderr (0: none; alddp 2: every iteration)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--option", a->options,
                  "backend option BACKEND.NAME=VALUE (repeatable), e.g. ipopt.hessian=gauss-newton")
      ->take_all();
}

ComparisonReport RunCompareArgs(const CompareArgs& a) {
  std::vector<NamedProblem> problems;
  const bool mpc = a.problems == "mpc";
  if (a.problems == "closed-loop" || mpc) {
    if (mpc && !a.controller.empty() && a.controller != "slq-mpc") {
      throw UsageError("--problems mpc snaps slq-mpc; use --problems closed-loop --controller " +
                       a.controller);
    }
    if (!a.robot.empty())
      throw UsageError("--robot: closed-loop problems use the scenario's robot");
    try {
      std::optional<unsigned> seed;
      if (a.seed >= 0) seed = static_cast<unsigned>(a.seed);
      Scenario sc = a.scenario.empty()
                        ? DefaultClosedLoopScenario(seed.value_or(1u), std::max(a.pair, 0))
                        : LoadScenario(a.scenario, seed);
      if (!a.scenario.empty() && a.pair >= 0) SetForestEpisode(&sc, 0.0, a.pair);
      SnapOptions so;
      so.every = a.every;
      so.first = a.first;
      so.max_problems = a.snaps;
      so.controller = mpc ? "slq-mpc" : a.controller;
      so.backend = a.snap_backend;
      problems = SnapClosedLoopProblems(sc, so);
    } catch (const std::invalid_argument& e) {
      throw UsageError("--problems " + a.problems + ": " + e.what());
    }
    if (problems.empty()) {
      throw UsageError("--problems " + a.problems + ": the run produced no problems");
    }
  } else if (!a.controller.empty()) {
    throw UsageError("--controller: only with --problems closed-loop");
  } else {
    const RobotModel robot = LoadRobotModel(a.robot.empty() ? DefaultRobotPath() : a.robot);
    try {
      problems = MakeProblemSet(robot, a.problems);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--problems: ") + e.what() + ", closed-loop or mpc");
    }
  }
  ComparisonOptions options;
  options.repeats = a.repeats;
  options.solver.max_iterations = a.max_iterations;
  options.cold = a.cold;
  options.solver.profile = a.profile;
  options.solver.verbosity = a.verbosity;
  for (const std::string& kv : a.options) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--option: expected BACKEND.NAME=VALUE, got '" + kv + "'");
    }
    options.solver.backend[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  try {
    CheckBackendOptions(options.solver);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--option: ") + e.what());
  }
  if (!a.backends.empty()) {
    options.backends.clear();
    std::stringstream ss(a.backends);
    std::string id;
    while (std::getline(ss, id, ',')) options.backends.push_back(id);
  }
  std::string why;
  if (!options.IsValid(&why)) throw UsageError("--backends: " + why);
  return RunComparison(problems, options);
}

}  // namespace spatialchain::cli
