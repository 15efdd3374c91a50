// Clearance of the robot's link shapes from the boxes of a prior map: FCL distance queries
// (FCL stays inside map_clearance.cc). The validity test of the RRT baseline's planner and of
// its IK goals. Shapes without an FCL primitive (superellipsoid, polytope, polynomial set) are
// checked through their bounding box, which contains them (conservative).
#pragma once

#include <memory>

#include "spatialchain/control/prior_map.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

class MapClearance {
 public:
  // Keeps references to `robot` (must outlive this). Copies the map.
  MapClearance(const RobotModel& robot, const PriorMap& map);
  ~MapClearance();
  MapClearance(MapClearance&&) noexcept;
  MapClearance& operator=(MapClearance&&) noexcept;

  // Minimum distance over (link shape, box) pairs, 0 on contact; pairs whose bounding spheres
  // are farther apart than `cull` are skipped (the result is then at most `cull`). Not
  // thread-safe (scratch kinematics): one instance per thread.
  double Clearance(const ChainConfiguration& config, double cull = 2.0) const;
  // Clearance(config) ≥ min_clearance, with early exits (the planner's validity test).
  bool Clear(const ChainConfiguration& config, double min_clearance) const;
  int num_boxes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
