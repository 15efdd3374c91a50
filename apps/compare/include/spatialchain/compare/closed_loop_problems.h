// Problems snapped from a closed-loop run: the spatial-chain problems (with their collision
// constraints) that the controller actually solved, for `spatialchain compare --problems
// closed-loop` and for debugging a tick offline.
#pragma once

#include <string>
#include <vector>

#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {

struct SnapOptions {
  int every = 20;         // snap every this many control ticks
  int first = 0;          // from this tick on
  int max_problems = 20;  // stop the episode after this many snaps
  std::string backend;    // the controller's backend during the run (empty: the scenario's)
  // The controller whose problems are snapped (empty: the scenario's controller.id): one that
  // solves a stage-wise problem per tick — spatial-chain, slq-mpc or coupled-mpc.
  std::string controller;
  bool IsValid(std::string* why) const;
};

// The ids SnapOptions::controller accepts.
std::vector<std::string> SnappableControllerIds();

// Runs an episode of `scenario` and returns the problems of the snapped ticks, each with the
// initial guess the controller's solve started from. Ticks that stopped before a problem was
// built are skipped; a controller without a stage-wise problem is an error. Names are "t=<time>s". Throws std::invalid_argument for bad options or a
// scenario the episode refuses (start in collision).
std::vector<NamedProblem> SnapClosedLoopProblems(const Scenario& scenario, const SnapOptions& options);

// The scenario `compare --problems closed-loop` uses by default: the 0.7 cubes/m² forest,
// start-goal pair 0, seed 1 (or the given seed and pair).
Scenario DefaultClosedLoopScenario(unsigned seed = 1, int pair = 0);

}  // namespace spatialchain
