// spatialchain bench: median solve time per (backend, problem) and the ratio of each backend to
// alddp, all measured in the same run.
#include <cmath>
#include <iostream>
#include <map>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "command.h"
#include "compare_cli.h"

namespace spatialchain::cli {
namespace {

std::string BenchTable(const ComparisonReport& report) {
  std::vector<std::string> problems;
  std::map<std::pair<std::string, std::string>, const ProblemOutcome*> cell;
  for (const auto& o : report.outcomes) {
    if (problems.empty() || problems.back() != o.problem) problems.push_back(o.problem);
    cell[{o.problem, o.backend}] = &o;
  }
  std::string out = fmt::format("{:<18}", "median [us]");
  for (const auto& b : report.backends) out += fmt::format(" {:>12}", b.id);
  out += "\n";
  for (const auto& p : problems) {
    out += fmt::format("{:<18}", p);
    for (const auto& b : report.backends) {
      const ProblemOutcome* o = cell[{p, b.id}];
      out += o && o->status == SolveStatus::kSolved ? fmt::format(" {:>12.1f}", o->time_us)
                                                    : fmt::format(" {:>12}", ToString(o->status));
    }
    out += "\n";
  }
  out += fmt::format("\n{:<18}", "ratio to alddp");
  for (const auto& b : report.backends) out += fmt::format(" {:>12}", b.id);
  out += "\n";
  for (const auto& p : problems) {
    out += fmt::format("{:<18}", p);
    const ProblemOutcome* ref = cell[{p, "alddp"}];
    for (const auto& b : report.backends) {
      const ProblemOutcome* o = cell[{p, b.id}];
      if (ref && o && ref->status == SolveStatus::kSolved && o->status == SolveStatus::kSolved) {
        out += fmt::format(" {:>11.1f}x", o->time_us / ref->time_us);
      } else {
        out += fmt::format(" {:>12}", "-");
      }
    }
    out += "\n";
  }
  out += fmt::format("{:<18}", "median (solved)");
  const BackendSummary* alddp = nullptr;
  for (const auto& b : report.backends) {
    if (b.id == "alddp") alddp = &b;
  }
  for (const auto& b : report.backends) {
    out += alddp && std::isfinite(b.median_us) && std::isfinite(alddp->median_us)
               ? fmt::format(" {:>11.1f}x", b.median_us / alddp->median_us)
               : fmt::format(" {:>12}", "-");
  }
  out += "\n";
  // Problem evaluations per solve and, with --profile, the share of the time spent in them.
  out += fmt::format("\n{:<18}", "evals / callbacks");
  for (const auto& b : report.backends) out += fmt::format(" {:>12}", b.id);
  out += "\n";
  for (const auto& p : problems) {
    out += fmt::format("{:<18}", p);
    for (const auto& b : report.backends) {
      const ProblemOutcome* o = cell[{p, b.id}];
      std::string s = o ? std::to_string(o->function_evaluations) : "-";
      if (o && o->callback_us >= 0.0 && o->time_us > 0.0) {
        s += fmt::format(" {:.0f}%", 100.0 * o->callback_us / o->time_us);
      }
      out += fmt::format(" {:>12}", s);
    }
    out += "\n";
  }
  return out;
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<CompareArgs>();
  args->repeats = 20;
  CLI::App* cmd = top.add_subcommand(
      "bench", "Median solve times per backend and problem, with ratios to alddp (same run)");
  AddCompareOptions(cmd, args.get());
  cmd->callback([args] {
    std::cout << (args->cold ? "cold: a fresh solver object per solve\n"
                             : "steady state: one solver object per backend, reused\n")
              << BenchTable(RunCompareArgs(*args));
  });
}

}  // namespace

SC_REGISTER_COMMAND(bench, "bench", Setup);

}  // namespace spatialchain::cli
