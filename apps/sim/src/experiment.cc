#include "spatialchain/sim/experiment.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/statistics.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

struct Job {
  EpisodeRow row;
  Scenario scenario;
};

std::string ScenarioFile(const ExperimentOptions& o, const std::string& name) {
  return (o.scenario_dir.empty() ? DataPath("scenarios/" + name) : o.scenario_dir + "/" + name);
}

// Every (controller, backend) runs the same episodes (same seeds): rows are paired.
std::vector<Job> MakeJobs(const ExperimentOptions& o) {
  std::vector<Job> protocol;
  for (const EpisodeSpec& spec : ProtocolEpisodes(o)) {
    Job j;
    j.scenario = EpisodeScenario(spec, o.overrides);
    j.row.protocol = spec.protocol;
    j.row.density = spec.density;
    // Columns: the density column holds the file's column density.
    if (spec.protocol == "columns") j.row.density = j.scenario.forest->density;
    j.row.pair = spec.pair;
    j.row.rep = spec.rep;
    j.row.seed = spec.seed;
    protocol.push_back(std::move(j));
  }
  if (!o.robot.empty()) {
    for (Job& j : protocol) SetScenarioRobot(&j.scenario, o.robot, o.robot_sidecar);
  }
  std::vector<Job> jobs;
  for (const auto& controller : o.controllers) {
    for (const auto& backend : o.backends) {
      for (Job j : protocol) {
        j.row.controller = controller;
        j.row.backend = backend;
        j.scenario.controller.id = controller;
        j.scenario.controller.backend = backend;
        jobs.push_back(std::move(j));
      }
    }
  }
  return jobs;
}

}  // namespace

std::vector<EpisodeSpec> ProtocolEpisodes(const ExperimentOptions& o) {
  std::vector<EpisodeSpec> specs;
  auto add = [&](const std::string& file, double density, std::size_t pair, int rep,
                 unsigned seed) {
    specs.push_back({o.protocol, file, density, static_cast<int>(pair), rep, seed});
  };
  const std::size_t pairs = ForestStartGoalPairs().size();
  if (o.protocol == "forest") {
    for (std::size_t d = 0; d < o.densities.size(); ++d) {
      const double density = o.densities[d];
      const std::string file =
          ScenarioFile(o, density < 0.55 ? "forest_d04.yaml" : "forest_d07.yaml");
      // Every (density, pair, rep) has its own forest.
      for (std::size_t p = 0; p < pairs; ++p) {
        for (int rep = 0; rep < o.reps; ++rep) {
          add(file, density, p, rep, static_cast<unsigned>(o.seed_base + 10000 * d + 1000 * p + rep));
        }
      }
    }
  } else if (o.protocol == "crossing") {
    for (std::size_t k = 0; k < o.people.size(); ++k) {
      for (int rep = 0; rep < o.reps; ++rep) {
        add(ScenarioFile(o, "crossing.yaml"), o.people[k], 0, rep,
            static_cast<unsigned>(o.seed_base + 10000 * k + rep));
      }
    }
  } else if (o.protocol == "columns") {
    for (int rep = 0; rep < o.reps; ++rep) {
      for (std::size_t p = 0; p < pairs; ++p) {
        add(ScenarioFile(o, "forest_columns.yaml"), 0.0, p, rep,
            static_cast<unsigned>(o.seed_base + 1000 * p + rep));
      }
    }
  } else {
    const std::string file =
        o.protocol == "scenario" ? o.scenario_file : ScenarioFile(o, "multifaceted.yaml");
    for (int rep = 0; rep < o.reps; ++rep) add(file, 0.0, 0, rep, o.seed_base + rep);
  }
  return specs;
}

Scenario EpisodeScenario(const EpisodeSpec& spec, const ScenarioOverrides& overrides) {
  Scenario sc = LoadScenario(spec.scenario_file, spec.seed, overrides);
  if (spec.protocol == "forest") {
    SetForestEpisode(&sc, spec.density, spec.pair);
  } else if (spec.protocol == "columns") {
    SetForestEpisode(&sc, 0.0, spec.pair);
  } else if (spec.protocol == "crossing") {
    if (!sc.crossing) throw std::invalid_argument(spec.scenario_file + " has no world.crossing");
    sc.crossing->people = static_cast<int>(spec.density);
    RegenerateCrossing(&sc);
  }
  return sc;
}

bool ExperimentOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (protocol != "forest" && protocol != "multifaceted" && protocol != "crossing" &&
      protocol != "columns" && protocol != "scenario") {
    return fail("protocol must be forest, multifaceted, crossing, columns or scenario, got '" +
                protocol + "'");
  }
  if ((protocol == "scenario") != !scenario_file.empty()) {
    return fail("a scenario file goes with protocol scenario (and only with it), got protocol '" +
                protocol + "' and file '" + scenario_file + "'");
  }
  for (const ScenarioOverride& s : overrides) {
    if (s.key == "controller.id" || s.key == "controller.backend") {
      return fail("override " + s.key + " would be replaced by every row's controller and "
                  "backend: use the controllers / backends lists (--controllers, --backends)");
    }
  }
  if (protocol == "crossing" && people.empty()) return fail("crossing: no people counts");
  for (int k : people) {
    if (k < 0 || k > 1000) return fail("crossing: people must be in 0..1000, got " + std::to_string(k));
  }
  if (robot.empty() && !robot_sidecar.empty()) {
    return fail("a robot sidecar ('" + robot_sidecar + "') needs a robot (--robot URDF)");
  }
  if (reps < 1) return fail("reps must be >= 1");
  if (jobs < 1) return fail("jobs must be >= 1");
  if (backends.empty()) return fail("no backends");
  if (controllers.empty()) return fail("no controllers");
  const auto controller_ids = ControllerIds();
  for (const auto& c : controllers) {
    if (std::find(controller_ids.begin(), controller_ids.end(), c) == controller_ids.end())
      return fail("unknown controller '" + c + "'");
  }
  const auto ids = SolverIds();
  for (const auto& b : backends) {
    if (std::find(ids.begin(), ids.end(), b) == ids.end()) return fail("unknown backend '" + b + "'");
  }
  return true;
}

ExperimentReport RunExperiment(const ExperimentOptions& o,
                               const std::function<void(int, int)>& progress) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("experiment: " + why);
  std::vector<Job> jobs = MakeJobs(o);
  ExperimentReport report;
  std::vector<std::vector<double>> step_times(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto worker = [&]() {
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      EpisodeOptions eo;
      eo.max_steps = o.max_steps;
      try {
        EpisodeResult r = RunEpisode(jobs[i].scenario, eo);
        for (const auto& s : r.log) step_times[i].push_back(s.timing.total_us * 1e-3);
        if (!o.keep_step_logs) r.log.clear();
        jobs[i].row.result = std::move(r);
      } catch (const std::exception& e) {
        jobs[i].row.error = e.what();
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, static_cast<int>(jobs.size()));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::min<int>(o.jobs, static_cast<int>(jobs.size())); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();

  for (auto& j : jobs) report.episodes.push_back(j.row);
  // One row per (backend, density).
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const EpisodeRow& e = jobs[i].row;
    auto it = std::find_if(report.rows.begin(), report.rows.end(), [&](const ExperimentRow& r) {
      return r.controller == e.controller && r.backend == e.backend && r.density == e.density;
    });
    if (it == report.rows.end()) {
      ExperimentRow r;
      r.protocol = e.protocol;
      r.controller = e.controller;
      r.backend = e.backend;
      r.density = e.density;
      report.rows.push_back(r);
      it = report.rows.end() - 1;
    }
  }
  for (auto& row : report.rows) {
    std::vector<double> times;
    double length = 0;
    int successes = 0;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      const EpisodeRow& e = jobs[i].row;
      if (e.controller != row.controller || e.backend != row.backend || e.density != row.density)
        continue;
      ++row.episodes;
      row.period_ms = std::max(row.period_ms, 1e3 * jobs[i].scenario.controller.dt);
      if (!e.error.empty()) {
        ++row.errors;
        continue;
      }
      if (e.result.contact) ++row.contacts;
      if (e.result.success) {
        ++successes;
        length += e.result.path_length;
      }
      times.insert(times.end(), step_times[i].begin(), step_times[i].end());
    }
    row.success_rate = row.episodes ? static_cast<double>(successes) / row.episodes : 0.0;
    row.path_length = successes ? length / successes : std::numeric_limits<double>::quiet_NaN();
    row.step_p50_ms = Quantile(times, 0.5);
    row.step_p99_ms = Quantile(times, 0.99);
  }
  return report;
}

void WriteEpisodesCsv(const ExperimentReport& report, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << "protocol,controller,backend,density,pair,rep,seed,success,contact,time_s,path_length_m,"
         "min_clearance_m,step_p50_ms,step_p99_ms,solve_failures,stops,stages_reached,termination,error,"
         "planning_ms\n";
  for (const auto& e : report.episodes) {
    const EpisodeResult& r = e.result;
    std::string term = r.termination, err = e.error;
    std::replace(term.begin(), term.end(), ',', ';');
    std::replace(err.begin(), err.end(), ',', ';');
    out << fmt::format("{},{},{},{},{},{},{},{},{},{:.2f},{:.3f},{:.4f},{:.3f},{:.3f},{},{},{},\"{}\",\"{}\",{:.1f}\n",
                       e.protocol, e.controller, e.backend, e.density, e.pair, e.rep, e.seed, r.success ? 1 : 0,
                       r.contact ? 1 : 0, r.time, r.path_length, r.min_clearance, r.step_p50_ms,
                       r.step_p99_ms, r.solve_failures, r.stops, r.stages_reached, term, err,
                       r.planning_ms);
  }
}

std::string ExperimentMarkdown(const ExperimentReport& report) {
  std::string md;
  if (report.rows.empty()) return md;
  const std::string& protocol = report.rows.front().protocol;
  const bool forest = protocol == "forest" || protocol == "columns" || protocol == "crossing";
  md += forest ? std::string("| Algorithm | ") + (protocol == "crossing" ? "People" : "Density") +
                     " | Success Rate | Contacts | Path Length [m] | Real-time | "
                 "Step p50 [ms] | Step p99 [ms] |\n|---|---|---|---|---|---|---|---|\n"
               : "| Algorithm | Success Rate | Contacts | Path Length [m] | Real-time | Step p50 [ms] "
                 "| Step p99 [ms] |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : report.rows) {
    const bool realtime = r.step_p99_ms < r.period_ms;
    const std::string length = std::isnan(r.path_length) ? "n/a" : fmt::format("{:.2f}", r.path_length);
    if (forest) {
      md += fmt::format("| {} ({}) | {:.1f} | {:.2f} ({} eps) | {} | {} | {} | {:.2f} | {:.2f} |\n",
                        r.controller, r.backend, r.density, r.success_rate, r.episodes, r.contacts, length,
                        realtime ? "yes" : "no", r.step_p50_ms, r.step_p99_ms);
    } else {
      md += fmt::format("| {} ({}) | {:.2f} ({} eps) | {} | {} | {} | {:.2f} | {:.2f} |\n",
                        r.controller, r.backend,
                        r.success_rate, r.episodes, r.contacts, length, realtime ? "yes" : "no",
                        r.step_p50_ms, r.step_p99_ms);
    }
  }
  if (protocol == "crossing" || protocol == "columns") return md;
  md += forest ? "\nPaper (Table I): RRT 1 / 23.61 m, SLQ-MPC 0.9 / 28.16 m, Coupled-MPC 0.6 / "
                 "28.33 m, NEO n.a., ours 0.9 / 26.24 m.\n"
               : "\nPaper (Table II): RRT 1 / 11.25 m, SLQ-MPC 0.8 / 5.8 m, Coupled-MPC 0.6 / 7.21 m, "
                 "NEO 0.2 / 6.13 m, ours 0.95 / 5.72 m.\n";
  return md;
}

}  // namespace spatialchain
