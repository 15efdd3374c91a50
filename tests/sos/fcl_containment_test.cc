// Independent containment check: α ≤ 1 exactly when FCL finds no contact between the link
// shape and any outside half-space {x : A_j x ≥ b_j} of the region.
#include <memory>
#include <random>

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include "spatialchain/sos/alpha.h"
#include "test_util.h"

namespace spatialchain {
namespace {

// An irregular octahedron (vertices ±a_i e_i) as our polytope and as an FCL convex mesh.
Eigen::Matrix3Xd OctahedronVertices(const Eigen::Vector3d& a) {
  Eigen::Matrix3Xd v(3, 6);
  for (int i = 0; i < 3; ++i) {
    v.col(2 * i) = a[i] * Eigen::Vector3d::Unit(i);
    v.col(2 * i + 1) = -a[i] * Eigen::Vector3d::Unit(i);
  }
  return v;
}

std::shared_ptr<fcl::CollisionGeometryd> FclOctahedron(const Eigen::Matrix3Xd& v) {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
  for (int k = 0; k < v.cols(); ++k) verts->push_back(v.col(k));
  auto faces = std::make_shared<std::vector<int>>();
  for (int sx = 0; sx < 2; ++sx)
    for (int sy = 0; sy < 2; ++sy)
      for (int sz = 0; sz < 2; ++sz) {
        int f[3] = {sx, 2 + sy, 4 + sz};
        const Eigen::Vector3d n = (v.col(f[1]) - v.col(f[0])).cross(v.col(f[2]) - v.col(f[0]));
        const Eigen::Vector3d out = v.col(f[0]) + v.col(f[1]) + v.col(f[2]);
        if (n.dot(out) < 0) std::swap(f[1], f[2]);  // counter-clockwise seen from outside
        faces->insert(faces->end(), {3, f[0], f[1], f[2]});
      }
  return std::make_shared<fcl::Convexd>(verts, 8, faces);
}

std::shared_ptr<fcl::CollisionGeometryd> ToFcl(const Shape& s) {
  switch (s.kind()) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * s.size());
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius());
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius(), s.length());
    case ShapeKind::kCapsule:
      return std::make_shared<fcl::Capsuled>(s.radius(), s.length());
    case ShapeKind::kEllipsoid:
      return std::make_shared<fcl::Ellipsoidd>(s.size());
    case ShapeKind::kPolytope:
      return FclOctahedron(s.vertices());
    default:
      return nullptr;
  }
}

bool FclContactWithOutside(const fcl::CollisionGeometryd& link, const fcl::Transform3d& tf,
                           const ConvexRegion& region) {
  for (int j = 0; j < region.num_faces(); ++j) {
    const double n = region.A.row(j).norm();
    // Solid side of fcl::Halfspace is {n·x ≤ d}: the outside of face j is −Â_j x ≤ −b̂_j.
    const fcl::Halfspaced outside(-region.A.row(j).transpose() / n, -region.b[j] / n);
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&link, tf, &outside, fcl::Transform3d::Identity(), request, result);
    if (result.isCollision()) return true;
  }
  return false;
}

void CheckAgainstFcl(const std::vector<Shape>& shapes, const AlphaOptions& options, int poses,
                     double spread, double skip, int min_each) {
  std::mt19937 rng(81);
  for (const Shape& s : shapes) {
    SCOPED_TRACE(s.Spec());
    const auto geom = ToFcl(s);
    ASSERT_TRUE(geom);
    PlacedShape ps{"l", "t", s, Eigen::Isometry3d::Identity()};
    ps.origin.linear() = test::RandomQuat(rng).toRotationMatrix();
    ps.origin.translation() = 0.04 * test::RandomUnit(rng);
    const AlphaModel model({ps}, options);
    int inside = 0, outside = 0;
    for (int t = 0; t < poses; ++t) {
      const ConvexRegion region =
          test::RandomRegion(rng, Eigen::Vector3d(0.3, -1, 0.8), 4, 0.3, 0.5, 0.25, 0.45);
      std::uniform_real_distribution<double> u(-spread, spread);
      const Eigen::Vector3d p = region.center + Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Quaterniond q = test::RandomQuat(rng);
      const AlphaResult r = model.Evaluate(region, test::PoseVector(p, q));
      ASSERT_NE(r.status, AlphaStatus::kSdpFailed) << r.message;
      if (std::abs(r.alpha - 1.0) < skip) continue;
      const Eigen::Isometry3d world = Eigen::Translation3d(p) * q * ps.origin;
      fcl::Transform3d tf;
      tf.linear() = world.linear();
      tf.translation() = world.translation();
      const bool contact = FclContactWithOutside(*geom, tf, region);
      EXPECT_EQ(r.alpha <= 1.0, !contact) << "alpha " << r.alpha;
      (contact ? outside : inside)++;
    }
    EXPECT_GE(inside, min_each);
    EXPECT_GE(outside, min_each);
  }
}

TEST(FclContainment, ClosedFormAlphaAgreesWithFcl) {
  CheckAgainstFcl({Shape::Box({0.1, 0.05, 0.2}), Shape::Sphere(0.12), Shape::Cylinder(0.06, 0.3),
                   Shape::Capsule(0.05, 0.25), Shape::Ellipsoid({0.15, 0.08, 0.05}),
                   Shape::Polytope(OctahedronVertices({0.15, 0.1, 0.2}))},
                  AlphaOptions{}, 400, 0.35, 1e-6, 40);
}

TEST(FclContainment, SosAlphaAgreesWithFcl) {
  AlphaOptions o = ParseAlphaMethod("sos-csdp");
  CheckAgainstFcl({Shape::Box({0.1, 0.05, 0.2}), Shape::Ellipsoid({0.15, 0.08, 0.05})}, o, 40, 0.3,
                  1e-5, 6);
}

}  // namespace
}  // namespace spatialchain
