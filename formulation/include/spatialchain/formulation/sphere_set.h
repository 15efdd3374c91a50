// Sphere approximations of a robot's link shapes, for the sphere-based MPC baselines
// (BASELINES §2–§3). Computed once per robot; the spheres are data (centres in body frames).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"

namespace spatialchain {

struct BodySphere {
  int body = 0;                                      // index into RobotModel::bodies
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // body frame
  double radius = 0.0;
};

struct SphereSet {
  std::string method;  // "ocs2" or "rough"
  std::vector<BodySphere> spheres;
  // Spheres of one body (copies), for reports.
  std::vector<BodySphere> OfBody(int body) const;
};

// OCS2-style approximation (our own algorithm): the bounding box of each shape (shape frame)
// is cut into a grid of equal cells with one sphere through each cell's corners: the grid with
// the fewest cells (then the smallest spheres) whose excess, the radius minus the cell's
// smallest half-extent (how far a sphere pokes out of the box's nearest face), is at most
// max_excess. A sphere shape is its own sphere.
struct Ocs2SphereOptions {
  double max_excess_base = 0.10;  // [m], BASELINES §2
  double max_excess_arm = 0.05;
  int max_cells_per_shape = 256;  // safety cap; reaching it throws

  bool IsValid(std::string* why) const;
};
SphereSet Ocs2SphereApproximation(const RobotModel& robot, const Ocs2SphereOptions& options = {});

// Rough model (Coupled-MPC, BASELINES §3): one sphere bounding each arm body's shapes and two
// for the base, each bounding one half of the base's bounding box cut across its longest axis.
SphereSet RoughSphereApproximation(const RobotModel& robot);

}  // namespace spatialchain
