// The time-varying references of the MPC baselines (BASELINES §0, ours): knot k tracks
// r(t_k) = P(s₀ + v_ref·t_k) on the task's reference polyline, where s₀ is the projection of
// the tracked point (the base in base tasks, the tool otherwise) and every arc is clamped at the
// present stage's target. Base knots get the path heading as yaw and lag/contour frame; tool
// knots the stage target's orientation.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/controller.h"
#include "spatialchain/control/reference_tracker.h"
#include "spatialchain/control/task.h"
#include "spatialchain/formulation/time_domain_problem.h"

namespace spatialchain {

struct MpcReferenceOptions {
  double base_speed = 0.4;  // v_ref [m/s] along the base reference
  double tool_speed = 0.2;  // along the tool reference

  bool IsValid(std::string* why) const;
};

// References for knots 0 … dts.size() (entry 0 is the present point). Advances the tracker's
// progress to the projection of `tracked_point` (base xy with z = 0, or the tool position).
std::vector<TimeDomainReference> MpcHorizonReferences(ReferenceTracker* tracker, const Task& task,
                                                      int stage,
                                                      const Eigen::Vector3d& tracked_point,
                                                      const std::vector<double>& dts,
                                                      const MpcReferenceOptions& options);

// The point an MPC tracks: the base (xy, z = 0) in base tasks, else the tool position `tool`.
Eigen::Vector3d MpcTrackedPoint(const Task& task, const ChainConfiguration& measured,
                                const Eigen::Vector3d& tool);

// This tick's references into `time_task->references` (MpcHorizonReferences over its dts) and
// knot 1's base / tool point as the command's carrot diagnostics.
void SetMpcReferences(ReferenceTracker* tracker, const Task& task, int stage,
                      const Eigen::Vector3d& tracked_point, const MpcReferenceOptions& options,
                      TimeDomainTask* time_task, ControlCommand* cmd);

}  // namespace spatialchain
