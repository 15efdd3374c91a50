#include "spatialchain/sos/support.h"

#include <random>

#include <gtest/gtest.h>

#include "test_util.h"

namespace spatialchain {
namespace {

std::vector<Shape> ConvexShapes() {
  Eigen::Matrix3Xd v(3, 6);
  v << 0.1, -0.1, 0.0, 0.02, 0.03, -0.05,  //
      0.0, 0.02, 0.12, -0.1, 0.01, 0.04,   //
      0.01, 0.0, 0.02, 0.03, 0.15, -0.08;
  return {Shape::Box({0.1, 0.05, 0.2}),
          Shape::Sphere(0.07),
          Shape::Cylinder(0.04, 0.3),
          Shape::Capsule(0.05, 0.2),
          Shape::Ellipsoid({0.1, 0.2, 0.05}),
          Shape::Superellipsoid({0.1, 0.15, 0.08}, 4),
          Shape::Superellipsoid({0.1, 0.15, 0.08}, 6),
          Shape::Polytope(v)};
}

TEST(Support, MaximiserIsInTheShapeAndBoundsSampledPoints) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u01(-1.0, 1.0);
  for (const Shape& s : ConvexShapes()) {
    SCOPED_TRACE(s.Spec());
    // Points of the shape by rejection sampling in its bounding box.
    const Eigen::AlignedBox3d bb = s.BoundingBox();
    std::vector<Eigen::Vector3d> pts;
    while (pts.size() < 3000) {
      const Eigen::Vector3d x =
          bb.center() +
          0.5 * (bb.max() - bb.min()).cwiseProduct(Eigen::Vector3d(u01(rng), u01(rng), u01(rng)));
      if (s.Contains(x)) pts.push_back(x);
    }
    for (int t = 0; t < 20; ++t) {
      const Eigen::Vector3d u = test::RandomUnit(rng) * (0.5 + u01(rng) * 0.4);
      Eigen::Vector3d x;
      const double h = s.Support(u, &x);
      EXPECT_NEAR(u.dot(x), h, 1e-12);
      EXPECT_TRUE(s.Contains(x, 1e-9)) << x.transpose();
      double best = -1e9;
      for (const auto& p : pts) best = std::max(best, u.dot(p));
      EXPECT_LE(best, h + 1e-12);
      EXPECT_GT(best, h - 0.15 * u.norm() * bb.sizes().maxCoeff());
    }
  }
}

TEST(Support, MaximiserIsTheGradient) {
  std::mt19937 rng(32);
  for (const Shape& s : ConvexShapes()) {
    SCOPED_TRACE(s.Spec());
    for (int t = 0; t < 20; ++t) {
      const Eigen::Vector3d u = test::RandomUnit(rng);
      Eigen::Vector3d x;
      s.Support(u, &x);
      // Away from kinks (random directions hit none of the polytope/box ties).
      EXPECT_TRUE(test::GradientMatches(
          [&](const Eigen::Vector3d& w) { return s.Support(w); }, u, x, 1e-6, 1e-5));
    }
  }
}

TEST(Support, PlacedShapeUsesItsOrigin) {
  std::mt19937 rng(33);
  const auto shapes = ConvexShapes();
  const Shape& poly = shapes.back();
  PlacedShape ps{"link", "test", poly, Eigen::Isometry3d::Identity()};
  ps.origin.linear() = test::RandomQuat(rng).toRotationMatrix();
  ps.origin.translation() = Eigen::Vector3d(0.1, -0.3, 0.2);
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector3d u = test::RandomUnit(rng);
    Eigen::Vector3d x;
    const double h = PlacedSupport(ps, u, &x);
    double best = -1e9;
    for (int k = 0; k < poly.vertices().cols(); ++k) {
      best = std::max(best, u.dot(ps.origin * Eigen::Vector3d(poly.vertices().col(k))));
    }
    EXPECT_NEAR(h, best, 1e-12);
    EXPECT_NEAR(u.dot(x), h, 1e-12);
  }
}

TEST(SmoothSupport, OverApproximatesWithinDeltaAndHasTheRightGradient) {
  std::mt19937 rng(34);
  for (const Shape& s : ConvexShapes()) {
    SCOPED_TRACE(s.Spec());
    for (double delta : {1e-3, 1e-2}) {
      for (int t = 0; t < 20; ++t) {
        const Eigen::Vector3d u = test::RandomUnit(rng) * 1.7;
        Eigen::Vector3d g;
        const double hs = SmoothSupport(s, u, delta, &g);
        const double h = s.Support(u);
        EXPECT_GE(hs, h - 1e-12);
        EXPECT_LE(hs, h + delta * u.norm() + 1e-12);
        EXPECT_TRUE(test::GradientMatches(
            [&](const Eigen::Vector3d& w) { return SmoothSupport(s, w, delta, nullptr); }, u, g,
            1e-6, 1e-5));
      }
    }
  }
}

TEST(SmoothSupport, IsSmoothAtTheKinksOfTheExactSupport) {
  // Box and polytope: at u = e_z (box: |u_x|, |u_y| kinks) the smoothed gradient is continuous.
  const Shape box = Shape::Box({0.1, 0.2, 0.3});
  Eigen::Vector3d g1, g2;
  SmoothSupport(box, Eigen::Vector3d(1e-9, 0, 1), 0.01, &g1);
  SmoothSupport(box, Eigen::Vector3d(-1e-9, 0, 1), 0.01, &g2);
  EXPECT_LT((g1 - g2).norm(), 1e-6);
  Eigen::Vector3d e1, e2;
  box.Support(Eigen::Vector3d(1e-9, 0, 1), &e1);
  box.Support(Eigen::Vector3d(-1e-9, 0, 1), &e2);
  EXPECT_NEAR((e1 - e2).norm(), 0.2, 1e-12);  // the exact maximiser jumps
  EXPECT_THROW(SmoothSupport(box, Eigen::Vector3d::UnitX(), -1.0, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
