#include "region_test_util.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

namespace spatialchain::testing {

double PointBoxDistance(const Eigen::Vector3d& x, const ObstacleBox& box) {
  const Eigen::Vector3d local = box.Rotation().transpose() * (x - box.center);
  const Eigen::Vector3d excess = (local.cwiseAbs() - box.half_extents).cwiseMax(0.0);
  return excess.norm();
}

double SegmentBoxDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                          const ObstacleBox& box) {
  // The distance to a convex set is convex along the segment: golden-section search.
  auto f = [&](double t) { return PointBoxDistance(p1 + t * (p2 - p1), box); };
  double lo = 0.0, hi = 1.0;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 100; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (f(a) < f(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  return std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))});
}

FclResult CheckWithFcl(const Region& region, const ObstacleBox& box) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (Eigen::Index i = 0; i < region.vertices.cols(); ++i) {
    vertices->push_back(region.vertices.col(i));
  }
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& face : region.faces) {
    faces->push_back(static_cast<int>(face.size()));
    faces->insert(faces->end(), face.begin(), face.end());
  }
  auto convex =
      std::make_shared<fcl::Convexd>(vertices, static_cast<int>(region.faces.size()), faces);
  auto cube = std::make_shared<fcl::Boxd>(2.0 * box.half_extents);
  fcl::Transform3d box_pose = fcl::Transform3d::Identity();
  box_pose.linear() = box.Rotation();
  box_pose.translation() = box.center;
  fcl::CollisionObjectd a(convex, fcl::Transform3d::Identity());
  fcl::CollisionObjectd b(cube, box_pose);
  FclResult out;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  out.collide = result.isCollision();
  fcl::DistanceRequestd drequest;
  fcl::DistanceResultd dresult;
  fcl::distance(&a, &b, drequest, dresult);
  out.distance = dresult.min_distance;
  return out;
}

std::vector<ObstacleBox> RandomCubes(std::mt19937* rng, int n, const Eigen::AlignedBox3d& where,
                                     double half) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ObstacleBox> boxes;
  for (int i = 0; i < n; ++i) {
    ObstacleBox box;
    for (int k = 0; k < 3; ++k) {
      box.center[k] = where.min()[k] + u(*rng) * (where.max()[k] - where.min()[k]);
    }
    box.half_extents = Eigen::Vector3d::Constant(half);
    box.yaw = (2.0 * u(*rng) - 1.0) * M_PI;
    boxes.push_back(box);
  }
  return boxes;
}

double Violation(const Region& region, const Eigen::Vector3d& x) {
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < region.A.rows(); ++j) {
    worst = std::max(worst, region.A.row(j).dot(x) - region.b[j]);
  }
  return worst;
}

}  // namespace spatialchain::testing
