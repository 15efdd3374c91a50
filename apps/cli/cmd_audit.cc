// spatialchain audit: replay a logged trajectory through the ground truth alone.
#include <cmath>
#include <iostream>
#include <optional>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.h"
#include "set_option.h"
#include "spatialchain/sim/audit.h"

namespace spatialchain::cli {
namespace {

struct AuditArgs {
  std::string scenario;
  std::string steps;
  bool json = false;
  int seed = -1;
  int pair = -1;
  double density = 0.0;
  std::vector<std::string> set;
};

nlohmann::json Num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void PrintJson(const AuditResult& r) {
  nlohmann::json contacts = nlohmann::json::array();
  for (const Contact& c : r.contacts) {
    contacts.push_back({{"t", c.time},
                        {"link", c.link},
                        {"body", c.body},
                        {"obstacle", c.other},
                        {"kind", c.kind}});
  }
  nlohmann::json j = {{"contacts", contacts},
                      {"min_clearance", Num(r.min_clearance)},
                      {"checked_intervals", r.checked_intervals},
                      {"rows", r.rows},
                      {"warnings", r.warnings},
                      {"allowed_pairs", r.allowed_pairs}};
  std::cout << j.dump(2) << "\n";
}

void PrintText(const AuditResult& r, const std::string& steps) {
  std::cout << fmt::format("audit of {}: {} rows, {} ground-truth intervals checked\n", steps,
                           r.rows, r.checked_intervals);
  for (const std::string& w : r.warnings) std::cout << "  warning: " << w << "\n";
  for (const Contact& c : r.contacts) {
    std::cout << fmt::format("  contact t={:.4f} s  {}  {} ({}) with {}\n", c.time, c.kind, c.link,
                             c.body, c.kind == "floor" ? "the floor" : "'" + c.other + "'");
  }
  std::cout << fmt::format("  {} contact(s); min clearance to obstacles {}\n", r.contacts.size(),
                           std::isfinite(r.min_clearance) ? fmt::format("{:.4f} m", r.min_clearance)
                                                          : std::string("> cull distance"));
}

void Run(const AuditArgs& a) {
  AuditResult r;
  try {
    std::optional<unsigned> seed;
    if (a.seed >= 0) seed = static_cast<unsigned>(a.seed);
    Scenario sc = LoadScenario(a.scenario, seed, ScenarioOverridesOf(a.set));
    if (a.pair != -1 || a.density > 0.0) SetForestEpisode(&sc, a.density, a.pair);
    r = AuditScenarioLog(sc, a.steps);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (a.json) {
    PrintJson(r);
  } else {
    PrintText(r, a.steps);
  }
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<AuditArgs>();
  CLI::App* cmd = top.add_subcommand(
      "audit", "Replay a logged trajectory through the ground truth and list every contact");
  cmd->add_option("--scenario", args->scenario, "scenario YAML (robot and obstacles)")->required();
  cmd->add_option("--steps", args->steps,
                  "steps.csv of `simulate --out`, or a CSV with columns t, x, y, yaw, q1..qn first")
      ->required();
  cmd->add_flag("--json", args->json, "JSON: {contacts, min_clearance, checked_intervals}");
  AddSetOption(cmd, &args->set);
  cmd->add_option("--seed", args->seed, "as for simulate: replaces every generator seed");
  cmd->add_option("--pair", args->pair, "as for simulate: forest start-goal pair 0-2");
  cmd->add_option("--density", args->density, "as for simulate: forest cubes per m^2")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(audit, "audit", Setup);

}  // namespace spatialchain::cli
