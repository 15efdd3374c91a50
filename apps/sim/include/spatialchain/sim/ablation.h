// The ablation runner and merger (README "spatialchain ablate" / "spatialchain merge"): every
// cell of a grid runs the same episodes (same seeds); a run appends one JSON line per finished
// episode to its folder and skips what the folder already holds; shards are deterministic
// slices of the (cell × episode) list; merge joins folders of one grid into tables with
// intervals and paired tests against the baseline cell.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "spatialchain/sim/ablation_grid.h"
#include "spatialchain/sim/experiment.h"

namespace spatialchain {

struct AblationOptions {
  std::string out;            // the run's folder (created)
  int reps = -1;              // < 0: the grid's
  long long seed_base = -1;   // < 0: the grid's
  int max_steps = -2;         // -2: the grid's; -1: the time limit; else per episode
  int jobs = 1;               // episodes in parallel
  int shard = 1, shards = 1;  // run the shard-th (1-based) of `shards` slices
  // Wall-clock fields (step times, planning, ground-truth time, overruns) in the lines; off
  // for byte-identical reruns (tests). Part of the grid's identity: runs with and without
  // do not mix.
  bool timing = true;
  bool IsValid(std::string* why) const;
};

// One (cell, episode) of the grid; run index = cell · episodes + episode.
struct AblationPlan {
  AblationGrid grid;                  // with the options' reps, seed base and step limit
  std::vector<EpisodeSpec> episodes;  // the same for every cell
  std::vector<std::string> episode_keys, episode_groups;
  std::string manifest;  // canonical JSON of the grid (grid.json)
  std::string hash;      // 16 hex digits of the manifest
  bool timing = true;
  std::size_t runs() const { return grid.cells.size() * episodes.size(); }
};

// Resolves the grid's scenario files (relative paths: the grid's folder, the working
// directory, then data/) and lists the episodes. Throws std::invalid_argument for a missing
// file or a grid above the run limit.
AblationPlan PlanAblation(const AblationGrid& grid, const AblationOptions& options);
// Loads the first episode of every protocol with every cell's overrides: a bad key or value
// is the scenario's own error naming the cell and the override, before anything runs.
void ValidateAblation(const AblationPlan& plan);
// The run indices of shard k (1-based) of n: every index i with i mod n = k − 1.
std::vector<std::size_t> ShardRuns(std::size_t runs, int shard, int shards);

struct AblationRunSummary {
  std::size_t shard_runs = 0, skipped = 0, ran = 0, errors = 0;
  std::string lines_file;
};
// Runs this shard's (cell, episode) pairs that `options.out` does not hold yet. The folder
// records the grid (grid.json, grid.yaml); a folder of another grid is refused.
// `progress(done, total)` after every episode (serialised).
AblationRunSummary RunAblation(const AblationPlan& plan, const std::string& grid_text,
                               const AblationOptions& options,
                               const std::function<void(std::size_t, std::size_t)>& progress = {});

struct AblationMergeSummary {
  std::size_t runs = 0, present = 0, duplicates = 0, conflicting_duplicates = 0;
  std::string table_md, table_json;  // the files' contents
};
// Merges run folders of one grid into `out`: grid.json, episodes.jsonl (sorted by cell and
// episode; of duplicates the lexicographically least line), table.md and, with `json`,
// table.json. Folders of different grids are refused.
AblationMergeSummary MergeAblation(const std::vector<std::string>& dirs, const std::string& out,
                                   bool json);

}  // namespace spatialchain
