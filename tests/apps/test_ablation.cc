// Ablation grids, runs and merges (apps/sim ablation.h): grid errors name the key; shards
// 1/3..3/3 merged equal the unsharded run byte for byte; a run killed mid-way (its lines file
// cut after some lines, the last one half written) resumes to the same result; folders of
// another grid are refused; the controller axis reaches the episodes.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "spatialchain/sim/ablation.h"
#include "spatialchain/sim/ablation_grid.h"

namespace spatialchain {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseAblationGrid(text, "grid.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("sc_ablation_" + name);
  fs::remove_all(d);
  return d;
}

// Tiny deterministic episodes: 3 forest pairs × 1 rep, 3 ticks, solves without a time limit.
const char* kTinyGrid = R"(name: tiny
protocols:
  - forest: {densities: [0.4], reps: 1}
max_steps: 3
set: {controller.enforce_period: false}
axes:
  controller.collision_form: [alpha, faces]
)";

AblationPlan TinyPlan(const std::string& text = kTinyGrid) {
  AblationOptions o;
  o.out = "unused";
  o.timing = false;
  return PlanAblation(ParseAblationGrid(text, SC_SOURCE_DIR "/tests/data/tiny_grid.yaml"), o);
}

AblationRunSummary RunTiny(const AblationPlan& plan, const fs::path& out, int shard, int shards,
                           int jobs = 1) {
  AblationOptions o;
  o.out = out.string();
  o.shard = shard;
  o.shards = shards;
  o.jobs = jobs;
  o.timing = false;
  return RunAblation(plan, kTinyGrid, o);
}

TEST(ProtocolEpisodes, SeedsAndOrderAreTheExperiments) {
  ExperimentOptions o;
  o.reps = 2;
  o.seed_base = 7;
  std::vector<EpisodeSpec> f = ProtocolEpisodes(o);  // forest 0.4, 0.7 × 3 pairs × 2
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[3].seed, 7u + 1000 + 1);  // d 0, pair 1, rep 1
  EXPECT_EQ(f[11].seed, 7u + 10000 + 2000 + 1);
  EXPECT_DOUBLE_EQ(f[11].density, 0.7);
  EXPECT_NE(f[11].scenario_file.find("forest_d07.yaml"), std::string::npos);
  o.protocol = "crossing";
  f = ProtocolEpisodes(o);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[3].seed, 7u + 10000 + 1);
  EXPECT_DOUBLE_EQ(f[3].density, 5.0);  // people k
  o.protocol = "columns";
  f = ProtocolEpisodes(o);
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[4].seed, 7u + 1000 + 1);  // rep 1, pair 1 (reps outer)
  o.protocol = "multifaceted";
  f = ProtocolEpisodes(o);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].seed, 8u);
  // The experiment runs exactly these (its rows carry the same seeds).
  o.max_steps = 0;
  const ExperimentReport r = RunExperiment(o);
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_EQ(r.episodes[1].seed, 8u);
}

TEST(AblationGrid, ParsesProtocolsCellsAndShorthands) {
  const AblationGrid g = ParseAblationGrid(R"(
protocols: [multifaceted, {forest: {densities: [0.7]}}, {scenario: pocket.yaml}]
reps: 2
set: {controller.enforce_period: false}
baseline: {name: ours}
axes: {controller: [spatial-chain, neo], backend: [alddp, nlopt]}
cells: [{name: no-guide, set: {controller.guide_distance: 0}}]
)",
                                           "g.yaml");
  ASSERT_EQ(g.cells.size(), 6u);  // baseline, 2 × 2 crossed, 1 listed
  EXPECT_EQ(g.cells[0].name, "ours");
  EXPECT_EQ(g.cells[1].name, "controller.id=spatial-chain, controller.backend=alddp");
  EXPECT_EQ(g.cells[4].name, "controller.id=neo, controller.backend=nlopt");
  ASSERT_EQ(g.cells[4].overrides.size(), 3u);  // the common set first
  EXPECT_EQ(g.cells[4].overrides[0].key, "controller.enforce_period");
  EXPECT_EQ(g.cells[4].overrides[1].key, "controller.id");
  EXPECT_EQ(g.cells[4].overrides[2].value, "nlopt");
  EXPECT_EQ(g.cells[5].overrides[1].value, "0");
  ASSERT_EQ(g.protocols.size(), 3u);
  EXPECT_EQ(g.protocols[2].scenario, "pocket.yaml");
  EXPECT_EQ(ProtocolEpisodeCount(g.protocols[1], g.reps), 6u);  // 1 density × 3 pairs × 2
}

TEST(AblationGrid, ErrorsNameTheSourceAndTheKey) {
  EXPECT_NE(ErrorOf("protocols: [forest]\naxis: {a: [1]}\n").find("grid.yaml: axis: unknown key"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf("protocols: [forest]\nreps: many\n").find("grid.yaml: reps: expected an integer"),
      std::string::npos);
  EXPECT_NE(ErrorOf("protocols: [forest]\naxes: {controller.collision_form: alpha}\n")
                .find("axes.controller.collision_form: expected a non-empty list"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf("protocols: [{forest: {densities: [a]}}]\n").find("protocols.0.forest.densities.0"),
      std::string::npos);
  EXPECT_NE(ErrorOf("protocols: [forrest]\n").find("protocols.0: unknown protocol 'forrest'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("protocols: [forest]\ncells: [{name: a, sett: {}}]\n")
                .find("cells.0.sett: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf("protocols: [forest]\ncells: [{name: baseline}]\n").find("duplicate cell name"),
            std::string::npos);
  EXPECT_NE(ErrorOf("reps: 3\n").find("protocols: expected a non-empty list"), std::string::npos);
  EXPECT_NE(ErrorOf("protocols: [forest\n").find("YAML syntax error"), std::string::npos);
}

TEST(AblationGrid, AMillionCellsAreRefusedBeforeTheyAreBuilt) {
  std::string a = "[", b = "[";
  for (int i = 0; i < 1000; ++i) {
    a += (i ? "," : "") + std::to_string(i);
    b += (i ? "," : "") + std::to_string(0.001 * i);
  }
  const std::string text = "protocols: [forest]\nreps: 1\naxes: {controller.stuck_time: " + a +
                           "]\n, controller.guide_distance: " + b + "]}\n";
  const std::string error = ErrorOf(text);  // 10^6 cells × 6 episodes
  EXPECT_NE(error.find("grid.yaml: axes: the axes give more than 1000000 runs"), std::string::npos)
      << error;
  // A lower limit applies to listed cells and to --reps as well.
  AblationLimits small;
  small.max_runs = 10;
  EXPECT_THROW(ParseAblationGrid("protocols: [forest]\nreps: 2\n", "g", small),
               std::invalid_argument);
  const AblationGrid g = ParseAblationGrid("protocols: [multifaceted]\nreps: 10\n", "g", small);
  AblationGrid more = g;
  more.reps = 11;
  EXPECT_THROW(CheckAblationSize(more, small), std::invalid_argument);
}

TEST(AblationGrid, HostileTextIsAnErrorNeverACrash) {
  const std::vector<std::string> texts = {
      "",
      "~",
      "[]",
      "42",
      "protocols:",
      "protocols: {}",
      "protocols: [[]]",
      "protocols: [{}]",
      "protocols: [{forest: 1, multifaceted: 2}]",
      "protocols: [{forest: {densities: [.inf]}}]",
      "protocols: [{forest: {densities: [.nan]}}]",
      "protocols: [forest]\nreps: 99999999999999999999",
      "protocols: [forest]\nreps: -3",
      "protocols: [{scenario: }]",
      "protocols: [{scenario: [a]}]",
      "protocols: [forest]\n? [a, b]\n: 1",
      "protocols: [forest]\naxes: {a: []}",
      "protocols: [forest]\naxes: {a: [~]}",
      "protocols: [forest]\nset: [1, 2]",
      "protocols: [forest]\nset: {a: }",
      "protocols: [forest]\ncells: {a: 1}",
      "protocols: [forest]\ncells: [{name: \"a|b\"}]",
      "protocols: [{crossing: {people: [2000]}}]",
      "protocols: [{forest: {reps: 1000000, densities: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}}]",
      "protocols: &a [*a]",
      "protocols: [forest]\nbaseline: {name: a, set: {b: *c}}"};
  for (const std::string& t : texts) {
    EXPECT_THROW(ParseAblationGrid(t, "hostile.yaml"), std::invalid_argument) << t;
  }
  // Deep flow nesting is refused before yaml-cpp recurses into it; a 2 MB text by its size.
  EXPECT_NE(ErrorOf("protocols: " + std::string(200000, '[')).find("nested deeper than 64"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(2 << 20, '#')).find("at most 1048576 bytes"), std::string::npos);
  // Nested values are values: one cell per list entry, written back as flow YAML.
  const AblationGrid g = ParseAblationGrid(
      "protocols: [forest]\naxes: {world.forest.size: [[10, 10], {x: [1, 2]}]}\n", "g.yaml");
  ASSERT_EQ(g.cells.size(), 3u);
  EXPECT_EQ(g.cells[1].overrides[0].value, "[10, 10]");
  EXPECT_EQ(g.cells[2].overrides[0].value, "{x: [1, 2]}");
}

TEST(Ablation, EveryCellRunsTheSameEpisodesAndTheControllerAxisReachesThem) {
  const AblationPlan plan =
      TinyPlan(std::string(kTinyGrid) + "cells: [{name: neo, set: {controller: neo}}]\n");
  ASSERT_EQ(plan.grid.cells.size(), 4u);
  ASSERT_EQ(plan.episodes.size(), 3u);
  EXPECT_EQ(plan.episode_keys[1], "forest 0.4/p1/r0/s1001");  // the experiment's seeds
  const fs::path dir = FreshDir("controller_axis");
  AblationOptions o;
  o.out = dir.string();
  o.timing = false;
  o.shard = 4;  // run indices 3, 7, 11: one episode of cells 1, 2, 3
  o.shards = 4;
  RunAblation(plan, "", o);
  std::istringstream lines(Read(dir / "episodes-4-of-4.jsonl"));
  std::string line, all;
  int count = 0;
  while (std::getline(lines, line)) {
    ++count;
    all += line;
  }
  EXPECT_EQ(count, 3);
  EXPECT_NE(all.find("\"cell\":\"neo\""), std::string::npos);
  EXPECT_NE(all.find("\"controller\":\"neo\""), std::string::npos);
  EXPECT_EQ(all.find("step_p50_ms"), std::string::npos);  // no timing
  // The experiment refuses a controller.id override: its rows name the controller.
  ExperimentOptions eo;
  eo.overrides = {{"controller.id", "neo"}};
  std::string why;
  EXPECT_FALSE(eo.IsValid(&why));
  EXPECT_NE(why.find("--controllers"), std::string::npos);
}

TEST(Ablation, ABadOverrideNamesTheCellAndTheKeyBeforeAnythingRuns) {
  const AblationPlan plan = TinyPlan(
      std::string(kTinyGrid) + "cells: [{name: typo, set: {controller.colision_form: faces}}]\n");
  try {
    ValidateAblation(plan);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cell 'typo'"), std::string::npos) << m;
    EXPECT_NE(m.find("controller.colision_form"), std::string::npos) << m;
  }
}

TEST(Ablation, ShardsMergeToTheUnshardedRunByteForByte) {
  const AblationPlan plan = TinyPlan();
  ASSERT_EQ(plan.runs(), 9u);
  const fs::path all = FreshDir("all"), merged_all = FreshDir("merged_all");
  EXPECT_EQ(RunTiny(plan, all, 1, 1, 2).ran, 9u);  // two workers: lines in completion order
  MergeAblation({all.string()}, merged_all.string(), true);
  std::vector<std::string> shards;
  std::size_t sizes = 0;
  for (int k = 1; k <= 3; ++k) {
    shards.push_back(FreshDir("shard" + std::to_string(k)).string());
    sizes += RunTiny(plan, shards.back(), k, 3).ran;
  }
  EXPECT_EQ(sizes, 9u);
  const fs::path merged = FreshDir("merged_shards");
  const AblationMergeSummary s =
      MergeAblation({shards[2], shards[0], shards[1]}, merged.string(), true);
  EXPECT_EQ(s.present, 9u);
  EXPECT_EQ(s.duplicates, 0u);
  for (const char* f : {"table.md", "table.json", "episodes.jsonl", "grid.json"}) {
    EXPECT_EQ(Read(merged / f), Read(merged_all / f)) << f;
  }
  EXPECT_NE(Read(merged / "table.md").find("| controller.collision_form=faces | 3/3 |"),
            std::string::npos);
  // A shard folder merged twice, and the whole run beside the shards: duplicates, same table.
  const fs::path again = FreshDir("merged_again");
  const AblationMergeSummary d = MergeAblation(
      {all.string(), shards[0], shards[1], shards[2], shards[0]}, again.string(), false);
  EXPECT_EQ(d.duplicates, 12u);
  EXPECT_EQ(d.conflicting_duplicates, 0u);
  EXPECT_EQ(Read(again / "table.md"), Read(merged_all / "table.md"));
}

TEST(Ablation, AKilledRunResumesToTheSameResult) {
  const AblationPlan plan = TinyPlan();
  const fs::path full = FreshDir("full"), killed = FreshDir("killed");
  RunTiny(plan, full, 1, 1);
  // The run "killed" while writing its 5th line: 4 whole lines and half of the next.
  RunTiny(plan, killed, 1, 1);
  const fs::path lines = killed / "episodes-1-of-1.jsonl";
  const std::string text = Read(lines);
  std::size_t cut = 0;
  for (int i = 0; i < 4; ++i) cut = text.find('\n', cut) + 1;
  const std::size_t next = text.find('\n', cut);
  std::ofstream(lines, std::ios::binary | std::ios::trunc)
      << text.substr(0, cut + (next - cut) / 2);
  const AblationRunSummary r = RunTiny(plan, killed, 1, 1);
  EXPECT_EQ(r.skipped, 4u);
  EXPECT_EQ(r.ran, 5u);
  const fs::path a = FreshDir("resume_a"), b = FreshDir("resume_b");
  MergeAblation({full.string()}, a.string(), false);
  MergeAblation({killed.string()}, b.string(), false);
  EXPECT_EQ(Read(a / "episodes.jsonl"), Read(b / "episodes.jsonl"));
  EXPECT_EQ(Read(a / "table.md"), Read(b / "table.md"));
  // Nothing left to do on a third run.
  EXPECT_EQ(RunTiny(plan, killed, 1, 1).ran, 0u);
}

TEST(Ablation, FoldersOfAnotherGridAreRefused) {
  const AblationPlan plan = TinyPlan();
  const fs::path dir = FreshDir("grid_a"), other = FreshDir("grid_b");
  RunTiny(plan, dir, 2, 3);
  std::string text = kTinyGrid;
  text.replace(text.find("faces"), 5, "vertices");
  const AblationPlan changed = TinyPlan(text);
  EXPECT_NE(changed.hash, plan.hash);
  EXPECT_THROW(RunTiny(changed, dir, 1, 3), std::invalid_argument);
  RunTiny(changed, other, 1, 3);
  EXPECT_THROW(MergeAblation({dir.string(), other.string()}, FreshDir("mixed").string(), false),
               std::invalid_argument);
  EXPECT_EQ(ShardRuns(10, 2, 3), (std::vector<std::size_t>{1, 4, 7}));
}

}  // namespace
}  // namespace spatialchain
