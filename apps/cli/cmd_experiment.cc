// spatialchain experiment: the paper's protocols in parallel over episodes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "command.h"
#include "set_option.h"
#include "spatialchain/report/report.h"
#include "spatialchain/sim/experiment.h"

namespace spatialchain::cli {
namespace {

struct ExperimentArgs {
  ExperimentOptions options;
  std::string backends = "alddp";
  std::string controllers = "spatial-chain";
  std::string out = "out/experiment";
  bool json = false;
  std::vector<std::string> set;
};

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void Run(ExperimentArgs a) {
  a.options.backends.clear();
  std::stringstream ss(a.backends);
  for (std::string id; std::getline(ss, id, ',');) a.options.backends.push_back(id);
  a.options.controllers.clear();
  std::stringstream cs(a.controllers);
  for (std::string id; std::getline(cs, id, ',');) a.options.controllers.push_back(id);
  a.options.overrides = ScenarioOverridesOf(a.set);
  std::string why;
  if (!a.options.IsValid(&why)) throw UsageError(why);
  const ExperimentReport report = RunExperiment(a.options, [&](int done, int total) {
    const int width = 30, filled = width * done / total;
    std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
              << done << "/" << total << " episodes" << std::flush;
    if (done == total) std::cerr << "\n";
  });
  std::filesystem::create_directories(a.out);
  WriteEpisodesCsv(report, a.out + "/episodes.csv");
  const std::string md = ExperimentMarkdown(report);
  std::ofstream(a.out + "/table.md") << md;
  std::string page;
  try {
    page = report::WriteExperimentReport(a.out);
  } catch (const std::exception& e) {
    std::cerr << "warning: no report page: " << e.what() << "\n";
  }
  if (a.json) {
    nlohmann::json j;
    j["rows"] = nlohmann::json::array();
    for (const auto& r : report.rows) {
      j["rows"].push_back({{"protocol", r.protocol},
                           {"controller", r.controller},
                           {"backend", r.backend},
                           {"density", Num(r.density)},
                           {"episodes", r.episodes},
                           {"success_rate", r.success_rate},
                           {"contacts", r.contacts},
                           {"path_length", Num(r.path_length)},
                           {"step_p50_ms", Num(r.step_p50_ms)},
                           {"step_p99_ms", Num(r.step_p99_ms)},
                           {"errors", r.errors}});
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << md << "\nwrote " << a.out << "/episodes.csv and " << a.out << "/table.md\n";
    if (!page.empty()) std::cout << "open " << page << "\n";
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* cmd = top.add_subcommand("experiment", "The paper's protocols (Table I / Table II)");
  cmd->add_option("--protocol", args->options.protocol, "forest | multifaceted | crossing | columns")
      ->capture_default_str();
  cmd->add_option("--densities", args->options.densities,
                  "forest: cubes per m^2 (space or comma separated)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--people", args->options.people, "crossing: numbers of people k")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--reps", args->options.reps, "repetitions (per start-goal pair and density)")
      ->capture_default_str();
  cmd->add_option("--backends", args->backends, "comma-separated backend ids")->capture_default_str();
  cmd->add_option("--controllers", args->controllers, "comma-separated controller ids")
      ->capture_default_str();
  cmd->add_option("--seed-base", args->options.seed_base,
                  "seed family: forest seed-base + 10000 d + 1000 pair + rep, multifaceted "
                  "seed-base + rep (default 1: the published figures' seeds)")
      ->capture_default_str();
  cmd->add_option("--jobs", args->options.jobs, "episodes in parallel")->capture_default_str();
  cmd->add_option("--out", args->out, "folder for episodes.csv and table.md")->capture_default_str();
  cmd->add_option("--scenarios", args->options.scenario_dir, "scenario folder (default data/scenarios)");
  cmd->add_option("--robot", args->options.robot,
                  "URDF of the robot for every episode, started in its home posture (default: "
                  "the scenarios' robot)");
  cmd->add_option("--sidecar", args->options.robot_sidecar,
                  "with --robot: sidecar YAML (default: <urdf>.sidecar.yaml if present; 'none')");
  cmd->add_option("--max-steps", args->options.max_steps, "per-episode step limit (testing)");
  cmd->add_flag("--json", args->json, "print the rows as JSON");
  AddSetOption(cmd, &args->set);
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(experiment, "experiment", Setup);

}  // namespace spatialchain::cli
