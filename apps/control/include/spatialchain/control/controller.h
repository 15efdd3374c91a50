// One interface for every closed-loop method (ours and the paper's rivals): a controller is
// Reset with the task and the start configuration, then Stepped once per control period with
// what a robot has — an Observation — and returns a command. It never sees the world: the
// simulator (apps/sim) owns the world and the ground truth; this library does not link it.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/prior_map.h"
#include "spatialchain/control/settings.h"
#include "spatialchain/control/task.h"
#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/regions/point_cloud.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {

// What the robot knows at the start of a control tick.
struct Observation {
  double time = 0.0;
  ChainConfiguration measured;                  // joint encoders + base localisation
  PointCloud cloud = PointCloud(3, 0);          // this tick's sensor output (world frame)
  std::vector<Eigen::Vector3d> sensor_origins;  // where the cloud was seen from
  int stage = 0;  // index of the task target being pursued (tool tasks); the simulator's count
};

// Where the time of one control step went [µs].
struct StepTiming {
  double perception_us = 0.0;  // cloud → k-d tree (and maps the controller keeps)
  double regions_us = 0.0;
  double setup_us = 0.0;  // problem + constraint set-up
  double solve_us = 0.0;
  double total_us = 0.0;
};

struct ControlCommand {
  Eigen::VectorXd u;      // stacked controls (base body v_x, v_y, ω, then q̇) for one period
  bool stopped = false;   // safe fallback taken (u = 0)
  double scale = 1.0;     // fraction of the solver's command applied
  std::string reason;     // why stopped / scaled
  std::string solver_id;  // the backend that answered ("" for a controller without one)
  SolveStatus status = SolveStatus::kNumericalFailure;
  int iterations = 0;
  double max_violation = 0.0;  // of the solved problem
  double cost = 0.0;
  bool overrun = false;     // the step took longer than the control period
  bool stuck = false;       // the controller finds itself stuck (no progress) at this tick
  bool recovering = false;  // it is carrying out a recovery manoeuvre
  StepTiming timing;
  int cloud_points = 0;
  // Diagnostics of the spatial-chain controller (zero for others).
  int unusable_regions = 0;
  Eigen::Vector2d carrot = Eigen::Vector2d::Zero();  // base carrot used (after the local guide)
  Eigen::Vector3d tool_carrot = Eigen::Vector3d::Zero();  // tool carrot used (after the guide)
  double detour_deg = 0.0;        // angle between the guided and the plain carrot
  int relaxed_links = 0;          // links already crossing their new region (rows relaxed)
  int clamped_planes = 0;         // region planes held back by a link (closer than the shift)
  double region_clearance = 0.0;  // min over links of the regions' guaranteed clearance [m]
  // Soft-constraint controllers (Coupled-MPC's σ): the largest slack of the plan this tick, by
  // how much it lets a sphere past its plane [m]; 0 for the others.
  double plan_slack = 0.0;
};

// Offline planning done at Reset by a planning controller (RRT): its wall time and outcome.
// Planning is not a control step: it is reported apart from the step times.
struct PlanningReport {
  bool planned = false;  // the controller planned at all
  bool success = true;
  double ms = 0.0;
  std::string reason;  // why the plan failed ("plan_fail: ...")
};

// Turns `cmd` into the safe fallback (u = 0, scale 0, stopped, `reason`), keeping its
// diagnostics (timing, status, solver, carrot, ...) for the log.
void MakeStop(ControlCommand* cmd, const std::string& reason);

class Controller {
 public:
  virtual ~Controller();
  virtual std::string id() const = 0;
  const RobotModel& robot() const { return robot_; }
  double dt() const { return dt_; }

  // Starts a new task from `start` (validated against the robot; throws std::invalid_argument).
  void Reset(const Task& task, const ChainConfiguration& start);
  // One control tick. Checks the observation's sizes (std::invalid_argument, expected vs got);
  // a numerical failure or an exception inside the method is a stop, never a throw.
  ControlCommand Step(const Observation& observation);
  // The same into `cmd`, whose storage (u, strings) a controller may reuse from the last tick:
  // a warmed-up spatial-chain step then allocates nothing for its command.
  void Step(const Observation& observation, ControlCommand* cmd);
  const Task& task() const { return task_; }

  // Offline controllers get the full map before Reset (the paper's RRT setting). Defaults: no
  // map wanted, SetPriorMap ignores it.
  virtual bool wants_prior_map() const;
  virtual void SetPriorMap(const PriorMap& map);
  // The planning of the last Reset (default: nothing planned).
  virtual PlanningReport planning() const;

 protected:
  Controller(const RobotModel& robot, double dt);
  virtual void DoReset(const Task& task, const ChainConfiguration& start) = 0;
  virtual ControlCommand DoStep(const Observation& observation) = 0;
  // Into a command of an earlier tick (any content); default: *cmd = DoStep(observation).
  virtual void DoStepInto(const Observation& observation, ControlCommand* cmd);
  // A stopped command of the right size with `reason`.
  ControlCommand Stop(const std::string& reason) const;

 private:
  const RobotModel& robot_;
  double dt_;
  Task task_;
  bool reset_ = false;
};

// The registry: built-in controllers and those registered at run time (e.g. by a test).
using ControllerFactory = std::function<std::unique_ptr<Controller>(
    const RobotModel&, const ControllerSettings&, const PerceptionSettings&)>;
void RegisterController(const std::string& id, ControllerFactory factory);
std::vector<std::string> ControllerIds();
// Throws std::invalid_argument for an unknown id (listing the known ones) or bad settings.
std::unique_ptr<Controller> MakeController(const std::string& id, const RobotModel& robot,
                                           const ControllerSettings& settings,
                                           const PerceptionSettings& perception);

}  // namespace spatialchain
