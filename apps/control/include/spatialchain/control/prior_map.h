// A map known before the task starts (offline planners, e.g. the RRT baseline: the paper's RRT
// plans with the full map). A control-side type: the simulator converts its world into it; a
// controller that wants one says so (Controller::wants_prior_map).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

// A box obstacle: centre, half extents and yaw about world z.
struct PriorBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.1);
  double yaw = 0.0;
  std::string label;
};

struct PriorMap {
  std::vector<PriorBox> boxes;
};

}  // namespace spatialchain
