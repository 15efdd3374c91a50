// One closed-loop episode: controller + kinematic simulation + ground truth + metrics.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/apps/controller.h"
#include "spatialchain/apps/scenario.h"

namespace spatialchain {

struct EpisodeOptions {
  std::optional<std::string> backend;  // overrides the scenario's controller.backend
  bool record_steps = true;
  bool force_solver_failure = false;   // test hook: every solve fails
  int max_steps = -1;                  // < 0: until the time limit
  // Called after every control tick with the step index (e.g. to snap the tick's problem).
  std::function<void(int step, const ReactiveController&, const ControlCommand&)> on_step;
};

struct StepRecord {
  double t = 0.0;
  ChainConfiguration config;  // at the start of the step
  Eigen::VectorXd u;          // applied (after delay and noise)
  bool stopped = false;
  double scale = 1.0;
  std::string status;
  int iterations = 0;
  double step_us = 0.0, solve_us = 0.0, regions_us = 0.0, perception_us = 0.0;
  double clearance = 0.0;  // ground-truth minimum over the step's sub-steps
  int stage = 0;           // index of the current task target / goal
  int relaxed_links = 0;   // links that already crossed their new region (ControlCommand)
  int cloud_points = 0;
  int clamped_planes = 0;
  double region_clearance = 0.0;
  double detour_deg = 0.0;
};

struct EpisodeResult {
  std::string scenario, backend;
  bool success = false;
  bool contact = false;
  std::string termination;  // "goal reached", "contact ...", "time limit", ...
  double time = 0.0;        // simulated time at the end
  double path_length = 0.0;  // base path (base goal) or tool path (tool targets)
  double min_clearance = 0.0;
  double step_p50_ms = 0.0, step_p99_ms = 0.0, solve_p50_ms = 0.0;
  int steps = 0, solve_failures = 0, stops = 0, stages_reached = 0;
  std::string contact_body, contact_obstacle;
  std::vector<StepRecord> log;
};

// Throws std::invalid_argument when the start pose is in collision (naming link and obstacle)
// or the scenario does not fit the robot.
EpisodeResult RunEpisode(const Scenario& scenario, const EpisodeOptions& options = {});

void WriteEpisodeSummaryJson(const EpisodeResult& r, const std::string& path);
void WriteEpisodeStepsCsv(const EpisodeResult& r, const std::string& path);
std::string FormatEpisodeSummary(const EpisodeResult& r);

// Carrot on a polyline: the point `lookahead` ahead of the projection of `p`, searching only
// from `*progress` − 0.5 m on (the progress never moves back); returns the arc length too.
Eigen::Vector3d CarrotOnPolyline(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p,
                                 double lookahead, double max_arc, double* progress);

}  // namespace spatialchain
