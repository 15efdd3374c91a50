// The paper's protocols (SPEC §5): Table I (forest: 2 densities × 3 start–goal pairs × N reps)
// and Table II (multifaceted task: N reps), run in parallel over episodes.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "spatialchain/sim/episode.h"

namespace spatialchain {

struct ExperimentOptions {
  std::string protocol = "forest";  // forest | multifaceted | crossing | columns | scenario
  std::string scenario_file;        // protocol "scenario": this file, seeds seed_base + rep
  int reps = 20;
  std::vector<std::string> controllers = {"spatial-chain"};
  std::vector<std::string> backends = {"alddp"};
  // Seeds: forest seed_base + 10000·density index + 1000·pair + rep, multifaceted
  // seed_base + rep. The default (1) gives the seeds of the published figures.
  unsigned seed_base = 1;
  int jobs = 1;                     // episodes in parallel
  std::string scenario_dir;         // empty: data/scenarios
  std::vector<double> densities = {0.4, 0.7};  // forest only
  std::vector<int> people = {3, 5};            // crossing only
  // Robot override (SetScenarioRobot): every episode runs this URDF, started in its home
  // posture; empty: each scenario's own robot. robot_sidecar: "" beside the URDF, "none", PATH.
  std::string robot;
  std::string robot_sidecar;
  // Scenario key-path overrides (--set), applied to every scenario file as it is read, before the
  // protocol's own per-episode changes (forest density and start-goal pair, crossing people).
  // controller.id and controller.backend are refused here: `controllers` × `backends` name
  // them (the ablation runner, ablation.h, takes them as overrides instead).
  ScenarioOverrides overrides;
  int max_steps = -1;               // per episode (< 0: the scenario's time limit)
  bool keep_step_logs = false;      // keep every episode's step log in the report (tests)
  bool IsValid(std::string* why) const;
};

// One episode of a protocol before its controller and backend are chosen: the experiment and
// the ablation runner both enumerate these, so they run the same episodes with the same seeds.
struct EpisodeSpec {
  std::string protocol;       // forest | multifaceted | crossing | columns | scenario
  std::string scenario_file;  // resolved path
  double density = 0.0;       // forest: cubes per m²; crossing: people k; else 0
  int pair = 0, rep = 0;      // pair: forest and columns start-goal pair
  unsigned seed = 0;
};

// The protocol's episodes in their fixed order (forest: density, pair, rep; columns: rep,
// pair; crossing: k, rep; multifaceted and scenario: rep). Reads no file.
std::vector<EpisodeSpec> ProtocolEpisodes(const ExperimentOptions& options);
// The episode's scenario: the file read with the seed and `overrides`, then the protocol's own
// changes (forest density and pair, crossing people). Throws std::invalid_argument as
// LoadScenario does.
Scenario EpisodeScenario(const EpisodeSpec& spec, const ScenarioOverrides& overrides);

struct EpisodeRow {
  std::string protocol, controller, backend;
  double density = 0.0;  // forest only
  int pair = 0, rep = 0;
  unsigned seed = 0;
  EpisodeResult result;  // without the step log
  std::string error;     // a refused episode (e.g. start in collision)
};

struct ExperimentRow {
  std::string protocol, controller, backend;
  double density = 0.0;
  int episodes = 0;
  double success_rate = 0.0;
  int contacts = 0;
  double path_length = 0.0;  // mean over successful episodes (NaN when none)
  double step_p50_ms = 0.0, step_p99_ms = 0.0;  // over all steps of all episodes
  double period_ms = 0.0;  // control period; real-time = step p99 below it
  int errors = 0;
};

struct ExperimentReport {
  std::vector<EpisodeRow> episodes;
  std::vector<ExperimentRow> rows;
};

// `progress(done, total)` is called after every episode (from the worker threads, serialised).
ExperimentReport RunExperiment(const ExperimentOptions& options,
                               const std::function<void(int, int)>& progress = {});

void WriteEpisodesCsv(const ExperimentReport& report, const std::string& path);
// Markdown in the paper's format next to the paper's numbers.
std::string ExperimentMarkdown(const ExperimentReport& report);

}  // namespace spatialchain
