// Clearance of the robot from a prior map, on the geometry the ground truth checks
// (formulation/urdf_collision.h): the URDF collision pieces of every link against every map
// box, the arm links' pieces against the floor z = 0 (exact lowest point, as the ground truth),
// and the non-allowed self-collision pairs (the ground truth's allowed pairs: adjacent links,
// links touching at the neutral configuration, sidecar allowed_collisions). The validity test
// of the RRT baseline's planner and of its IK goals.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "spatialchain/control/prior_map.h"
#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

class MapClearance {
 public:
  // Keeps a reference to `robot` (must outlive this). Copies the map. Reads the collision
  // geometry from `urdf_xml`, or from the file robot.source when empty; throws
  // std::invalid_argument when it cannot.
  MapClearance(const RobotModel& robot, const PriorMap& map, const std::string& urdf_xml = "");
  ~MapClearance();
  MapClearance(MapClearance&&) noexcept;
  MapClearance& operator=(MapClearance&&) noexcept;

  // Minimum distance over every checked pair (piece–box, arm piece–floor, self pairs), 0 on
  // contact, at most `cull` (pairs whose bounding spheres are farther apart are skipped). Not
  // thread-safe (scratch kinematics): one instance per thread.
  double Clearance(const ChainConfiguration& config, double cull = 2.0) const;
  // Clearance(config) ≥ min_clearance, with early exits (the planner's validity test).
  bool Clear(const ChainConfiguration& config, double min_clearance) const;
  int num_boxes() const;
  // Link pairs never checked (sorted names, sorted list), and what is not checked (meshes).
  const std::vector<std::pair<std::string, std::string>>& allowed_pairs() const;
  const std::vector<std::string>& warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
