// spatialchain demo: the main job on the default data — the solver comparison on the default
// robot, printed as a table and written as a report (Markdown + JSON) to --out.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "command.h"
#include "compare_cli.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain::cli {
namespace {

struct DemoArgs {
  CompareArgs compare;
  std::string out = "out/demo";
};

void Run(const DemoArgs& a) {
  // --scenario (shared with compare's closed-loop snapshots) picks the episode; read it first so
  // that a bad file fails before the comparison runs (exit code 2, as under simulate).
  const std::string scenario =
      a.compare.scenario.empty() ? DataPath("scenarios/demo_forest.yaml") : a.compare.scenario;
  Scenario sc;
  try {
    sc = LoadScenario(scenario);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::cout << "== solver comparison on the default robot ("
            << (a.compare.robot.empty() ? "data/robots/gen3_mobile.urdf" : a.compare.robot)
            << ", problem set '" << a.compare.problems << "') ==\n";
  const ComparisonReport report = RunCompareArgs(a.compare);
  const std::string table = FormatComparison(report, true);
  std::cout << table;
  std::filesystem::create_directories(a.out);
  const std::string path = a.out + "/report.md";
  std::ofstream md(path);
  if (!md) throw std::runtime_error(path + ": cannot write");
  md << "# spatialchain demo report\n\n## Solver comparison\n\n```\n" << table << "```\n\n";

  std::cout << "\n== closed-loop episode (" << scenario << ") ==\n";
  EpisodeOptions options;
  options.record_replay = true;
  const EpisodeResult r = RunEpisode(sc, options);
  const std::string summary = FormatEpisodeSummary(r);
  std::cout << summary;
  std::string warning;
  const std::string page = WriteEpisodeFolder(r, a.out + "/episode", &warning);
  md << "## Closed-loop episode\n\n```\n" << summary << "```\n\nReplay: `episode/report.html`\n";
  std::cout << "\nreport written to " << path << " (+ episode/summary.json, steps.csv, replay.json)\n";
  if (page.empty()) {
    std::cerr << "warning: no report page: " << warning << "\n";
  } else {
    std::cout << "open " << page << "\n";
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = top.add_subcommand("demo", "The main job: solver comparison and a closed-loop episode, with a report");
  AddCompareOptions(cmd, &args->compare);
  cmd->add_option("--out", args->out, "report folder")->capture_default_str();
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(demo, "demo", Setup);

}  // namespace spatialchain::cli
