// Ablation grid files (README "Ablation grid files"): the protocols every cell runs, the
// baseline cell, and the cells — axes of scenario key paths crossed in full, or listed cells.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "spatialchain/sim/scenario.h"

namespace spatialchain {

struct AblationProtocol {
  std::string kind;  // forest | multifaceted | crossing | columns | scenario
  std::vector<double> densities = {0.4, 0.7};  // forest
  std::vector<int> people = {3, 5};            // crossing
  std::string scenario;                        // scenario: the file as written in the grid
  int reps = -1;                               // < 0: the grid's reps
};

// One cell: the scenario overrides every episode of it runs with (the grid's common `set`
// first, then the cell's own).
struct AblationCell {
  std::string name;
  ScenarioOverrides overrides;
};

struct AblationGrid {
  std::string name, source;
  std::vector<AblationProtocol> protocols;
  int reps = 20;
  unsigned seed_base = 1;
  int max_steps = -1;               // per episode (< 0: the scenario's time limit)
  std::string scenario_dir;         // "" = data/scenarios
  std::vector<AblationCell> cells;  // cells[0] is the baseline
};

struct AblationLimits {
  std::size_t max_runs = 1000000;  // cells × episodes
};

// Parses a grid file's text (`source` names it in errors). Unknown keys, values of the wrong
// type, empty value lists, duplicate cell names and grids above limits.max_runs runs are
// std::invalid_argument naming the source and the key path. Reads no file: the cells'
// overrides are checked against the scenarios by the runner (ValidateAblation, ablation.h).
AblationGrid ParseAblationGrid(const std::string& text, const std::string& source,
                               const AblationLimits& limits = {});
AblationGrid LoadAblationGrid(const std::string& path, const AblationLimits& limits = {});

// Episodes of one protocol at `reps` repetitions (no file read).
std::size_t ProtocolEpisodeCount(const AblationProtocol& p, int reps);
// Throws std::invalid_argument when cells × episodes (at the grid's reps) exceeds the limit.
void CheckAblationSize(const AblationGrid& grid, const AblationLimits& limits = {});

}  // namespace spatialchain
