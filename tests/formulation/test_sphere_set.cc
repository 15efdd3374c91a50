// Sphere sets cover every true link shape of the default robot: dense samples of each shape
// (volume samples and support points on its surface) all lie in some sphere of their body.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/sphere_set.h"

namespace spatialchain {
namespace {

const RobotModel& Robot() {
  static const RobotModel robot =
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf");
  return robot;
}

// Body-frame points of the shape: rejection samples of its bounding box and, for convex
// shapes, support points (on the boundary) in random directions.
std::vector<Eigen::Vector3d> SampleShape(const PlacedShape& ps, std::mt19937& rng) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::AlignedBox3d box = ps.shape.BoundingBox();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p =
        box.min() + box.sizes().cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    if (ps.shape.Contains(p)) out.push_back(ps.origin * p);
  }
  // Boxes' corners, and support points in random directions.
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    if (ps.shape.Contains(p, 1e-12)) out.push_back(ps.origin * p);
  }
  if (ps.shape.IsConvex()) {
    for (int i = 0; i < 4000; ++i) {
      Eigen::Vector3d x;
      ps.shape.Support(Eigen::Vector3d(n(rng), n(rng), n(rng)), &x);
      out.push_back(ps.origin * x);
    }
  }
  return out;
}

void ExpectCovers(const RobotModel& robot, const SphereSet& set) {
  std::mt19937 rng(21);
  for (int b = 0; b < static_cast<int>(robot.bodies.size()); ++b) {
    const std::vector<BodySphere> spheres = set.OfBody(b);
    if (!robot.bodies[b].shapes.empty()) {
      EXPECT_FALSE(spheres.empty()) << "body " << b;
    }
    for (const PlacedShape& ps : robot.bodies[b].shapes) {
      const auto samples = SampleShape(ps, rng);
      ASSERT_GT(samples.size(), 1000u) << ps.link;
      int outside = 0;
      for (const Eigen::Vector3d& p : samples) {
        bool in = false;
        for (const BodySphere& s : spheres) in = in || (p - s.centre).norm() <= s.radius + 1e-9;
        outside += !in;
      }
      EXPECT_EQ(outside, 0) << set.method << ": " << outside << " samples of link " << ps.link
                            << " (" << ShapeKindName(ps.shape.kind()) << ") outside every sphere";
    }
  }
}

void Print(const RobotModel& robot, const SphereSet& set) {
  for (int b = 0; b < static_cast<int>(robot.bodies.size()); ++b) {
    const auto s = set.OfBody(b);
    std::cout << "  " << set.method << " " << robot.bodies[b].name << ": " << s.size() << " x";
    for (const auto& x : s) std::cout << " " << x.radius;
    std::cout << "\n";
  }
}

TEST(SphereSet, Ocs2StyleCoversEveryLinkWithinItsExcess) {
  const RobotModel& robot = Robot();
  Ocs2SphereOptions o;
  const SphereSet set = Ocs2SphereApproximation(robot, o);
  Print(robot, set);
  ExpectCovers(robot, set);
  // Finer excess, more spheres (and still a cover).
  Ocs2SphereOptions fine;
  fine.max_excess_arm = 0.02;
  fine.max_excess_base = 0.06;
  const SphereSet finer = Ocs2SphereApproximation(robot, fine);
  EXPECT_GT(finer.spheres.size(), set.spheres.size());
  ExpectCovers(robot, finer);
  Ocs2SphereOptions bad;
  bad.max_excess_arm = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_FALSE(why.empty());
  EXPECT_THROW(Ocs2SphereApproximation(robot, bad), std::invalid_argument);
}

TEST(SphereSet, RoughCoversEveryLinkWithTwoBaseSpheres) {
  const RobotModel& robot = Robot();
  const SphereSet set = RoughSphereApproximation(robot);
  Print(robot, set);
  ExpectCovers(robot, set);
  // The chassis box 0.762 x 0.612 x 0.26 as two half-boxes: radius ½‖(0.381, 0.612, 0.26)‖.
  const auto base = set.OfBody(0);
  int chassis = 0;
  for (const auto& s : base)
    chassis +=
        std::abs(s.radius - 0.5 * std::sqrt(0.381 * 0.381 + 0.612 * 0.612 + 0.26 * 0.26)) < 1e-9;
  EXPECT_EQ(chassis, 2);
  for (int b = 1; b < static_cast<int>(robot.bodies.size()); ++b) {
    if (!robot.bodies[b].shapes.empty()) {
      EXPECT_EQ(set.OfBody(b).size(), 1u) << b;
    }
  }
}

}  // namespace
}  // namespace spatialchain
