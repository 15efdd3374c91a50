// Shared helpers of the region tests: ground truth through FCL, exact distances, random scenes.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/region.h"

namespace spatialchain::testing {

// Euclidean distance from a point / a segment to a solid box (0 inside).
double PointBoxDistance(const Eigen::Vector3d& x, const ObstacleBox& box);
double SegmentBoxDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                          const ObstacleBox& box);

struct FclResult {
  bool collide = true;
  double distance = 0.0;  // FCL's distance (GJK), meaningful when !collide
};
// The region as fcl::Convexd (its vertices and faces) against the box as fcl::Boxd.
FclResult CheckWithFcl(const Region& region, const ObstacleBox& box);

// `n` cubes of half-size `half` with centres uniform in `where` and random yaw.
std::vector<ObstacleBox> RandomCubes(std::mt19937* rng, int n, const Eigen::AlignedBox3d& where,
                                     double half);

// max_j (A_j x − b_j): > 0 outside, a lower bound of the distance to the region (unit rows).
double Violation(const Region& region, const Eigen::Vector3d& x);

}  // namespace spatialchain::testing
