// ESDF (dynamicEDT3D): distances within one cell of the exact distance to the cloud, gradient
// against finite differences inside cells, incremental updates equal to a fresh build.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "common/finite_differences.h"
#include "spatialchain/regions/esdf.h"

namespace spatialchain {
namespace {

EsdfOptions Options() {
  EsdfOptions o;
  o.resolution = 0.05;
  o.max_distance = 2.0;
  o.sensing_radius = 3.0;
  o.lower = Eigen::Vector3d(-1.5, -1.5, 0.0);
  o.upper = Eigen::Vector3d(1.5, 1.5, 1.5);
  return o;
}

// A cloud: points on a few random boxes' faces and some scattered points.
Eigen::Matrix3Xd RandomCloud(std::mt19937& rng, int n, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix3Xd c(3, n);
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) c(a, i) = lo[a] + (hi[a] - lo[a]) * u(rng);
  }
  return c;
}

double Exact(const Eigen::Matrix3Xd& cloud, const Eigen::Vector3d& p) {
  return std::sqrt((cloud.colwise() - p).colwise().squaredNorm().minCoeff());
}

TEST(Esdf, WithinOneCellOfTheExactCloudDistance) {
  std::mt19937 rng(41);
  const EsdfOptions o = Options();
  Esdf esdf(o);
  const Eigen::Matrix3Xd cloud =
      RandomCloud(rng, 60, Eigen::Vector3d(-1.0, -1.0, 0.2), Eigen::Vector3d(1.0, 1.0, 1.2));
  esdf.Update(cloud, Eigen::Vector3d(0, 0, 0.5));
  EXPECT_GT(esdf.num_occupied(), 50);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p = o.lower + 0.05 * Eigen::Vector3d::Ones() +
                              (o.upper - o.lower - 0.1 * Eigen::Vector3d::Ones())
                                  .cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const double exact = Exact(cloud, p);
    const double d = esdf.Distance(p);
    EXPECT_LE(d, o.max_distance);
    if (exact > o.max_distance - 0.1) {
      EXPECT_GT(d, o.max_distance - 0.2);
      continue;
    }
    ++checked;
    worst = std::max(worst, std::abs(d - exact));
    EXPECT_NEAR(d, exact, o.resolution) << "at " << p.transpose();
  }
  EXPECT_GT(checked, 2000);
  std::cout << "  worst |esdf - exact| = " << worst << " m over " << checked << " points\n";
}

TEST(Esdf, GradientMatchesFiniteDifferencesInsideCells) {
  std::mt19937 rng(42);
  const EsdfOptions o = Options();
  Esdf esdf(o);
  esdf.Update(RandomCloud(rng, 40, Eigen::Vector3d(-1, -1, 0.2), Eigen::Vector3d(1, 1, 1.2)),
              Eigen::Vector3d::Zero());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = o.lower + Eigen::Vector3d::Constant(0.1) +
                              (o.upper - o.lower - Eigen::Vector3d::Constant(0.2))
                                  .cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    // Skip stencils that cross a cell-centre plane (kinks of the trilinear interpolant).
    const Eigen::Vector3d f = (p - o.lower) / o.resolution - Eigen::Vector3d::Constant(0.5);
    if (((f.array() - f.array().round()).abs() < 1e-4).any()) continue;
    Eigen::Vector3d g;
    esdf.Distance(p, &g);
    const auto distance = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd::Constant(1, esdf.Distance(Eigen::Vector3d(x)));
    };
    EXPECT_TRUE(testing_util::MatchesDifferences(g.transpose(), distance, p, 1e-5))
        << p.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 1500);
}

void ExpectSameField(const Esdf& a, const Esdf& b) {
  const Eigen::Vector3i n = a.size();
  int differ = 0;
  for (int x = 0; x < n.x(); ++x) {
    for (int y = 0; y < n.y(); ++y) {
      for (int z = 0; z < n.z(); ++z) {
        const Eigen::Vector3i c(x, y, z);
        differ += std::abs(a.CellDistance(c) - b.CellDistance(c)) > 1e-6;
      }
    }
  }
  EXPECT_EQ(differ, 0) << "cells whose distance differs";
  EXPECT_EQ(a.num_occupied(), b.num_occupied());
}

// A sequence of ticks equals one fresh build of what should remain: the last tick's points plus
// earlier points outside the last sensing sphere.
// A snapshot gives exactly the live distances and gradients of its tick, and keeps them after
// the field moves on.
TEST(Esdf, SnapshotFreezesTheTick) {
  std::mt19937 rng(44);
  const EsdfOptions o = Options();
  Esdf esdf(o);
  esdf.Update(RandomCloud(rng, 40, Eigen::Vector3d(-1, -1, 0.2), Eigen::Vector3d(1, 1, 1.2)),
              Eigen::Vector3d::Zero());
  const std::shared_ptr<const EsdfSnapshot> snapshot = esdf.Snapshot();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  std::vector<double> before;
  for (int i = 0; i < 500; ++i) {
    // Some points outside the grid: the clamping is the same too.
    const Eigen::Vector3d p = o.lower - Eigen::Vector3d::Constant(0.2) +
                              (o.upper - o.lower + Eigen::Vector3d::Constant(0.4))
                                  .cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    Eigen::Vector3d g_live, g_snap;
    const double live = esdf.Distance(p, &g_live);
    EXPECT_EQ(snapshot->Distance(p, &g_snap), live);
    EXPECT_EQ(g_snap, g_live);
    points.push_back(p);
    before.push_back(live);
  }
  esdf.Update(RandomCloud(rng, 40, Eigen::Vector3d(-1, -1, 0.2), Eigen::Vector3d(1, 1, 1.2)),
              Eigen::Vector3d::Zero());
  int changed = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(snapshot->Distance(points[i]), before[i]);
    changed += esdf.Distance(points[i]) != before[i];
  }
  EXPECT_GT(changed, 100);  // the live field did move on
}

TEST(Esdf, IncrementalUpdatesEqualAFreshBuild) {
  std::mt19937 rng(43);
  EsdfOptions o = Options();
  o.sensing_radius = 1.2;
  Esdf incremental(o);
  Eigen::Matrix3Xd remembered(3, 0);
  Eigen::Vector3d sensor;
  for (int tick = 0; tick < 4; ++tick) {
    sensor = Eigen::Vector3d(-0.8 + 0.5 * tick, 0.0, 0.6);
    Eigen::Matrix3Xd seen = RandomCloud(rng, 80, sensor - Eigen::Vector3d(1.0, 1.0, 0.5),
                                        sensor + Eigen::Vector3d(1.0, 1.0, 0.5));
    incremental.Update(seen, sensor);
    // What a fresh map keeps: earlier points in cells outside the sphere, and the seen ones.
    Eigen::Matrix3Xd keep(3, 0);
    for (int i = 0; i < remembered.cols(); ++i) {
      const Eigen::Vector3d p = remembered.col(i);
      const Eigen::Vector3d centre =
          o.lower + o.resolution * (((p - o.lower) / o.resolution).array().floor() + 0.5).matrix();
      if ((centre - sensor).norm() > o.sensing_radius) {
        keep.conservativeResize(3, keep.cols() + 1);
        keep.col(keep.cols() - 1) = p;
      }
    }
    remembered.resize(3, keep.cols() + seen.cols());
    remembered << keep, seen;
  }
  Esdf fresh(o);
  fresh.Update(remembered, sensor);
  ExpectSameField(incremental, fresh);
  // And clearing really happened: a cloud seen once and then not at all leaves an empty map.
  Esdf cleared(o);
  cleared.Update(
      RandomCloud(rng, 30, Eigen::Vector3d(-0.3, -0.3, 0.3), Eigen::Vector3d(0.3, 0.3, 0.9)),
      Eigen::Vector3d(0, 0, 0.6));
  EXPECT_GT(cleared.num_occupied(), 0);
  EXPECT_LT(cleared.Distance(Eigen::Vector3d(0, 0, 0.6)), 1.0);
  cleared.Update(Eigen::Matrix3Xd(3, 0), Eigen::Vector3d(0, 0, 0.6));
  EXPECT_EQ(cleared.num_occupied(), 0);
  EXPECT_DOUBLE_EQ(cleared.Distance(Eigen::Vector3d(0, 0, 0.6)), o.max_distance);
}

TEST(Esdf, RejectsBadOptions) {
  EsdfOptions o = Options();
  o.resolution = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_FALSE(why.empty());
  EXPECT_THROW(Esdf{o}, std::invalid_argument);
  o = Options();
  o.upper = o.lower;
  EXPECT_THROW(Esdf{o}, std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
