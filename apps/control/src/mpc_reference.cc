#include "spatialchain/control/mpc_reference.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace spatialchain {

bool MpcReferenceOptions::IsValid(std::string* why) const {
  auto ok = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (ok(base_speed) && ok(tool_speed)) return true;
  if (why) {
    *why = "reference speeds must be finite and > 0, got base " + std::to_string(base_speed) +
           ", tool " + std::to_string(tool_speed);
  }
  return false;
}

std::vector<TimeDomainReference> MpcHorizonReferences(ReferenceTracker* tracker, const Task& task,
                                                      int stage,
                                                      const Eigen::Vector3d& tracked_point,
                                                      const std::vector<double>& dts,
                                                      const MpcReferenceOptions& options) {
  tracker->Next(tracked_point, stage, 0.0);  // moves the progress to the projection
  const double s0 = tracker->progress(), end = tracker->StageEnd(stage);
  const double v = task.base_task() ? options.base_speed : options.tool_speed;
  const int k_target = std::clamp(stage, 0, std::max(0, static_cast<int>(task.targets.size()) - 1));
  std::vector<TimeDomainReference> refs(dts.size() + 1);
  double t = 0.0;
  for (std::size_t k = 0; k < refs.size(); ++k) {
    if (k > 0) t += dts[k - 1];
    const double s = std::min(s0 + v * t, end);
    const Eigen::Vector3d p = tracker->PointAt(s);
    TimeDomainReference& r = refs[k];
    if (task.base_task()) {
      // Heading of the path around s (a short chord: polylines have no tangent at vertices).
      const Eigen::Vector3d a = tracker->PointAt(std::max(0.0, s - 0.05));
      const Eigen::Vector3d b = tracker->PointAt(s + 0.05);
      const Eigen::Vector2d d = (b - a).head<2>();
      r.path_heading = d.norm() > 1e-9 ? std::atan2(d.y(), d.x())
                                       : (k ? refs[k - 1].path_heading : task.start_base.z());
      r.base = Eigen::Vector3d(p.x(), p.y(), r.path_heading);
    } else {
      Eigen::Isometry3d pose = task.targets[k_target].tool_pose;
      pose.translation() = p;
      r.tool = pose;
    }
  }
  return refs;
}

Eigen::Vector3d MpcTrackedPoint(const Task& task, const ChainConfiguration& measured,
                                const Eigen::Vector3d& tool) {
  return task.base_task() ? Eigen::Vector3d(measured.x, measured.y, 0.0) : tool;
}

void SetMpcReferences(ReferenceTracker* tracker, const Task& task, int stage,
                      const Eigen::Vector3d& tracked_point, const MpcReferenceOptions& options,
                      TimeDomainTask* time_task, ControlCommand* cmd) {
  time_task->references =
      MpcHorizonReferences(tracker, task, stage, tracked_point, time_task->dts, options);
  const TimeDomainReference& next = time_task->references[1];
  if (next.base) cmd->carrot = next.base->head<2>();
  if (next.tool) cmd->tool_carrot = next.tool->translation();
}

}  // namespace spatialchain
