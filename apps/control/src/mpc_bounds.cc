#include "spatialchain/control/mpc_bounds.h"

namespace spatialchain {

void TaskBox(const Task& task, const Eigen::Vector3d& start_tool, double margin, double z_min,
             double z_max, Eigen::Vector3d* lower, Eigen::Vector3d* upper) {
  Eigen::Vector2d lo = task.start_base.head<2>(), hi = lo;
  auto add = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  add(start_tool.head<2>());
  if (task.base_task()) add(task.goal);
  for (const Eigen::Vector3d& p : task.reference) add(p.head<2>());
  for (const TaskTarget& t : task.targets) add(t.tool_pose.translation().head<2>());
  *lower << lo.array() - margin, z_min;
  *upper << hi.array() + margin, z_max;
}

}  // namespace spatialchain
