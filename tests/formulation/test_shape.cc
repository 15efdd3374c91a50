#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "spatialchain/formulation/shape.h"

namespace spatialchain {
namespace {

// Support functions against brute-force maxima over points sampled on/in the shape.
double SampledSupport(const Shape& s, const Eigen::Vector3d& u, std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const Eigen::AlignedBox3d box = s.BoundingBox();
  double best = -1e300;
  for (int i = 0; i < 200000; ++i) {
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = box.center()[k] + 0.5 * box.sizes()[k] * d(rng);
    if (s.Contains(x)) best = std::max(best, u.dot(x));
  }
  return best;
}

TEST(Shape, SupportFunctionsBoundSampledMaxima) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const std::vector<Shape> shapes = {
      Shape::Box({0.1, 0.2, 0.3}),
      Shape::Sphere(0.2),
      Shape::Cylinder(0.1, 0.4),
      Shape::Capsule(0.05, 0.3),
      Shape::Ellipsoid({0.1, 0.2, 0.15}),
      Shape::Superellipsoid({0.1, 0.2, 0.15}, 4),
      Shape::Parse("polytope:0,0,0;0.2,0,0;0,0.2,0;0,0,0.2;0.2,0.2,0.2")};
  for (const auto& s : shapes) {
    for (int t = 0; t < 3; ++t) {
      const Eigen::Vector3d u(n(rng), n(rng), n(rng));
      Eigen::Vector3d argmax;
      const double h = s.Support(u, &argmax);
      const double sampled = SampledSupport(s, u, rng);
      EXPECT_GE(h + 1e-12, sampled) << s.Spec();
      EXPECT_LT(h - sampled, 0.02 * u.norm()) << s.Spec();
      EXPECT_NEAR(u.dot(argmax), h, 1e-9) << s.Spec();
      EXPECT_TRUE(s.Contains(argmax, 1e-9)) << s.Spec();
    }
  }
}

// The superellipsoid support is computed with four powers (cube and square roots for p = 4):
// against Hölder's equality case written out with seven std::pow calls, for p = 4 and others,
// on random directions and on directions with zero components.
TEST(Shape, SuperellipsoidSupportMatchesHoldersEqualityCase) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d a(0.045, 0.05, 0.065);
  for (const int p : {4, 6, 10}) {
    const Shape s = Shape::Superellipsoid(a, p);
    const double q = p / (p - 1.0);
    for (int t = 0; t < 40; ++t) {
      Eigen::Vector3d u(n(rng), n(rng), n(rng));
      if (t % 4 == 1) u[t % 3] = 0.0;
      if (t % 8 == 3) u = Eigen::Vector3d::Unit(t % 3) * n(rng);
      const Eigen::Vector3d v = a.cwiseProduct(u);
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) sum += std::pow(std::abs(v[i]), q);
      const double h_ref = std::pow(sum, 1.0 / q);
      Eigen::Vector3d x_ref;
      for (int i = 0; i < 3; ++i) {
        const double yi = std::pow(std::abs(v[i]) / h_ref, q - 1.0);
        x_ref[i] = a[i] * (v[i] >= 0.0 ? yi : -yi);
      }
      Eigen::Vector3d x;
      const double h = s.Support(u, &x);
      EXPECT_NEAR(h, h_ref, 1e-14 * std::max(1.0, h_ref)) << "p " << p << " draw " << t;
      EXPECT_LT((x - x_ref).norm(), 1e-14) << "p " << p << " draw " << t;
    }
  }
}

TEST(Shape, ParseRoundTripAndErrors) {
  for (const std::string spec : {"box:0.1,0.2,0.3", "sphere:0.5", "capsule:0.05,0.3",
                                 "ellipsoid:0.1,0.2,0.3", "superellipsoid:0.1,0.2,0.3,4"}) {
    EXPECT_EQ(Shape::Parse(Shape::Parse(spec).Spec()).Spec(), Shape::Parse(spec).Spec());
  }
  EXPECT_THROW(Shape::Parse("box:0.1,0.2"), std::invalid_argument);
  EXPECT_THROW(Shape::Parse("box:0.1,-0.2,0.3"), std::invalid_argument);
  EXPECT_THROW(Shape::Parse("blob:1"), std::invalid_argument);
  EXPECT_THROW(Shape::Parse("superellipsoid:1,1,1,3"), std::invalid_argument);
  // Found by fuzz_shape_spec: an exponent beyond int's range must be refused, not cast.
  EXPECT_THROW(Shape::Parse("superellipsoid:0.1,0.2,0.1,333333333333333331"),
               std::invalid_argument);
  EXPECT_THROW(Shape::Parse("superellipsoid:1,1,1,66"), std::invalid_argument);
  EXPECT_NO_THROW(Shape::Parse("superellipsoid:1,1,1,64"));
  EXPECT_THROW(Shape::Parse("polytope:0,0,0;1,0,0;0,1,0;1,1,0"), std::invalid_argument);  // flat
  EXPECT_THROW(Shape::Parse("sphere"), std::invalid_argument);
}

TEST(Shape, PolytopeFacetsDescribeTheHull) {
  const Shape cube =
      Shape::Parse("polytope:-1,-1,-1;1,-1,-1;-1,1,-1;1,1,-1;-1,-1,1;1,-1,1;-1,1,1;1,1,1;0,0,0");
  EXPECT_EQ(cube.polynomial_inequalities().size(), 6u);
  EXPECT_TRUE(cube.Contains({0.9, -0.9, 0.5}));
  EXPECT_FALSE(cube.Contains({1.1, 0, 0}));
}

// A square pyramid whose base holds an 11 × 11 grid of vertices: five facets. The base's C(121, 3)
// coplanar triples are what made the facet search quartic before (a fuzzer's 5-s timeout).
std::string GridPyramidSpec(int side) {
  std::string spec = "polytope:";
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      spec += std::to_string(i) + "," + std::to_string(j) + ",0;";
    }
  const double mid = 0.5 * (side - 1);
  return spec + std::to_string(mid) + "," + std::to_string(mid) + ",3";
}

TEST(Shape, PolytopeWithManyCoplanarVerticesHasItsFacets) {
  const Shape pyramid = Shape::Parse(GridPyramidSpec(11));
  EXPECT_EQ(pyramid.polynomial_inequalities().size(), 5u);
  EXPECT_TRUE(pyramid.Contains({5.0, 5.0, 1.0}));
  EXPECT_FALSE(pyramid.Contains({5.0, 5.0, -0.1}));
  EXPECT_FALSE(pyramid.Contains({0.5, 0.5, 2.0}));
}

TEST(Shape, PolytopeVertexCountIsBounded) {
  try {
    Shape::Parse(GridPyramidSpec(12));  // 145 vertices
    FAIL() << "expected a rejection";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("145 vertices, at most 128"), std::string::npos)
        << e.what();
  }
  Eigen::Matrix3Xd flat = Eigen::Matrix3Xd::Zero(3, 120);
  for (int i = 0; i < 120; ++i) flat.col(i) << i % 12, i / 12, 0.0;
  EXPECT_THROW(Shape::Polytope(flat), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
