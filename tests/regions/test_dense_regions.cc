// Dense clouds (issue 16): the crop in the tree's order returns exactly the sorted crop's points,
// and the fast region path keeps the guarantees on 200 random dense clouds: the seed strictly
// inside, no cloud point inside, the link's hull kept (hold-at-link band).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "region_test_util.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

Eigen::Matrix3d RandomRotation(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Quaterniond(g(*rng), g(*rng), g(*rng), g(*rng)).normalized().toRotationMatrix();
}

TEST(DenseCrop, TreeOrderCropEqualsTheSortedCrop) {
  std::mt19937 rng(1601);
  std::uniform_real_distribution<double> u(-1.0, 1.0), h(0.05, 0.6);
  int nonempty = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PointCloud cloud(3, 3000 + 100 * trial);
    for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
      cloud.col(k) = Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (trial % 4 == 1) cloud.col(k) = (cloud.col(k) * 10.0).array().round() / 10.0;  // ties
    }
    const KdTreeCloud tree(cloud);
    const Eigen::Vector3d center(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
    const Eigen::Matrix3d axes =
        trial % 3 == 0 ? Eigen::Matrix3d::Identity() : RandomRotation(&rng);
    const Eigen::Vector3d half(h(rng), h(rng), h(rng));
    std::vector<int> sorted, unsorted;
    std::vector<Eigen::Vector3d> world, local;
    tree.PointsInBox(center, axes, half, &sorted);
    tree.PointsInBox(center, axes, half, &unsorted, &world, &local);
    ASSERT_EQ(unsorted.size(), world.size());
    ASSERT_EQ(unsorted.size(), local.size());
    for (std::size_t i = 0; i < unsorted.size(); ++i) {
      const Eigen::Vector3d p = cloud.col(unsorted[i]);
      EXPECT_EQ(world[i], p) << "trial " << trial;
      EXPECT_EQ(local[i], Eigen::Vector3d(axes.transpose() * (p - center))) << "trial " << trial;
    }
    std::vector<int> resorted = unsorted;
    std::sort(resorted.begin(), resorted.end());
    EXPECT_EQ(resorted, sorted) << "trial " << trial;
    nonempty += !sorted.empty();
  }
  EXPECT_GT(nonempty, 30);
}

TEST(DenseRegions, GuaranteesHoldOnRandomDenseClouds) {
  std::mt19937 rng(1602);
  std::uniform_real_distribution<double> u(-1.0, 1.0), len(0.1, 0.5), clear(0.03, 0.12);
  int usable = 0, with_planes = 0;
  RegionOptions hold;
  hold.band = BandPolicy::kHoldAtLink;
  RegionBuilder builders[3] = {RegionBuilder(RegionOptions{}), RegionBuilder(hold),
                               RegionBuilder([] {
                                 RegionOptions o;
                                 o.resolution = 0.0;
                                 return o;
                               }())};
  for (int trial = 0; trial < 200; ++trial) {
    LinkSeed seed;
    const Eigen::Vector3d mid(u(rng), u(rng), u(rng));
    const Eigen::Vector3d d = RandomRotation(&rng).col(0) * (0.5 * len(rng));
    seed.p1 = mid - d;
    seed.p2 = mid + d;
    if (trial % 2 == 1) {  // the link as a capsule of radius 0.02 around the segment
      seed.keep_points.resize(3, 2);
      seed.keep_points << seed.p1, seed.p2;
      seed.keep_radii = Eigen::VectorXd::Constant(2, 0.02);
    }
    // 3 000–6 000 points uniform in a 2.4 m cube around the seed, none within `gap` of it.
    const double gap = clear(rng);
    PointCloud cloud(3, 3000 + 15 * trial);
    for (Eigen::Index k = 0; k < cloud.cols();) {
      const Eigen::Vector3d p = mid + 1.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const double t =
          std::clamp((p - seed.p1).dot(seed.p2 - seed.p1) / (4.0 * d.squaredNorm()), 0.0, 1.0);
      if ((p - seed.p1 - t * (seed.p2 - seed.p1)).norm() > gap) cloud.col(k++) = p;
    }
    const KdTreeCloud tree(cloud);
    RegionBuilder& builder = builders[trial % 3];
    builder.Build(tree, seed);  // warm, then the measured path
    const Region r = builder.Build(tree, seed);
    ASSERT_TRUE(r.usable()) << "trial " << trial << ": " << ToString(r.status) << " " << r.message;
    ++usable;
    with_planes += r.obstacle_planes > 0;
    for (const Eigen::Vector3d& p : {seed.p1, seed.p2}) {
      EXPECT_LT(testing::Violation(r, p), 0.0) << "seed end outside, trial " << trial;
    }
    // With a shift, every point is strictly outside; at resolution 0 (no shift) Liu's planes
    // pass through their points, which may then lie on the boundary (up to rounding).
    const bool shifted = builder.options().PlaneShift() > 0.0;
    for (Eigen::Index k = 0; k < cloud.cols(); ++k) {
      const double v = testing::Violation(r, cloud.col(k));
      ASSERT_TRUE(shifted ? v > 0.0 : v >= -1e-12)
          << "cloud point " << k << " inside (" << v << "), trial " << trial;
    }
    if (seed.keep_points.cols() > 0 && trial % 3 == 1) {  // hold-at-link: the capsule stays in
      for (int i = 0; i < 2; ++i) {
        EXPECT_LE(testing::Violation(r, seed.keep_points.col(i)) + seed.keep_radii[i], 1e-12)
            << "link hull cut, trial " << trial;
      }
    }
  }
  EXPECT_EQ(usable, 200);
  EXPECT_GT(with_planes, 190);
}

}  // namespace
}  // namespace spatialchain
