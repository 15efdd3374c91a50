// One closed-loop episode: world → sensor → Observation → Controller → command → plant →
// ground truth → log, with the task's stage switching and the metrics of SPEC §5.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/controller.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace report {
struct ReplayData;
}

struct EpisodeOptions {
  std::optional<std::string> controller;  // overrides the scenario's controller.id
  std::optional<std::string> backend;     // overrides the scenario's controller.backend
  bool record_steps = true;
  // Record what the report's 3-D replay needs (EpisodeResult::replay): link poses, the cloud
  // (at most replay_cloud_points per tick), the regions (spatial-chain controller), clearance.
  bool record_replay = false;
  int replay_cloud_points = 400;
  bool force_solver_failure = false;  // test hook (spatial-chain controller): every solve fails
  int max_steps = -1;                 // < 0: until the time limit
  // Called after every control tick with the step index (e.g. to snap the tick's problem).
  std::function<void(int step, const Controller&, const ControlCommand&)> on_step;
};

struct StepRecord {
  double t = 0.0;
  ChainConfiguration config;  // at the start of the step
  Eigen::VectorXd u;          // applied (after delay, noise and clipping)
  bool stopped = false;       // the controller's command of this tick was a stop
  double scale = 1.0;
  std::string status;
  std::string solver_id;  // the backend that answered this tick
  int iterations = 0;
  StepTiming timing;
  bool overrun = false;  // the control step took longer than the period
  bool stuck = false, recovering = false;
  bool clipped = false;    // the plant clipped the applied command (velocity or position)
  double clearance = 0.0;  // ground-truth minimum over the period
  int stage = 0;           // index of the current task target / goal
  int relaxed_links = 0;
  int cloud_points = 0;
  int clamped_planes = 0;
  double region_clearance = 0.0;
  double detour_deg = 0.0;
  double plan_slack = 0.0;  // ControlCommand::plan_slack [m]
};

inline constexpr double kSlackTickThreshold = 1e-3;  // [m]

struct EpisodeResult {
  std::string scenario, controller, backend;
  bool success = false;
  bool contact = false;
  std::string termination;   // "goal reached", "contact ...", "time limit", ...
  double time = 0.0;         // simulated time at the end
  double path_length = 0.0;  // base path (base goal) or tool path (tool targets)
  double min_clearance = 0.0;
  // At the end: base to goal (base tasks), or tool to the position of the first stage not
  // reached (0 when all are) [m]: tells a slow run (near the goal at the time limit) from a
  // stalled one.
  double goal_distance = 0.0;
  double step_p50_ms = 0.0, step_p99_ms = 0.0, solve_p50_ms = 0.0;
  // Offline planning at Reset (planning controllers; wall time, not a control step).
  double planning_ms = 0.0;
  int steps = 0, solve_failures = 0, stops = 0, stages_reached = 0;
  int overruns = 0;         // control steps longer than the period
  int stuck_events = 0;     // the controller found itself stuck (ControlCommand::stuck)
  double stuck_time = 0.0;  // [s] in stuck windows and recovery manoeuvres
  // Soft-constraint controllers: ticks whose plan lets a sphere past its plane by more than
  // kSlackTickThreshold (the paper's "slack contacts", in the plan, not the ground truth), and
  // the largest such slack [m].
  int slack_ticks = 0;
  double max_plan_slack = 0.0;
  int velocity_clips = 0, position_clips = 0;  // plant clips of the applied command
  // The first contact (ground truth): kind "obstacle" | "floor" | "self", the body and URDF
  // link, and the obstacle's label, "floor" or the other link.
  std::string contact_body, contact_link, contact_obstacle, contact_kind;
  double contact_time = 0.0;
  long checked_intervals = 0;       // ground-truth sub-intervals (conservative advancement)
  double ground_truth_ms = 0.0;     // wall time spent in the ground truth
  ChainConfiguration final_config;  // the true configuration at `time` (last row of steps.csv)
  std::vector<StepRecord> log;
  std::shared_ptr<report::ReplayData> replay;  // with EpisodeOptions::record_replay
};

// Throws std::invalid_argument when the start pose is in collision (naming link and obstacle)
// or the scenario does not fit the robot.
EpisodeResult RunEpisode(const Scenario& scenario, const EpisodeOptions& options = {});

void WriteEpisodeSummaryJson(const EpisodeResult& r, const std::string& path);
void WriteEpisodeStepsCsv(const EpisodeResult& r, const std::string& path);
// summary.json, steps.csv, replay.json (when recorded) and report.html into `dir`; returns the
// report's path ("" when the report could not be written: the reason goes to *warning).
std::string WriteEpisodeFolder(const EpisodeResult& r, const std::string& dir,
                               std::string* warning = nullptr);
std::string FormatEpisodeSummary(const EpisodeResult& r);

}  // namespace spatialchain
