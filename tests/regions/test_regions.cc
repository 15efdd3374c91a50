// Free regions: containment of the seed, no point inside, true obstacles outside (FCL),
// degenerate seeds, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "region_test_util.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/link_seed.h"
#include "spatialchain/regions/obstacle_box.h"
#include "spatialchain/regions/region_builder.h"

namespace spatialchain {
namespace {

using testing::CheckWithFcl;
using testing::SegmentBoxDistance;
using testing::Violation;

constexpr RegionMethod kMethods[] = {RegionMethod::kEllipsoid, RegionMethod::kBox};

LinkSeed Seed(const Eigen::Vector3d& p1, const Eigen::Vector3d& p2, const Eigen::Vector3d& box) {
  LinkSeed s;
  s.p1 = p1;
  s.p2 = p2;
  s.box = box;
  return s;
}

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

// The seed lies in the region: its ends and points along it satisfy A x ≤ b.
void ExpectContainsSeed(const Region& r, const LinkSeed& s, double tol = 1e-9) {
  for (int k = 0; k <= 20; ++k) {
    const Eigen::Vector3d x = s.p1 + (k / 20.0) * (s.p2 - s.p1);
    EXPECT_LE(Violation(r, x), tol) << "seed point " << k << " outside";
  }
}

TEST(LinkSeed, SegmentFrameConvention) {
  // Horizontal: h is horizontal, the frame is right-handed and orthonormal.
  Eigen::Matrix3d F = SegmentFrame(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 0.5));
  EXPECT_LT((F.transpose() * F - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(F.determinant(), 1.0, 1e-12);
  EXPECT_LT((F.col(0) - Eigen::Vector3d(2, 1, 0.5).normalized()).norm(), 1e-12);
  EXPECT_NEAR(F(2, 1), 0.0, 1e-15);
  // Vertical: h = −x.
  F = SegmentFrame(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 1, 0.3));
  EXPECT_LT((F.col(0) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((F.col(1) + Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_NEAR(F.determinant(), 1.0, 1e-12);
  // Point seed: d = x.
  F = SegmentFrame(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, 1, 0));
  EXPECT_LT((F.col(0) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  const LocalBox box = MakeLocalBox(Seed({0, 0, 0}, {0.6, 0, 0}, {0.4, 0.3, 0.2}));
  EXPECT_LT((box.half_extents - Eigen::Vector3d(0.7, 0.3, 0.2)).norm(), 1e-15);
  EXPECT_LT((box.center - Eigen::Vector3d(0.3, 0, 0)).norm(), 1e-15);
  EXPECT_THROW(MakeLocalBox(Seed({0, 0, 0}, {1, 0, 0}, {0.4, 0.0, 0.3})), std::invalid_argument);
  EXPECT_THROW(MakeLocalBox(Seed({0, 0, 0}, {0, 0, 0}, {0.0, 0.3, 0.3})), std::invalid_argument);
  EXPECT_THROW(MakeLocalBox(Seed({0, 0, std::nan("")}, {0, 0, 0}, {0.4, 0.3, 0.3})),
               std::invalid_argument);
}

TEST(Regions, EmptyCloudGivesExactlyTheLocalBox) {
  std::mt19937 rng(2);
  const KdTreeCloud empty;
  std::vector<LinkSeed> seeds = {
      Seed({0, 0, 0.13}, {0.7, 0, 0.13}, BaseRegionBox()),
      Seed({0.2, 0.1, 0.3}, {0.2, 0.1, 0.7}, ArmRegionBox()),  // vertical
      Seed({1, 2, 3}, {1, 2, 3}, {0.2, 0.3, 0.4}),             // point seed
  };
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d p1 = 2.0 * RandomUnit(&rng);
    seeds.push_back(Seed(p1, p1 + 0.3 * RandomUnit(&rng), {0.4, 0.3, 0.2}));
  }
  for (RegionMethod method : kMethods) {
    RegionOptions options;
    options.method = method;
    for (const LinkSeed& s : seeds) {
      const Region r = BuildRegion(empty, s, options);
      ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
      const LocalBox box = MakeLocalBox(s);
      const double length = (s.p2 - s.p1).norm();
      EXPECT_NEAR(r.volume, (length + 2 * s.box.x()) * 4 * s.box.y() * s.box.z(), 1e-12);
      EXPECT_LT((r.center - 0.5 * (s.p1 + s.p2)).norm(), 1e-12);
      EXPECT_EQ(r.A.rows(), 6);
      ASSERT_EQ(r.vertices.cols(), 8);
      // Every wall where it belongs: each box corner is a vertex (catches a flipped wall).
      const auto corners = box.Corners();
      for (int k = 0; k < 8; ++k) {
        const double d = (r.vertices.colwise() - corners.col(k)).colwise().norm().minCoeff();
        EXPECT_LT(d, 1e-12) << "corner " << k;
      }
      EXPECT_EQ(r.cloud_points, 0);
      ExpectContainsSeed(r, s);
    }
  }
}

TEST(Regions, KnownCutVolumeAndCentre) {
  // Seed along x; one point beside its middle at y = 0.2: region = box ∩ {y ≤ 0.2}.
  PointCloud cloud(3, 1);
  cloud.col(0) = Eigen::Vector3d(0.0, 0.2, 0.0);
  const KdTreeCloud tree(cloud);
  const LinkSeed s = Seed({-0.1, 0, 0}, {0.1, 0, 0}, {0.4, 0.3, 0.25});
  RegionOptions options;
  options.resolution = 0.0;
  for (RegionMethod method : kMethods) {
    options.method = method;
    const Region r = BuildRegion(tree, s, options);
    ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
    EXPECT_NEAR(r.volume, 1.0 * 0.5 * 0.5, 1e-12);
    EXPECT_LT((r.center - Eigen::Vector3d(0.0, -0.05, 0.0)).norm(), 1e-12);
    EXPECT_EQ(r.A.rows(), 6);
    EXPECT_EQ(r.cloud_points, 1);
    // With a margin the plane moves by exactly the margin.
    RegionOptions shifted = options;
    shifted.margin = 0.05;
    const Region m = BuildRegion(tree, s, shifted);
    ASSERT_EQ(m.status, RegionStatus::kOk) << m.message;
    EXPECT_NEAR(m.volume, 1.0 * 0.45 * 0.5, 1e-12);
    EXPECT_NEAR(Violation(m, cloud.col(0)), 0.05, 1e-12);
  }
  // Resolution r shifts by r/√2.
  options.method = RegionMethod::kEllipsoid;
  options.resolution = 0.1;
  const Region r = BuildRegion(tree, s, options);
  EXPECT_NEAR(Violation(r, cloud.col(0)), 0.1 / std::sqrt(2.0), 1e-12);
}

TEST(Regions, RandomCloudsContainSeedAndNoPoint) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RegionOptions options;
  options.resolution = 0.0;
  options.margin = 0.01;
  int ok = 0, total = 0;
  for (int trial = 0; trial < 40; ++trial) {
    PointCloud cloud(3, 400);
    for (int i = 0; i < 400; ++i) cloud.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const KdTreeCloud tree(cloud);
    const Eigen::Vector3d p1 = 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const double length = trial % 5 == 0 ? 0.0 : 0.05 + 0.3 * std::abs(u(rng));
    const LinkSeed s = Seed(p1, p1 + length * RandomUnit(&rng), ArmRegionBox());
    for (RegionMethod method : kMethods) {
      options.method = method;
      const Region r = BuildRegion(tree, s, options);
      ++total;
      ASSERT_TRUE(r.usable()) << ToString(r.status) << ": " << r.message;
      ok += r.safe();
      ExpectContainsSeed(r, s);
      ASSERT_TRUE(r.A.allFinite() && r.b.allFinite() && r.vertices.allFinite());
      EXPECT_GT(r.CenteredOffsets().minCoeff(), 0.0);
      // No point of the whole cloud inside; ≥ margin away when safe.
      for (int i = 0; i < 400; ++i) {
        const double v = Violation(r, cloud.col(i));
        EXPECT_GT(v, 0.0) << "point " << i << " inside";
        if (r.safe()) {
          EXPECT_GE(v, options.margin - 1e-12) << "point " << i;
        }
        EXPECT_GE(v, r.min_clearance - 1e-12);
      }
      // Cropped through the tree to the grown box only.
      const LocalBox box = MakeLocalBox(s);
      int in_box = 0;
      for (int i = 0; i < 400; ++i) {
        const Eigen::Vector3d l = box.ToLocal(cloud.col(i));
        in_box += (l.cwiseAbs().array() <= box.half_extents.array() + options.PlaneShift()).all();
      }
      EXPECT_EQ(r.cloud_points, in_box);
      // The region stays in the local box.
      for (Eigen::Index v = 0; v < r.vertices.cols(); ++v) {
        const Eigen::Vector3d l = box.ToLocal(r.vertices.col(v));
        EXPECT_LE((l.cwiseAbs() - box.half_extents).maxCoeff(), 1e-9);
      }
    }
  }
  EXPECT_GE(ok, total * 3 / 4) << "too many clamped regions";
}

// Forest of cubes sampled at `resolution`; seeds with true clearance above the shift. Every
// region must be safe, and FCL must find every true cube outside it by at least the margin.
TEST(Regions, SampledBoxesAreOutsideTheRegionFcl) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double resolution = 0.05;
  RegionOptions options;
  options.resolution = resolution;
  options.margin = 0.01;
  int checked_boxes = 0, seeds_done = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const auto boxes = testing::RandomCubes(
        &rng, 60, Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, 0.1), Eigen::Vector3d(2, 2, 2.9)),
        0.1);
    const KdTreeCloud tree(SampleBoxSurfaces(boxes, resolution));
    for (int attempt = 0; attempt < 30 && seeds_done < 6 * (trial + 1); ++attempt) {
      const Eigen::Vector3d p1(-1 + 2 * u(rng), -1 + 2 * u(rng), 0.3 + 2.2 * u(rng));
      const double length = attempt % 4 == 0 ? 0.0 : 0.1 + 0.3 * u(rng);
      const LinkSeed s = Seed(p1, p1 + length * RandomUnit(&rng), ArmRegionBox());
      double clearance = 1e9;
      for (const auto& b : boxes)
        clearance = std::min(clearance, SegmentBoxDistance(s.p1, s.p2, b));
      // Samples are then farther than the shift from the seed: no clamping allowed.
      if (clearance < options.PlaneShift() + 0.005) continue;
      ++seeds_done;
      for (RegionMethod method : kMethods) {
        options.method = method;
        const Region r = BuildRegion(tree, s, options);
        if (method == RegionMethod::kBox && r.status == RegionStatus::kClearanceClamped) {
          continue;  // a box wall cannot always keep a diagonal point a full shift away
        }
        ASSERT_EQ(r.status, RegionStatus::kOk) << ToString(method) << ": " << r.message;
        ExpectContainsSeed(r, s);
        for (Eigen::Index i = 0; i < tree.size(); ++i) {
          ASSERT_GE(Violation(r, tree.point(static_cast<int>(i))), options.PlaneShift() - 1e-9);
        }
        const LocalBox box = MakeLocalBox(s);
        for (const auto& b : boxes) {
          if ((b.center - box.center).norm() > box.half_extents.norm() + 0.5) continue;
          const auto fcl = CheckWithFcl(r, b);
          EXPECT_FALSE(fcl.collide) << "trial " << trial << " " << ToString(method);
          EXPECT_GE(fcl.distance, options.margin - 1e-4) << "trial " << trial;
          ++checked_boxes;
          // Independent check: the true surface sampled 5× finer stays outside.
          const PointCloud fine = SampleBoxSurfaces({b}, resolution / 5.0);
          for (Eigen::Index i = 0; i < fine.cols(); ++i) {
            ASSERT_GE(Violation(r, fine.col(i)), options.margin - 1e-9);
          }
        }
      }
    }
  }
  EXPECT_GE(seeds_done, 40);
  EXPECT_GE(checked_boxes, 100);
}

TEST(Regions, ObstaclePointOnTheSeedGivesNoRegion) {
  const LinkSeed s = Seed({0, 0, 0}, {0.4, 0, 0}, ArmRegionBox());
  for (const Eigen::Vector3d& on :
       {Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d(0.0, 0, 0), Eigen::Vector3d(0.4, 0, 0)}) {
    PointCloud cloud(3, 2);
    cloud.col(0) = Eigen::Vector3d(0.2, 0.1, 0.05);
    cloud.col(1) = on;
    const KdTreeCloud tree(cloud);
    for (RegionMethod method : kMethods) {
      RegionOptions options;
      options.method = method;
      const Region r = BuildRegion(tree, s, options);
      EXPECT_EQ(r.status, RegionStatus::kObstacleOnSeed);
      EXPECT_FALSE(r.usable());
      EXPECT_EQ(r.A.rows(), 0);
      EXPECT_NE(r.message.find("on the seed"), std::string::npos) << r.message;
      EXPECT_FALSE(r.Contains(Eigen::Vector3d(0.1, 0, 0)));
    }
  }
  // Point seed with an obstacle on the point.
  PointCloud cloud(3, 1);
  cloud.col(0) = Eigen::Vector3d(1, 1, 1);
  EXPECT_EQ(BuildRegion(KdTreeCloud(cloud), Seed({1, 1, 1}, {1, 1, 1}, ArmRegionBox()), {}).status,
            RegionStatus::kObstacleOnSeed);
}

TEST(Regions, PointCloserThanTheShiftIsClampedAndReported) {
  const LinkSeed s = Seed({0, 0, 0}, {0.4, 0, 0}, ArmRegionBox());
  for (const Eigen::Vector3d& near :
       {Eigen::Vector3d(0.2, 0.01, 0.0), Eigen::Vector3d(0.2, 1e-4, -1e-4),
        Eigen::Vector3d(0.41, 0.0, 0.0)}) {
    PointCloud cloud(3, 1);
    cloud.col(0) = near;
    const KdTreeCloud tree(cloud);
    for (RegionMethod method : kMethods) {
      RegionOptions options;  // shift 0.05/√2 ≈ 0.035 > distance
      options.method = method;
      const Region r = BuildRegion(tree, s, options);
      ASSERT_EQ(r.status, RegionStatus::kClearanceClamped) << r.message;
      EXPECT_TRUE(r.usable());
      EXPECT_FALSE(r.safe());
      EXPECT_EQ(r.clamped_planes, 1);
      EXPECT_LT(r.min_clearance, options.PlaneShift());
      EXPECT_GT(Violation(r, near), 0.0);
      EXPECT_GE(Violation(r, near), r.min_clearance - 1e-15);
      ExpectContainsSeed(r, s, 0.0);
      EXPECT_GT(r.CenteredOffsets().minCoeff(), 0.0);
    }
  }
}

TEST(Regions, ZeroLengthSeedIsAPointSeed) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  PointCloud cloud(3, 300);
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d x(u(rng), u(rng), u(rng));
    if (x.norm() < 0.1) x *= 0.1 / x.norm() + 1.0;
    cloud.col(i) = x;
  }
  const KdTreeCloud tree(cloud);
  const LinkSeed s = Seed({0, 0, 0}, {0, 0, 0}, {0.3, 0.3, 0.3});
  RegionOptions options;
  options.resolution = 0.0;
  for (RegionMethod method : kMethods) {
    options.method = method;
    const Region r = BuildRegion(tree, s, options);
    ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
    EXPECT_LT(Violation(r, Eigen::Vector3d::Zero()), 0.0);
    // Zero shift: points may lie on the boundary (up to rounding), never inside.
    for (int i = 0; i < 300; ++i) EXPECT_GE(Violation(r, cloud.col(i)), -1e-12);
    EXPECT_GT(r.volume, 0.0);
  }
  // Nearly zero length (below kPointSeedLength) behaves the same way.
  const LinkSeed tiny = Seed({0, 0, 0}, {1e-12, 0, 0}, {0.3, 0.3, 0.3});
  options.method = RegionMethod::kEllipsoid;
  const Region a = BuildRegion(tree, s, options), b = BuildRegion(tree, tiny, options);
  EXPECT_NEAR(a.volume, b.volume, 1e-9);
}

TEST(Regions, GlobalBoundsClipAndRejectSeedsLeavingThem) {
  RegionOptions options;
  options.use_bounds = true;
  options.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 0.5));
  const KdTreeCloud empty;
  // Base-sized box around a seed near the floor and a corner: each bound wall clips.
  const LinkSeed s = Seed({0.6, 0.6, 0.1}, {0.8, 0.8, 0.15}, BaseRegionBox());
  for (RegionMethod method : kMethods) {
    options.method = method;
    const Region r = BuildRegion(empty, s, options);
    ASSERT_EQ(r.status, RegionStatus::kOk) << r.message;
    for (Eigen::Index v = 0; v < r.vertices.cols(); ++v) {
      EXPECT_TRUE(options.bounds.exteriorDistance(r.vertices.col(v)) < 1e-12);
    }
    EXPECT_NEAR(r.vertices.row(2).minCoeff(), 0.0, 1e-12);  // floor
    EXPECT_NEAR(r.vertices.row(2).maxCoeff(), 0.5, 1e-12);  // ceiling
    EXPECT_NEAR(r.vertices.row(0).maxCoeff(), 1.0, 1e-12);  // +x wall
    EXPECT_NEAR(r.vertices.row(1).maxCoeff(), 1.0, 1e-12);  // +y wall
    ExpectContainsSeed(r, s);
  }
  const LinkSeed out = Seed({0.6, 0.6, 0.1}, {1.2, 0.6, 0.1}, ArmRegionBox());
  const Region r = BuildRegion(empty, out, options);
  EXPECT_EQ(r.status, RegionStatus::kSeedOutOfBounds);
  EXPECT_NE(r.message.find("bounds"), std::string::npos);
  // A seed ending on the box walls (a = 0) is still contained.
  options.use_bounds = false;
  const LinkSeed flush = Seed({0, 0, 0}, {0.3, 0.1, 0}, {0.0, 0.2, 0.2});
  const Region f = BuildRegion(empty, flush, options);
  ASSERT_EQ(f.status, RegionStatus::kOk) << f.message;
  ExpectContainsSeed(f, flush, 1e-12);
}

TEST(Regions, PlaneLimitIsAStatus) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  PointCloud cloud(3, 200);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d d = RandomUnit(&rng);
    cloud.col(i) = (0.15 + 0.1 * std::abs(u(rng))) * d;
  }
  RegionOptions options;
  options.max_planes = 2;
  const Region r =
      BuildRegion(KdTreeCloud(cloud), Seed({0, 0, 0}, {0, 0, 0}, ArmRegionBox()), options);
  EXPECT_EQ(r.status, RegionStatus::kPlaneLimit);
  EXPECT_FALSE(r.usable());
}

TEST(Regions, BuildAllIsDeterministicAcrossRunsAndThreads) {
  std::mt19937 rng(31);
  const auto boxes = testing::RandomCubes(
      &rng, 80, Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, 0.1), Eigen::Vector3d(2, 2, 2.9)), 0.1);
  const KdTreeCloud tree(SampleBoxSurfaces(boxes, 0.05));
  std::vector<LinkSeed> seeds;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 9; ++i) {
    const Eigen::Vector3d p1(u(rng), u(rng), 1.2 + u(rng));
    seeds.push_back(
        Seed(p1, p1 + 0.3 * RandomUnit(&rng), i == 0 ? BaseRegionBox() : ArmRegionBox()));
  }
  for (RegionMethod method : kMethods) {
    RegionOptions options;
    options.method = method;
    RegionBuilder one(options);
    std::vector<Region> a, b, c;
    one.BuildAll(tree, seeds, &a);
    one.BuildAll(tree, seeds, &b);
    options.threads = 2;
    RegionBuilder two(options);
    two.BuildAll(tree, seeds, &c);
    ASSERT_EQ(a.size(), seeds.size());
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      for (const std::vector<Region>* other : {&b, &c}) {
        const Region& x = a[i];
        const Region& y = (*other)[i];
        EXPECT_EQ(x.status, y.status);
        EXPECT_EQ(x.message, y.message);
        ASSERT_EQ(x.A.rows(), y.A.rows());
        EXPECT_TRUE((x.A.array() == y.A.array()).all());
        EXPECT_TRUE((x.b.array() == y.b.array()).all());
        ASSERT_EQ(x.vertices.cols(), y.vertices.cols());
        EXPECT_TRUE((x.vertices.array() == y.vertices.array()).all());
        EXPECT_EQ(x.faces, y.faces);
        EXPECT_EQ(x.volume, y.volume);
        EXPECT_EQ(x.center, y.center);
        EXPECT_EQ(x.min_clearance, y.min_clearance);
        EXPECT_EQ(x.cloud_points, y.cloud_points);
        EXPECT_EQ(x.obstacle_planes, y.obstacle_planes);
      }
      // The one-link call agrees with the batch.
      const Region single = BuildRegion(tree, seeds[i], RegionOptions{one.options()});
      EXPECT_TRUE((single.b.array() == a[i].b.array()).all());
    }
  }
  // An invalid seed anywhere throws before any work, naming its index.
  seeds[4].box.y() = -1.0;
  RegionBuilder builder(RegionOptions{});
  std::vector<Region> out;
  try {
    builder.BuildAll(tree, seeds, &out);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("LinkSeed 4"), std::string::npos) << e.what();
  }
}

TEST(Regions, OptionsValidation) {
  RegionOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.margin = -0.1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("margin"), std::string::npos);
  EXPECT_THROW(RegionBuilder{o}, std::invalid_argument);
  o = RegionOptions{};
  o.use_bounds = true;  // empty default box
  EXPECT_FALSE(o.IsValid(&why));
  o = RegionOptions{};
  o.threads = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(ParseRegionMethod("box"), RegionMethod::kBox);
  EXPECT_EQ(ParseRegionMethod("ellipsoid"), RegionMethod::kEllipsoid);
  EXPECT_THROW(ParseRegionMethod("firi"), std::invalid_argument);
  EXPECT_NEAR(o.PlaneShift(), 0.05 / std::sqrt(2.0), 1e-15);
}

}  // namespace
}  // namespace spatialchain
