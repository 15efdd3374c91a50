// The RRT baseline (BASELINES.md §1; the paper's "RRT" row): offline, with the full map given
// as a prior map. At Reset it plans a whole-body path (RrtPlanner) — forest: to the goal base
// pose with the start arm posture; multifaceted: stage by stage to collision-free IK solutions
// of the stage poses — times it within the velocity limits, and then tracks it in the loop
// with u = q̇_ref + k (q_ref − q). Planning is not a control step (not real-time): its time is
// reported apart (planning()). A failed plan stops the robot with reason "plan_fail: ...".
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/rrt_planner.h"
#include "spatialchain/control/whole_body_ik.h"

namespace spatialchain {

struct RrtOptions {
  RrtPlannerOptions planner;
  IkOptions ik;                 // multifaceted stage goals
  double speed_fraction = 0.9;  // segment time = max_i |Δq_i| / (speed_fraction · v_max,i)
  double feedback_gain = 2.0;   // k [1/s]
  double stage_hold = 0.25;     // pause at each reached stage pose [s] (ours: the stage check
                                // samples the tool once per period)
  bool IsValid(std::string* why) const;
};

// A piecewise-linear reference through `vertices` at `times` (strictly increasing from 0,
// equal neighbours allowed for holds).
struct TimedPath {
  std::vector<ChainConfiguration> vertices;
  std::vector<double> times;
  // Linear interpolation, clamped to the ends.
  ChainConfiguration At(double t) const;
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

// Segment times max(|Δxy| / (f·min(v_x, v_y)), |Δyaw| / (f·ω_max), max_i |Δq_i| / (f·q̇_max,i)):
// the base translation is limited in norm, so that its body-frame components stay within
// both limits whatever the yaw. `holds[k]` > 0 adds a pause at vertex k.
TimedPath TimePath(const RobotModel& robot, const std::vector<ChainConfiguration>& vertices,
                   double speed_fraction, const std::vector<double>& holds = {});

class RrtController final : public Controller {
 public:
  static constexpr const char* kId = "rrt";
  // Throws std::invalid_argument for bad options.
  RrtController(const RobotModel& robot, double dt, const RrtOptions& options);
  ~RrtController() override;
  std::string id() const override { return kId; }

  bool wants_prior_map() const override { return true; }
  void SetPriorMap(const PriorMap& map) override;
  PlanningReport planning() const override;

  // After a successful Reset: the timed reference, and the largest distance so far between a
  // body origin (or the tool) at the measured and at the reference configuration [m].
  const TimedPath& reference() const;
  double max_tracking_error() const;

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override;
  ControlCommand DoStep(const Observation& observation) override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
