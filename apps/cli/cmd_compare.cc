// spatialchain compare: the same spatial-chain problems with every backend, one table.
#include <iostream>
#include <sstream>

#include <CLI/CLI.hpp>

#include "command.h"
#include "spatialchain/compare/comparison.h"
#include "compare_cli.h"
#include "json_io.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain::cli {
namespace {

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void Run(const CompareArgs& a) {
  const ComparisonReport report = RunCompareArgs(a);
  if (a.json) {
    nlohmann::json j;
    j["problems"] = report.problems;
    j["backends"] = nlohmann::json::array();
    for (const auto& b : report.backends) {
      j["backends"].push_back({{"id", b.id},
                               {"available", b.available},
                               {"solved", b.solved},
                               {"unsupported", b.unsupported},
                               {"median_us", Num(b.median_us)},
                               {"p90_us", Num(b.p90_us)},
                               {"mean_iterations", Num(b.mean_iterations)},
                               {"median_cost_gap", Num(b.median_cost_gap)},
                               {"max_violation", Num(b.max_violation)}});
    }
    j["outcomes"] = nlohmann::json::array();
    for (const auto& o : report.outcomes) {
      j["outcomes"].push_back({{"problem", o.problem},
                               {"backend", o.backend},
                               {"status", ToString(o.status)},
                               {"message", o.message},
                               {"cost", Num(o.cost)},
                               {"cost_gap", Num(o.cost_gap)},
                               {"max_violation", Num(o.max_violation)},
                               {"time_us", Num(o.time_us)},
                               {"iterations", o.iterations},
                               {"controls", json_io::ToJson(o.us)}});
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << FormatComparison(report, a.per_problem);
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = top.add_subcommand(
      "compare", "Solve the same problems from the same initial guess with each backend");
  AddCompareOptions(cmd, args.get());
  cmd->add_flag("--json", args->json, "machine-readable output");
  cmd->add_flag("--per-problem", args->per_problem, "also print one line per (problem, backend)");
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(compare, "compare", Setup);

}  // namespace spatialchain::cli
