// rows.json of an experiment folder (README "File formats"): what episodes.csv lacks for the
// report — the control period and the step-time distribution of every row — and the name of
// each episode's folder, so the report can link the replays.
#pragma once

#include <string>
#include <vector>

namespace spatialchain::report {

struct ExperimentRowRecord {
  std::string protocol, controller = "ours", backend;
  double density = 0.0;
  double period_ms = 0.0;
  std::vector<double> step_ms;  // every step of every episode of the row (stored as a CDF)
};

// Writes rows.json: per row the 101 quantiles (0, 0.01, ..., 1) of step_ms and the period.
void WriteExperimentRows(const std::vector<ExperimentRowRecord>& rows, const std::string& path);

// The folder (relative to the experiment folder) where an episode's simulate-style output goes,
// e.g. "episodes/ours-alddp-d0.7-p1-r03"; a density <= 0 (multifaceted) is left out.
std::string EpisodeFolderName(const std::string& controller, const std::string& backend,
                              double density, int pair, int rep);

}  // namespace spatialchain::report
