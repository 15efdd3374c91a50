// The URDF collision geometry shared by the ground truth and the RRT planner: pieces and
// self-collision pairs of the gen3 robot, the exact floor distance, box distances, errors.
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/urdf_collision.h"

namespace spatialchain {
namespace {

const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

Eigen::Isometry3d RandomPose(std::mt19937* rng, double z_lo, double z_hi) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(u(*rng), u(*rng), u(*rng), u(*rng)).normalized().matrix();
  T.translation() = Eigen::Vector3d(u(*rng), u(*rng), z_lo + 0.5 * (z_hi - z_lo) * (1 + u(*rng)));
  return T;
}

TEST(UrdfCollision, Gen3PiecesSelfPairsAndAllowedPairs) {
  const RobotModel robot = LoadRobotModel(kRobot);
  const UrdfCollision m = LoadUrdfCollision(robot, ReadUrdfText(robot));
  // One cylinder or box per URDF link with a <collision> (the URDF's, not the sidecar's).
  ASSERT_EQ(m.pieces.size(), 9u);
  ASSERT_EQ(m.links.size(), 9u);
  EXPECT_EQ(m.links.front(), "base_link");
  EXPECT_EQ(m.links.back(), "end_effector_link");
  EXPECT_TRUE(m.warnings.empty());
  const std::set<std::pair<std::string, std::string>> allowed(m.allowed.begin(), m.allowed.end());
  for (const ChainJoint& j : robot.joints) {  // adjacent links are allowed
    const auto p = std::minmax(j.parent_link, j.child_link);
    EXPECT_EQ(allowed.count({p.first, p.second}), 1u) << j.name;
  }
  // Self pairs: exactly the pieces of different bodies whose links are not allowed.
  const std::set<std::pair<int, int>> pairs(m.self_pairs.begin(), m.self_pairs.end());
  int expected = 0;
  for (std::size_t i = 0; i < m.pieces.size(); ++i) {
    for (std::size_t j = i + 1; j < m.pieces.size(); ++j) {
      const auto names = std::minmax(m.links[m.pieces[i].link], m.links[m.pieces[j].link]);
      const bool checked =
          m.pieces[i].body != m.pieces[j].body && !allowed.count({names.first, names.second});
      expected += checked;
      EXPECT_EQ(pairs.count({static_cast<int>(i), static_cast<int>(j)}), checked ? 1u : 0u)
          << names.first << " / " << names.second;
    }
  }
  EXPECT_EQ(static_cast<int>(m.self_pairs.size()), expected);
  EXPECT_FALSE(allowed.count({"base_link", "bracelet_link"}));  // the pair the RRT touched
  EXPECT_GT(expected, 5);
}

TEST(UrdfCollision, LowestZIsTheDistanceToTheFloor) {
  const RobotModel robot = LoadRobotModel(kRobot);
  UrdfCollision m = LoadUrdfCollision(robot, ReadUrdfText(robot));
  m.pieces.push_back(BoxPiece(Eigen::Vector3d(0.3, 0.1, 0.05)));
  // The floor as a slab whose top face is z = 0, wide enough under every piece.
  const CollisionPiece floor = BoxPiece(Eigen::Vector3d(3, 3, 0.5));
  Eigen::Isometry3d floor_pose = Eigen::Isometry3d::Identity();
  floor_pose.translation().z() = -0.5;
  std::mt19937 rng(7);
  for (const CollisionPiece& p : m.pieces) {
    for (int k = 0; k < 200; ++k) {
      const Eigen::Isometry3d T = RandomPose(&rng, 0.5, 1.5);
      const double z = p.LowestZ(T);
      ASSERT_GT(z, 0.0);
      // FCL's GJK stops within ~1e-5 m for the cylinders (boxes: exact to rounding).
      EXPECT_NEAR(z, PieceDistance(p, T, floor, floor_pose), 5e-5)
          << "piece kind " << static_cast<int>(p.kind);
    }
  }
}

TEST(UrdfCollision, BoxDistancesAreExactAndOverlapIsNotPositive) {
  const CollisionPiece a = BoxPiece(Eigen::Vector3d(0.5, 0.2, 0.1));
  const CollisionPiece b = BoxPiece(Eigen::Vector3d(0.1, 0.1, 0.1));
  Eigen::Isometry3d pa = Eigen::Isometry3d::Identity(), pb = Eigen::Isometry3d::Identity();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.61, 3.0);
  for (int k = 0; k < 50; ++k) {
    const double x = u(rng);
    pb.translation() = Eigen::Vector3d(x, 0.05, 0.0);
    EXPECT_NEAR(PieceDistance(a, pa, b, pb), x - 0.6, 1e-9);
  }
  pb.translation() = Eigen::Vector3d(0.3, 0.0, 0.0);
  EXPECT_LE(PieceDistance(a, pa, b, pb), 0.0);
  EXPECT_NEAR(a.bound_radius, Eigen::Vector3d(0.5, 0.2, 0.1).norm(), 1e-15);
}

TEST(UrdfCollision, BadUrdfTextIsAnError) {
  const RobotModel robot = LoadRobotModel(kRobot);
  auto message = [&](const std::string& xml) {
    try {
      LoadUrdfCollision(robot, xml);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("<robot").find("malformed URDF"), std::string::npos);
  EXPECT_NE(message("<robot name='r'><link name='base_link'/></robot>").find("no URDF link"),
            std::string::npos);
  RobotModel missing = robot;
  missing.source = "/nonexistent/robot.urdf";
  EXPECT_THROW(ReadUrdfText(missing), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
