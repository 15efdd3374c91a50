// spatialchain ablate / merge: a declared grid of scenario overrides over the protocols'
// episodes, sharded and resumable; merge joins run folders into tables with paired tests.
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "command.h"
#include "spatialchain/report/report.h"
#include "spatialchain/sim/ablation.h"
#include "spatialchain/sim/ablation_grid.h"

namespace spatialchain::cli {
namespace {

struct AblateArgs {
  std::string grid, shard = "1/1";
  AblationOptions options;
  bool no_timing = false, check = false;
};

void ParseShard(const std::string& text, AblationOptions* o) {
  const std::size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no '/'");
    std::size_t used = 0;
    o->shard = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("K");
    o->shards = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("N");
  } catch (const std::exception&) {
    throw UsageError("--shard: expected K/N (e.g. 2/8), got '" + text + "'");
  }
}

void RunAblate(AblateArgs a) {
  ParseShard(a.shard, &a.options);
  a.options.timing = !a.no_timing;
  std::string why;
  if (!a.options.IsValid(&why)) throw UsageError(why);
  AblationGrid grid;
  AblationPlan plan;
  std::string text;
  try {
    grid = LoadAblationGrid(a.grid);
    plan = PlanAblation(grid, a.options);
    ValidateAblation(plan);
    std::ifstream in(a.grid, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::cerr << fmt::format("grid {} ({}): {} cells x {} episodes = {} runs; shard {}/{}\n",
                           plan.grid.name, plan.hash, plan.grid.cells.size(), plan.episodes.size(),
                           plan.runs(), a.options.shard, a.options.shards);
  if (a.check) return;
  AblationRunSummary s;
  try {
    s = RunAblation(plan, text, a.options, [](std::size_t done, std::size_t total) {
      const std::size_t width = 30, filled = width * done / total;
      std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
                << done << "/" << total << " episodes" << std::flush;
      if (done == total) std::cerr << "\n";
    });
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());  // a folder of another grid, or lines that are not ours
  }
  std::cout << fmt::format(
      "shard {}/{}: {} runs, {} already in {}, {} ran ({} refused episodes); lines in {}\n"
      "tables: spatialchain merge {} --out DIR\n",
      a.options.shard, a.options.shards, s.shard_runs, s.skipped, a.options.out, s.ran, s.errors,
      s.lines_file, a.options.out);
}

void SetupAblate(CLI::App& top) {
  auto args = std::make_shared<AblateArgs>();
  CLI::App* cmd = top.add_subcommand(
      "ablate", "Run an ablation grid: every cell on the same episodes, sharded, resumable");
  cmd->add_option("--grid", args->grid, "grid file (YAML; README 'Ablation grid files')")
      ->required();
  cmd->add_option("--out", args->options.out, "run folder (episode lines; rerun resumes)")
      ->required();
  cmd->add_option("--reps", args->options.reps,
                  "repetitions per protocol unit (default: the grid's)");
  cmd->add_option("--seed-base", args->options.seed_base, "seed family (default: the grid's)");
  cmd->add_option("--max-steps", args->options.max_steps,
                  "per-episode step limit (default: the grid's; -1: the time limit)");
  cmd->add_option("--jobs", args->options.jobs, "episodes in parallel")->capture_default_str();
  cmd->add_option("--shard", args->shard, "run the K-th of N slices of (cell x episode)")
      ->capture_default_str();
  cmd->add_flag("--no-timing", args->no_timing,
                "leave wall-clock fields out of the lines (byte-identical reruns)");
  cmd->add_flag("--check", args->check, "validate the grid and print its size, run nothing");
  cmd->callback([args] { RunAblate(*args); });
}

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
  bool json = false;
};

void RunMerge(const MergeArgs& a) {
  AblationMergeSummary s;
  try {
    // table.json always: the report page (and a later `spatialchain report OUT`) reads it.
    s = MergeAblation(a.dirs, a.out, true);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::cout << (a.json ? s.table_json : s.table_md);
  std::cerr << fmt::format("merged {} of {} runs ({} duplicates, {} differing) into {}\n",
                           s.present, s.runs, s.duplicates, s.conflicting_duplicates, a.out);
  // Like experiment: the tables are the result; a page that cannot be written is a warning.
  try {
    std::cerr << "open " << report::WriteAblationReport(a.out) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "warning: no report page: " << e.what() << "\n";
  }
}

void SetupMerge(CLI::App& top) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = top.add_subcommand(
      "merge",
      "Merge ablation run folders into table.md, table.json and report.html with paired tests");
  cmd->add_option("dirs", args->dirs, "run folders of one grid (ablate --out)")->required();
  cmd->add_option("--out", args->out,
                  "folder for episodes.jsonl, table.md, table.json and report.html")
      ->required();
  cmd->add_flag("--json", args->json, "print table.json instead of table.md");
  cmd->callback([args] { RunMerge(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(ablate, "ablate", SetupAblate);
SC_REGISTER_COMMAND(merge, "merge", SetupMerge);

}  // namespace spatialchain::cli
