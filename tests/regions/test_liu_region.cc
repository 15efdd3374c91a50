// The ellipsoid decomposition at resolution 0 (the points are the obstacles, no shift) against
// a region computed by hand with Liu et al.'s (2017) construction.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "region_test_util.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

using testing::Violation;

// Seed (−0.1, 0, 0) → (0.1, 0, 0), box (0.4, 0.3, 0.3): local box [−0.5, 0.5] x [−0.3, 0.3]²,
// segment frame d = x, h = −y, v = −z, long semi-axis f = 0.1. Points (world):
//   A = (0.05, 0.05, 0): the only one inside the initial sphere ρ = f. Pass 1 shrinks the short
//       axes to σ = 0.05/√(1 − 0.25) = 0.1/√3 with the roll towards A; pass 2 lets the other
//       short axis grow back to f (no point left inside). Ellipsoid semi-axes (0.1, 0.1/√3, 0.1)
//       along (x, y, z); ρ²(A) = 1, the nearest point.
//       Tangent plane at A: ∇ρ² ∝ (0.05/0.01, 0.05·3/0.01, 0) ∝ (1, 3, 0): x + 3y ≤ 0.2.
//   B = (0.3, 0, 0): ρ² = 9, behind A's plane (0.3 ≥ 0.2): dropped, no plane of its own.
//   C = (0, −0.2, 0.1): ρ² = 0.04·3/0.01 + 0.01/0.01 = 13, in front of A's plane (−0.6 < 0.2).
//       Tangent plane at C: ∇ρ² ∝ (0, −0.2·300, 0.1·100) ∝ (0, −6, 1): −6y + z ≤ 1.3.
// Region = box ∩ {x + 3y ≤ 0.2} ∩ {−6y + z ≤ 1.3}. Over the box, y runs from (z − 1.3)/6
// (within [−0.267, −0.167]) up to (0.2 − x)/3 (within [−0.1, 0.233]), so its volume is
//   ∫∫ ((0.2 − x)/3 − (z − 1.3)/6) dx dz = 0.6 · 1.0 · 0.2/3 + 1.0 · 0.6 · 1.3/6 = 0.17.
// Dropping every plane to the seed-normal direction instead (y ≤ 0.05, x ≤ 0.3, −2y + z ≤ 0.5)
// gives another region, with three planes.
TEST(LiuRegion, ResolutionZeroMatchesTheHandComputedDecomposition) {
  PointCloud cloud(3, 3);
  cloud.col(0) = Eigen::Vector3d(0.05, 0.05, 0.0);
  cloud.col(1) = Eigen::Vector3d(0.3, 0.0, 0.0);
  cloud.col(2) = Eigen::Vector3d(0.0, -0.2, 0.1);
  const KdTreeCloud tree(cloud);
  LinkSeed seed;
  seed.p1 = Eigen::Vector3d(-0.1, 0.0, 0.0);
  seed.p2 = Eigen::Vector3d(0.1, 0.0, 0.0);
  seed.box = Eigen::Vector3d(0.4, 0.3, 0.3);
  RegionOptions options;
  options.resolution = 0.0;
  const Region r = BuildRegion(tree, seed, options);
  ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
  EXPECT_EQ(r.cloud_points, 3);
  EXPECT_EQ(r.obstacle_planes, 2);
  EXPECT_NEAR(r.volume, 0.17, 1e-9);

  // The two obstacle rows, unit normals: (1, 3, 0)/√10 with offset 0.2/√10, (0, −6, 1)/√37
  // with 1.3/√37, and the four walls x = ±0.5, z = ±0.3 (the walls y = ±0.3 are redundant:
  // y stays within [−0.267, 0.233]).
  const std::vector<std::pair<Eigen::Vector3d, double>> expected = {
      {Eigen::Vector3d(1, 3, 0) / std::sqrt(10.0), 0.2 / std::sqrt(10.0)},
      {Eigen::Vector3d(0, -6, 1) / std::sqrt(37.0), 1.3 / std::sqrt(37.0)}};
  ASSERT_EQ(r.A.rows(), 6);
  for (const auto& [n, b] : expected) {
    int found = 0;
    for (Eigen::Index i = 0; i < r.A.rows(); ++i) {
      const double scale = r.A.row(i).norm();
      if ((r.A.row(i).transpose() / scale - n).norm() < 1e-9 &&
          std::abs(r.b[i] / scale - b) < 1e-9) {
        ++found;
      }
    }
    EXPECT_EQ(found, 1) << "plane " << n.transpose() << " . x <= " << b;
  }
  // The points touch the region (shift 0) but none is inside; the seed is.
  EXPECT_NEAR(Violation(r, cloud.col(0)), 0.0, 1e-12);
  EXPECT_NEAR(Violation(r, cloud.col(2)), 0.0, 1e-12);
  EXPECT_GT(Violation(r, cloud.col(1)), 0.0);
  EXPECT_LT(Violation(r, seed.p1), 0.0);
  EXPECT_LT(Violation(r, seed.p2), 0.0);
}

}  // namespace
}  // namespace spatialchain
