// CloudMemory (perception.memory): what a sensor no longer sees still bounds the regions for
// `duration`, one point per voxel, never twice, never a moving obstacle's point.
#include "spatialchain/control/cloud_memory.h"

#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

namespace spatialchain {
namespace {

PointCloud Points(std::initializer_list<Eigen::Vector3d> ps) {
  PointCloud c(3, static_cast<Eigen::Index>(ps.size()));
  int i = 0;
  for (const auto& p : ps) c.col(i++) = p;
  return c;
}

std::set<std::tuple<double, double, double>> AsSet(const PointCloud& c) {
  std::set<std::tuple<double, double, double>> s;
  for (Eigen::Index i = 0; i < c.cols(); ++i) s.emplace(c(0, i), c(1, i), c(2, i));
  return s;
}

CloudMemory Memory(double duration) {
  CloudMemoryOptions o;
  o.duration = duration;
  o.resolution = 0.05;
  return CloudMemory(o);
}

const Eigen::Vector2d kCentre(0.0, 0.0);

TEST(CloudMemory, PointsLeftOutOfTheCloudAreHandedBackUntilTheyAgeOut) {
  CloudMemory m = Memory(1.0);
  PointCloud out;
  const Eigen::Vector3d a(1.0, 0.2, 0.5), b(-0.5, 1.0, 1.2);
  m.Update(0.0, Points({a, b}), kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 2);
  // b is not seen any more (occluded, out of the field of view): still there for 1 s.
  m.Update(0.5, Points({a}), kCentre, 3.0, nullptr, &out);
  ASSERT_EQ(out.cols(), 2);
  EXPECT_TRUE(out.col(0).isApprox(a));
  EXPECT_TRUE(out.col(1).isApprox(b));
  m.Update(1.0, Points({a}), kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 2);
  m.Update(1.05, Points({a}), kCentre, 3.0, nullptr, &out);  // seen 1.05 s ago: forgotten
  EXPECT_EQ(out.cols(), 1);
  EXPECT_EQ(m.size(), 1u);
}

TEST(CloudMemory, NoMemoryGivesTheCloudAlone) {
  CloudMemory m = Memory(0.0);
  PointCloud out;
  m.Update(0.0, Points({{1, 0, 0}, {0, 1, 0}}), kCentre, 3.0, nullptr, &out);
  m.Update(0.05, Points({{1, 0, 0}}), kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 1);
}

TEST(CloudMemory, AVoxelSeenThisTickIsNotHandedBackTwice) {
  CloudMemory m = Memory(5.0);
  PointCloud out;
  // Two ticks see the same surface with noise below the voxel size: no duplicates.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.004, 0.004);
  PointCloud c(3, 50);
  for (int i = 0; i < 50; ++i) c.col(i) = Eigen::Vector3d(0.05 * i + 0.025, 1.025, 0.525);
  m.Update(0.0, c, kCentre, 3.0, nullptr, &out);
  PointCloud noisy = c;
  for (int i = 0; i < 50; ++i) noisy.col(i) += Eigen::Vector3d(u(rng), u(rng), u(rng));
  m.Update(0.1, noisy, kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 50);
  EXPECT_EQ(AsSet(out), AsSet(noisy));  // this tick's points win over remembered ones
}

TEST(CloudMemory, OutOfRangePointsAreNotHandedBackAndForgottenBeyondAMetreMore) {
  CloudMemory m = Memory(10.0);
  PointCloud out;
  const Eigen::Vector3d near(2.5, 0, 0.3), far(0, 0, 0.3);
  m.Update(0.0, Points({near, far}), kCentre, 3.0, nullptr, &out);
  // The robot moved 3.5 m along -x: `near` is 6 m away (forgotten), `far` 3.5 m (kept, not
  // handed back), then back within range.
  m.Update(0.1, PointCloud(3, 0), Eigen::Vector2d(-3.5, 0), 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 0);
  EXPECT_EQ(m.size(), 1u);
  m.Update(0.2, PointCloud(3, 0), Eigen::Vector2d(-2.5, 0), 3.0, nullptr, &out);
  ASSERT_EQ(out.cols(), 1);
  EXPECT_TRUE(out.col(0).isApprox(far));
}

TEST(CloudMemory, MovingAndNonFinitePointsAreNotRemembered) {
  CloudMemory m = Memory(10.0);
  PointCloud out;
  const Eigen::Vector3d person(1, 1, 1), wall(2, 0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto moving = [&](const Eigen::Vector3d& p) { return (p - person).norm() < 0.2; };
  m.Update(0.0, Points({person, wall, {nan, 0, 0}, {1e9, 0, 0}}), kCentre, 3.0, moving, &out);
  EXPECT_EQ(out.cols(), 4);  // this tick's cloud is passed through as it is
  m.Update(0.1, PointCloud(3, 0), kCentre, 3.0, moving, &out);
  ASSERT_EQ(out.cols(), 1);
  EXPECT_TRUE(out.col(0).isApprox(wall));
}

TEST(CloudMemory, TheVoxelCapBoundsWhatIsRemembered) {
  CloudMemoryOptions o;
  o.duration = 10.0;
  o.max_voxels = 3;
  CloudMemory m(o);
  PointCloud c(3, 10), out;
  for (int i = 0; i < 10; ++i) c.col(i) = Eigen::Vector3d(0.1 * i, 0, 0);
  m.Update(0.0, c, kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(m.size(), 3u);
  m.Update(0.1, PointCloud(3, 0), kCentre, 3.0, nullptr, &out);
  EXPECT_EQ(out.cols(), 3);
}

TEST(CloudMemory, BadOptionsAreNamed) {
  CloudMemoryOptions o;
  std::string why;
  o.duration = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("duration"), std::string::npos);
  o.duration = 1.0;
  o.resolution = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("resolution"), std::string::npos);
  EXPECT_THROW(CloudMemory{o}, std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
