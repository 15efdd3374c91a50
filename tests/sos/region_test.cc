#include "spatialchain/sos/region.h"

#include <random>

#include <gtest/gtest.h>

#include "test_util.h"

namespace spatialchain {
namespace {

// Box [lo, hi] as A x ≤ b.
void BoxHalfspaces(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Eigen::MatrixX3d* A,
                   Eigen::VectorXd* b) {
  A->resize(6, 3);
  b->resize(6);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[i] = 1.0;
    A->row(2 * i) = e.transpose();
    (*b)[2 * i] = hi[i];
    A->row(2 * i + 1) = -e.transpose();
    (*b)[2 * i + 1] = -lo[i];
  }
}

TEST(ConvexRegion, BoxCentroidVolumeAndFrame) {
  Eigen::MatrixX3d A;
  Eigen::VectorXd b;
  BoxHalfspaces({-1, 0, 2}, {3, 1, 2.5}, &A, &b);
  const PolytopeGeometry g = ComputePolytopeGeometry(A, b);
  EXPECT_EQ(g.vertices.cols(), 8);
  EXPECT_NEAR(g.volume, 4 * 1 * 0.5, 1e-12);
  EXPECT_TRUE(g.centroid.isApprox(Eigen::Vector3d(1, 0.5, 2.25), 1e-12));
  const ConvexRegion r = ConvexRegion::FromHalfspaces(A, b);
  EXPECT_TRUE(r.center.isApprox(g.centroid, 1e-12));
  EXPECT_NEAR(r.g(0), 2.0, 1e-12);  // b − A c for the face x ≤ 3
  std::string why;
  EXPECT_TRUE(r.IsValid(&why)) << why;
}

TEST(ConvexRegion, SimplexCentroidAndRedundantFaces) {
  // x, y, z ≥ 0, x + y + z ≤ 1, plus a repeated face and a redundant one.
  Eigen::MatrixX3d A(6, 3);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 1, 1, 2, 2, 2, 1, 0, 0;
  Eigen::VectorXd b(6);
  b << 0, 0, 0, 1, 2, 5;
  const PolytopeGeometry g = ComputePolytopeGeometry(A, b);
  EXPECT_EQ(g.vertices.cols(), 4);
  EXPECT_NEAR(g.volume, 1.0 / 6.0, 1e-12);
  EXPECT_TRUE(g.centroid.isApprox(Eigen::Vector3d::Constant(0.25), 1e-12));
}

TEST(ConvexRegion, CentroidOfRandomPolytopeMatchesSampling) {
  std::mt19937 rng(21);
  const ConvexRegion r = test::RandomRegion(rng, Eigen::Vector3d(0.3, -0.2, 1.0), 8);
  const PolytopeGeometry g = ComputePolytopeGeometry(r.A, r.b);
  // Monte Carlo in the vertices' bounding box.
  const Eigen::Vector3d lo = g.vertices.rowwise().minCoeff(), hi = g.vertices.rowwise().maxCoeff();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int inside = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d x = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (((r.A * x) - r.b).maxCoeff() <= 0.0) {
      sum += x;
      ++inside;
    }
  }
  const double box_volume = (hi - lo).prod();
  EXPECT_NEAR(g.volume, box_volume * inside / n, 0.02 * g.volume);
  EXPECT_LT((g.centroid - sum / inside).norm(), 0.01);
}

TEST(ConvexRegion, RejectsBadRegions) {
  Eigen::MatrixX3d A;
  Eigen::VectorXd b;
  BoxHalfspaces({-1, -1, -1}, {1, 1, 1}, &A, &b);
  std::string why;

  ConvexRegion outside{A, b, Eigen::Vector3d(2, 0, 0)};
  EXPECT_FALSE(outside.IsValid(&why));
  EXPECT_NE(why.find("does not contain its centre"), std::string::npos) << why;
  ConvexRegion on_face{A, b, Eigen::Vector3d(1, 0, 0)};
  EXPECT_FALSE(on_face.IsValid(&why));
  EXPECT_THROW(ConvexRegion::FromHalfspaces(A, b, Eigen::Vector3d(1, 0, 0)), std::invalid_argument);

  // Drop the face z ≥ −1: unbounded along −z.
  Eigen::MatrixX3d A5 = A.topRows(5);
  Eigen::VectorXd b5 = b.head(5);
  ConvexRegion open{A5, b5, Eigen::Vector3d::Zero()};
  EXPECT_FALSE(open.IsValid(&why));
  EXPECT_NE(why.find("unbounded"), std::string::npos) << why;
  EXPECT_THROW(ConvexRegion::FromHalfspaces(A5, b5), std::invalid_argument);
  try {
    ConvexRegion::FromHalfspaces(A5, b5);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unbounded"), std::string::npos);
  }

  // A slab (normals spanning only one dimension twice over) is unbounded too.
  Eigen::MatrixX3d slab(4, 3);
  slab << 0, 0, 1, 0, 0, -1, 0, 0, 2, 0, 0, -2;
  ConvexRegion s{slab, Eigen::Vector4d(1, 1, 2, 2), Eigen::Vector3d::Zero()};
  EXPECT_FALSE(s.IsValid(&why));
  EXPECT_NE(why.find("span"), std::string::npos) << why;

  // Zero normal, non-finite numbers, mismatched sizes, too few faces.
  Eigen::MatrixX3d Az = A;
  Az.row(3).setZero();
  EXPECT_FALSE((ConvexRegion{Az, b, Eigen::Vector3d::Zero()}).IsValid(&why));
  Eigen::VectorXd bn = b;
  bn[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE((ConvexRegion{A, bn, Eigen::Vector3d::Zero()}).IsValid(&why));
  EXPECT_NE(why.find("finite"), std::string::npos);
  EXPECT_FALSE((ConvexRegion{A, b.head(5), Eigen::Vector3d::Zero()}).IsValid(&why));
  EXPECT_FALSE((ConvexRegion{A.topRows(3), b.head(3), Eigen::Vector3d::Zero()}).IsValid(&why));

  // Empty polytope (x ≤ −1 and x ≥ 1).
  Eigen::VectorXd be = b;
  be[0] = -1.0;
  EXPECT_THROW(ComputePolytopeGeometry(A, be), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
