// spatialchain gradcheck: every model of the chosen problems (propagation, residuals,
// constraints in every form and α method the shapes allow, condensed derivatives) against
// central finite differences on the state manifolds (sos/gradcheck.h). Exit code 1 on failure.
#include <cmath>
#include <iostream>
#include <sstream>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "spatialchain/compare/closed_loop_problems.h"
#include "command.h"
#include "json_io.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/sim/scenario.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sos/gradcheck.h"

namespace spatialchain::cli {
namespace {

struct GradcheckArgs {
  std::string robot, sidecar, problems = "all", scenario;
  int samples = GradcheckOptions{}.samples;
  int sos_samples = GradcheckOptions{}.sos_samples;
  double tolerance = NumDiffOptions{}.tolerance;
  unsigned seed = 1;
  int sample = -1;
  bool no_sos = false;
  bool json = false;
  bool verbose = false;
};

std::vector<NamedProblem> Problems(const GradcheckArgs& a) {
  if (!a.scenario.empty()) {
    if (!a.robot.empty() || !a.sidecar.empty()) {
      throw UsageError(
          "--scenario: the problems use the scenario's robot (drop --robot/--sidecar)");
    }
    try {
      SnapOptions so;
      so.every = 10;
      so.max_problems = 2;
      return SnapClosedLoopProblems(LoadScenario(a.scenario), so);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--scenario: ") + e.what());
    }
  }
  RobotLoadOptions lo;
  lo.sidecar = a.sidecar;
  const RobotModel robot = LoadRobotModel(a.robot.empty() ? DefaultRobotPath() : a.robot, lo);
  std::vector<std::string> sets = {a.problems};
  if (a.problems == "all") sets = ProblemSetNames();
  std::vector<NamedProblem> out;
  for (const auto& s : sets) {
    try {
      for (auto& p : MakeProblemSet(robot, s)) out.push_back(std::move(p));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--problems: ") + e.what() + " or all");
    }
  }
  return out;
}

std::string StageText(const ModelReport& m) {
  return m.stage < 0 ? std::string("all") : std::to_string(m.stage);
}

nlohmann::json Num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void PrintJson(const GradcheckReport& report, const GradcheckOptions& o) {
  nlohmann::json j;
  j["seed"] = o.seed;
  j["tolerance"] = {{"closed_form", o.numdiff.tolerance}, {"sos", o.sos_numdiff.tolerance}};
  j["models"] = nlohmann::json::array();
  for (const ModelReport& m : report.models) {
    j["models"].push_back(
        {{"name", m.problem + "/" + m.name},
         {"problem", m.problem},
         {"model", m.name},
         {"stage", m.stage < 0 ? nlohmann::json(nullptr) : nlohmann::json(m.stage)},
         {"samples", m.samples},
         {"max_rel_error", Num(m.max_rel_error)},
         {"kinks", m.kinks},
         {"pass", m.pass},
         {"worst",
          {{"sample", m.worst_sample},
           {"entry", m.worst_entry},
           {"x", json_io::ToJson(m.worst_x)},
           {"u", json_io::ToJson(m.worst_u)}}}});
  }
  j["pass"] = report.pass;
  std::cout << j.dump(2) << "\n";
}

std::string VectorText(const Eigen::VectorXd& v) {
  std::ostringstream os;
  for (int i = 0; i < v.size(); ++i) os << (i ? "," : "") << fmt::format("{:.17g}", v[i]);
  return os.str();
}

void PrintText(const GradcheckReport& report, const GradcheckOptions& o, bool verbose) {
  std::cout << fmt::format(
      "gradcheck: seed {}, pass at relative error <= {:g} (closed form) / {:g} (SOS)\n", o.seed,
      o.numdiff.tolerance, o.sos_numdiff.tolerance);
  std::cout << fmt::format("{:<5} {:<20} {:>5}  {:<40} {:>7} {:>10}  {:<14} {:>6} {:>5}\n", "",
                           "problem", "stage", "model", "samples", "max rel", "at", "sample",
                           "kinks");
  int failed = 0;
  for (const ModelReport& m : report.models) {
    failed += m.pass ? 0 : 1;
    std::cout << fmt::format("{:<5} {:<20} {:>5}  {:<40} {:>7} {:>10.3g}  {:<14} {:>6} {:>5}\n",
                             m.pass ? "ok" : "FAIL", m.problem, StageText(m), m.name, m.samples,
                             m.max_rel_error, m.worst_entry.substr(0, 60), m.worst_sample, m.kinks);
    if (!m.pass || verbose) {
      std::cout << fmt::format("      replay: --seed {} --sample {}   x = [{}]   u = [{}]\n",
                               o.seed, m.worst_sample, VectorText(m.worst_x),
                               VectorText(m.worst_u));
    }
  }
  std::cout << fmt::format("{} models, {} failed\n", report.models.size(), failed);
}

void Run(const GradcheckArgs& a) {
  GradcheckOptions o;
  o.samples = a.samples;
  o.sos_samples = a.sos_samples;
  o.seed = a.seed;
  o.sample = a.sample;
  o.sos = !a.no_sos;
  o.numdiff.tolerance = a.tolerance;
  std::string why;
  if (!o.IsValid(&why)) throw UsageError(why);
  std::vector<CheckableModel> models;
  for (const NamedProblem& p : Problems(a)) {
    for (auto& m : ProblemModels(p.name, p.problem, o)) models.push_back(std::move(m));
  }
  const GradcheckReport report = RunGradcheck(models, o);
  if (a.json) {
    PrintJson(report, o);
  } else {
    PrintText(report, o, a.verbose);
  }
  if (report.ExitCode() != 0) throw std::runtime_error("gradcheck: a model failed (see above)");
}

void Setup(CLI::App& top) {
  auto a = std::make_shared<GradcheckArgs>();
  CLI::App* cmd = top.add_subcommand(
      "gradcheck",
      "Check every model's derivatives against finite differences (exit 1 on failure)");
  cmd->add_option("--robot", a->robot, "URDF file (default: data/robots/gen3_mobile.urdf)");
  cmd->add_option("--sidecar", a->sidecar,
                  "sidecar YAML (default: <urdf>.sidecar.yaml if present; 'none' to skip)");
  auto* problems =
      cmd->add_option("--problems", a->problems, "problem set: default, collision or all")
          ->capture_default_str();
  cmd->add_option("--scenario", a->scenario,
                  "scenario file: check the problems of two snapped closed-loop ticks instead")
      ->excludes(problems);
  cmd->add_option("--samples", a->samples, "random points per model")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sos-samples", a->sos_samples, "at most this many points per SOS model")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tolerance", a->tolerance,
                  "pass threshold of the closed-form models' relative error")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "seed of the points")->capture_default_str();
  cmd->add_option("--sample", a->sample, "replay only this sample of every model")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-sos", a->no_sos, "skip the SOS variants of the collision constraints");
  cmd->add_flag("--verbose", a->verbose, "print every model's worst point");
  cmd->add_flag("--json", a->json, "machine-readable output");
  cmd->callback([a] { Run(*a); });
}

}  // namespace

SC_REGISTER_COMMAND(gradcheck, "gradcheck", Setup);

}  // namespace spatialchain::cli
