// Box obstacles (centre, half-extents, yaw about world z) and their surface sampling.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/regions/point_cloud.h"

namespace spatialchain {

struct ObstacleBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.1);
  double yaw = 0.0;  // rotation about world z (rad)

  bool IsValid(std::string* why) const;  // finite, half-extents ≥ 0
  Eigen::Matrix3d Rotation() const;      // body → world
  // World point inside or on the box, up to `tolerance`.
  bool Contains(const Eigen::Vector3d& x, double tolerance = 0.0) const;
  Eigen::Matrix<double, 3, 8> Corners() const;
};

// Samples the surface of `box` on a regular grid per face: along each box axis of length 2h the
// grid has ceil(2h / resolution) equal intervals, edges and corners included, every point once.
// Neighbouring samples on a face are ≤ resolution apart in both face directions, so every
// surface point is within resolution/√2 of a sample (SurfaceCoveringRadius). Appends to `out`.
// Throws std::invalid_argument for an invalid box or a resolution that is not > 0.
void SampleBoxSurface(const ObstacleBox& box, double resolution, PointCloud* out);
PointCloud SampleBoxSurfaces(const std::vector<ObstacleBox>& boxes, double resolution);

// Largest distance from a point of a face sampled as above to its nearest sample: half the
// diagonal of a grid cell whose sides are ≤ resolution.
double SurfaceCoveringRadius(double resolution);

}  // namespace spatialchain
