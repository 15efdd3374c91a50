// A per-link convex free region {x : A x ≤ b} and how it was obtained.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/regions/region_options.h"

namespace spatialchain {

enum class RegionStatus {
  kOk,                // contains the seed; every cloud point is ≥ PlaneShift() from it
  kClearanceClamped,  // contains the seed and no cloud point, but a point was closer to the
                      // seed than PlaneShift(): its plane was clamped to the seed, so the
                      // clearance is only min_clearance (true surfaces may reach inside)
  kObstacleOnSeed,    // a cloud point within seed_tolerance of the seed: no region
  kSeedOutOfBounds,   // the seed is not inside RegionOptions::bounds: no region
  kPlaneLimit,        // max_planes reached with points left: no region
  kDegenerate,        // the polytope computation failed (see message): no region
};
const char* ToString(RegionStatus status);

struct Region {
  RegionStatus status = RegionStatus::kDegenerate;
  std::string message;  // why, when not kOk
  RegionMethod method = RegionMethod::kEllipsoid;

  // Region {x : A x ≤ b}, unit rows, redundant half-spaces removed. Empty unless usable().
  Eigen::MatrixX3d A;
  Eigen::VectorXd b;
  Eigen::Matrix3Xd vertices;            // V-representation
  std::vector<std::vector<int>> faces;  // faces[j]: vertices on row j, CCW seen from outside
  double volume = 0.0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // centroid: origin of the α frame

  // Diagnostics.
  double min_clearance = 0.0;  // lower bound on the distance of every cropped point to the
                               // region (= PlaneShift() when kOk and a point was near)
  int cloud_points = 0;        // points cropped to the (grown) local box via the k-d tree
  int obstacle_planes = 0;     // obstacle half-spaces generated (before redundancy removal)
  int clamped_planes = 0;
  double build_time_us = 0.0;  // wall time; the only field that is not deterministic

  bool usable() const {
    return status == RegionStatus::kOk || status == RegionStatus::kClearanceClamped;
  }
  bool safe() const { return status == RegionStatus::kOk; }
  bool Contains(const Eigen::Vector3d& x, double tolerance = 0.0) const;
  // g = b − A·center > 0: the region in its own frame s (origin at center), {y : A y ≤ g}.
  Eigen::VectorXd CenteredOffsets() const;
};

}  // namespace spatialchain
