// Point-to-shape distances: numdiff twins of the pose derivative, surface/normal consistency,
// sampling bounds for the iterative kinds, and FCL as the reference for the exact kinds.
#include <functional>

#include <gtest/gtest.h>

#include <fcl/narrowphase/distance.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "numdiff.h"
#include "spatialchain/formulation/closest_point.h"
#include "spatialchain/formulation/pose.h"

namespace spatialchain {
namespace {

using testing::RandomPose;

// Central differences of a scalar function of a pose in the pose's tangent space, through the
// shared checker (spatialchain/ocp/numdiff_check.h).
Eigen::MatrixXd NumDiffState(const StateSpace& space, const Eigen::VectorXd& x,
                             const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f) {
  const FiniteDifferences fd = NumDiff(space, nullptr, x, static_cast<int>(f(x).size()),
                                       [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) {
                                         *v = f(xx);
                                       },
                                       1e-6);
  return fd.Central();
}

double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  NumDiffOptions o;
  o.tolerance = 1.0;
  return CompareMatrices(a, b, o).max_rel_error;
}

double U(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::Vector3d RandomVector(std::mt19937& rng, double lo, double hi) {
  return Eigen::Vector3d(U(rng, lo, hi), U(rng, lo, hi), U(rng, lo, hi));
}

// A random shape of `kind` with sizes in [0.05, 0.5].
Shape RandomShape(std::mt19937& rng, ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return Shape::Box(RandomVector(rng, 0.05, 0.5));
    case ShapeKind::kSphere:
      return Shape::Sphere(U(rng, 0.05, 0.5));
    case ShapeKind::kCylinder:
      return Shape::Cylinder(U(rng, 0.05, 0.3), U(rng, 0.1, 1.0));
    case ShapeKind::kCapsule:
      return Shape::Capsule(U(rng, 0.05, 0.3), U(rng, 0.1, 1.0));
    case ShapeKind::kEllipsoid:
      return Shape::Ellipsoid(RandomVector(rng, 0.05, 0.5));
    case ShapeKind::kSuperellipsoid:
      return Shape::Superellipsoid(RandomVector(rng, 0.05, 0.5),
                                   2 * std::uniform_int_distribution<int>(2, 5)(rng));
    default: {
      Eigen::Matrix3Xd V(3, std::uniform_int_distribution<int>(6, 12)(rng));
      for (int i = 0; i < V.cols(); ++i) V.col(i) = RandomVector(rng, -0.4, 0.4);
      return Shape::Polytope(V);
    }
  }
}

const std::vector<ShapeKind> kConvexKinds = {
    ShapeKind::kBox,       ShapeKind::kSphere,         ShapeKind::kCylinder, ShapeKind::kCapsule,
    ShapeKind::kEllipsoid, ShapeKind::kSuperellipsoid, ShapeKind::kPolytope};

// A point near the shape, in world coordinates: uniform in the bounding box grown by 1.6 (mostly
// outside), or in 0.7 times it (mostly inside) for a third of the draws.
Eigen::Vector3d RandomPointNear(std::mt19937& rng, const Shape& shape, const Eigen::Isometry3d& T) {
  const Eigen::Vector3d half = shape.BoundingBox().sizes() / 2;
  const Eigen::Vector3d centre = shape.BoundingBox().center();
  const double grow = U(rng, 0.0, 1.0) < 1.0 / 3.0 ? 0.7 : 1.6;
  const Eigen::Vector3d y = centre + grow * half.cwiseProduct(RandomVector(rng, -1.0, 1.0));
  return T * y;
}

TEST(ClosestPoint, PoseDerivativeMatchesFiniteDifferences) {
  std::mt19937 rng(41);
  auto space = PoseSpaceInstance();
  for (ShapeKind kind : kConvexKinds) {
    int inside = 0;
    for (int k = 0; k < 150; ++k) {
      const Shape shape = RandomShape(rng, kind);
      const Eigen::VectorXd x = RandomPose(rng, k);
      const Eigen::Isometry3d T = ToIsometry(x);
      const Eigen::Vector3d p = RandomPointNear(rng, shape, T);
      const ShapePointDistance r = DistanceToShape(shape, T, p);
      ASSERT_TRUE(r.converged) << ShapeKindName(kind) << " " << k;
      inside += r.distance < 0.0;
      const Eigen::MatrixXd num = NumDiffState(*space, x, [&](const Eigen::VectorXd& xx) {
        return Eigen::VectorXd::Constant(1, DistanceToShape(shape, ToIsometry(xx), p).distance);
      });
      EXPECT_LT(RelativeError(r.d_pose, num), 1e-6)
          << ShapeKindName(kind) << " " << k << " d=" << r.distance << "\n"
          << r.d_pose << "\n"
          << num;
      // ∂d/∂p = n̂.
      Eigen::Vector3d dp;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = 1e-6 * Eigen::Vector3d::Unit(i);
        dp[i] = (DistanceToShape(shape, T, p + e).distance -
                 DistanceToShape(shape, T, p - e).distance) /
                2e-6;
      }
      EXPECT_LT((dp - r.normal).norm(), 1e-6) << ShapeKindName(kind) << " " << k;
    }
    EXPECT_GT(inside, 10) << ShapeKindName(kind);  // both sides are exercised
    EXPECT_LT(inside, 140) << ShapeKindName(kind);
  }
}

TEST(ClosestPoint, SurfacePointAndNormalAreConsistent) {
  std::mt19937 rng(42);
  for (ShapeKind kind : kConvexKinds) {
    for (int k = 0; k < 150; ++k) {
      const Shape shape = RandomShape(rng, kind);
      const Eigen::Isometry3d T = ToIsometry(RandomPose(rng, k));
      const Eigen::Vector3d p = RandomPointNear(rng, shape, T);
      const ShapePointDistance r = DistanceToShape(shape, T, p);
      EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
      EXPECT_LT((r.closest + r.distance * r.normal - p).norm(), 1e-9) << ShapeKindName(kind);
      // The closest point is on the surface: its own distance is zero.
      EXPECT_NEAR(DistanceToShape(shape, T, r.closest).distance, 0.0, 1e-9) << ShapeKindName(kind);
      const Eigen::Vector3d y = T.inverse() * p;
      EXPECT_EQ(r.distance < 0.0, shape.Contains(y)) << ShapeKindName(kind) << " " << k;
    }
  }
}

// Surface samples of a superellipsoid: radial projections of random directions.
Eigen::Matrix3Xd SurfaceSamples(std::mt19937& rng, const Shape& shape, int count) {
  const int p = shape.kind() == ShapeKind::kEllipsoid ? 2 : shape.exponent();
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Matrix3Xd X(3, count);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d w(g(rng), g(rng), g(rng));
    double s = 0.0;
    for (int j = 0; j < 3; ++j) s += std::pow(std::abs(w[j]) / shape.size()[j], p);
    X.col(i) = w / std::pow(s, 1.0 / p);
  }
  return X;
}

// The iterative kinds: |d| is at most every sampled surface distance (a wrong stationary point of
// the local inside method would exceed the sampled minimum) and near their minimum (the sample
// is sparse on the flat faces of high exponents, hence the loose 2 cm).
TEST(ClosestPoint, IterativeKindsAgreeWithSurfaceSampling) {
  std::mt19937 rng(43);
  for (ShapeKind kind : {ShapeKind::kEllipsoid, ShapeKind::kSuperellipsoid}) {
    for (int k = 0; k < 40; ++k) {
      const Shape shape = RandomShape(rng, kind);
      const Eigen::Matrix3Xd X = SurfaceSamples(rng, shape, 20000);
      const Eigen::Vector3d y = 1.5 * shape.size().cwiseProduct(RandomVector(rng, -1.0, 1.0));
      const ShapePointDistance r = DistanceToShape(shape, Eigen::Isometry3d::Identity(), y);
      const double sampled = (X.colwise() - y).colwise().norm().minCoeff();
      EXPECT_LE(std::abs(r.distance), sampled + 1e-12) << ShapeKindName(kind) << " " << k;
      EXPECT_GT(std::abs(r.distance), sampled - 2e-2) << ShapeKindName(kind) << " " << k;
    }
  }
}

std::shared_ptr<fcl::CollisionGeometryd> FclShape(const Shape& s) {
  switch (s.kind()) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(2.0 * s.size());
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(s.radius());
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.radius(), s.length());
    default:
      return std::make_shared<fcl::Capsuled>(s.radius(), s.length());
  }
}

// Exact kinds against FCL (outside points: FCL's distance is for separated objects), the point
// as a small sphere of radius ε whose distance is ours − ε.
TEST(ClosestPoint, ExactKindsMatchFcl) {
  std::mt19937 rng(44);
  constexpr double kEps = 1e-3;
  for (ShapeKind kind :
       {ShapeKind::kBox, ShapeKind::kSphere, ShapeKind::kCylinder, ShapeKind::kCapsule}) {
    int compared = 0;
    for (int k = 0; k < 200; ++k) {
      const Shape shape = RandomShape(rng, kind);
      const Eigen::Isometry3d T = ToIsometry(RandomPose(rng, k));
      const Eigen::Vector3d p = RandomPointNear(rng, shape, T);
      const ShapePointDistance r = DistanceToShape(shape, T, p);
      if (r.distance < 2 * kEps) continue;
      fcl::CollisionObjectd a(FclShape(shape), T);
      fcl::CollisionObjectd b(std::make_shared<fcl::Sphered>(kEps),
                              Eigen::Isometry3d(Eigen::Translation3d(p)));
      fcl::DistanceRequestd request(true);
      request.gjk_solver_type = fcl::GST_INDEP;
      request.distance_tolerance = 1e-10;
      fcl::DistanceResultd result;
      fcl::distance(&a, &b, request, result);
      EXPECT_NEAR(r.distance - kEps, result.min_distance, 1e-6) << ShapeKindName(kind) << " " << k;
      ++compared;
    }
    EXPECT_GT(compared, 100) << ShapeKindName(kind);
  }
}

TEST(ClosestPoint, LinkPoseDerivativeMatchesFiniteDifferences) {
  std::mt19937 rng(45);
  auto space = PoseSpaceInstance();
  for (int k = 0; k < 100; ++k) {
    PlacedShape placed{"link", "test", RandomShape(rng, kConvexKinds[k % 7]),
                       ToIsometry(RandomPose(rng, k + 1))};
    const Eigen::VectorXd x = RandomPose(rng, k);
    const Eigen::Vector3d p = RandomPointNear(rng, placed.shape, ToIsometry(x) * placed.origin);
    const ShapePointDistance r = DistanceToShape(placed, ToIsometry(x), p);
    const Eigen::MatrixXd num = NumDiffState(*space, x, [&](const Eigen::VectorXd& xx) {
      return Eigen::VectorXd::Constant(1, DistanceToShape(placed, ToIsometry(xx), p).distance);
    });
    const Eigen::MatrixXd analytic(r.d_pose);
    EXPECT_LT(RelativeError(analytic, num), 1e-6) << k;
  }
}

TEST(ClosestPoint, ExactValuesAndMisuse) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  const Shape box = Shape::Box(Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(DistanceToShape(box, I, Eigen::Vector3d(4, 6, 3)).distance, 5.0, 1e-15);
  EXPECT_NEAR(DistanceToShape(box, I, Eigen::Vector3d(0.5, 0, 0)).distance, -0.5, 1e-15);
  const Shape capsule = Shape::Capsule(0.5, 2.0);
  EXPECT_NEAR(DistanceToShape(capsule, I, Eigen::Vector3d(0, 0, 3)).distance, 1.5, 1e-15);
  EXPECT_NEAR(DistanceToShape(capsule, I, Eigen::Vector3d(2, 0, 0.3)).distance, 1.5, 1e-15);
  Eigen::Matrix3Xd corners(3, 8);
  for (int c = 0; c < 8; ++c) {
    for (int i = 0; i < 3; ++i) corners(i, c) = (c >> i) & 1 ? 1.0 : -1.0;
  }
  const Shape cube = Shape::Polytope(corners);
  EXPECT_NEAR(DistanceToShape(cube, I, Eigen::Vector3d(2, 2, 0)).distance, std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(DistanceToShape(cube, I, Eigen::Vector3d(0.2, 0.5, 0)).distance, -0.5, 1e-14);
  const Shape ellipsoid = Shape::Ellipsoid(Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(DistanceToShape(ellipsoid, I, Eigen::Vector3d(0, 0, 5)).distance, 2.0, 1e-12);
  EXPECT_NEAR(DistanceToShape(ellipsoid, I, Eigen::Vector3d(0, 0, 0)).distance, -1.0, 1e-12);

  const Shape blob = Shape::PolynomialSet({{{1.0, 0, 0, 0}}}, Eigen::Vector3d::Ones());
  EXPECT_THROW(DistanceToShape(blob, I, Eigen::Vector3d::Zero()), std::invalid_argument);
  ClosestPointOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(DistanceToShape(box, I, Eigen::Vector3d::Zero(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
