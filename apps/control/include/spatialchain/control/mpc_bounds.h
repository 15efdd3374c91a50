// The world box a controller's maps must cover for a task, known from the task alone (start,
// goal, reference, targets and the start tool position): their xy box grown by `margin`, with
// the given z range. No world knowledge: a controller's grid is sized before it sees anything.
#pragma once

#include <Eigen/Core>

#include "spatialchain/control/task.h"

namespace spatialchain {

void TaskBox(const Task& task, const Eigen::Vector3d& start_tool, double margin, double z_min,
             double z_max, Eigen::Vector3d* lower, Eigen::Vector3d* upper);

}  // namespace spatialchain
