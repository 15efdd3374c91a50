#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain {
namespace {

const std::string kData = std::string(SC_SOURCE_DIR) + "/data/robots/";
const std::string kTestData = std::string(SC_SOURCE_DIR) + "/tests/data/";

using testing_util::ErrorOf;

TEST(RobotLoader, DefaultRobotHasNineStages) {
  const RobotModel robot = LoadRobotModel(kData + "gen3_mobile.urdf");
  EXPECT_EQ(robot.num_stages(), 9);
  EXPECT_EQ(robot.num_joints(), 6);
  EXPECT_EQ(robot.root_link, "base_link");
  EXPECT_EQ(robot.tip_link, "tool_frame");
  const auto names = robot.StageNames();
  EXPECT_EQ(names[0], "base_x");
  EXPECT_EQ(names[2], "base_yaw");
  EXPECT_EQ(names[3], "joint_1");
  EXPECT_EQ(names[8], "joint_6");
  EXPECT_EQ(robot.joints[0].type, JointType::kContinuous);
  EXPECT_EQ(robot.joints[1].type, JointType::kRevolute);
  EXPECT_DOUBLE_EQ(robot.joints[1].upper, 2.24);
  EXPECT_DOUBLE_EQ(robot.joints[2].lower, -2.57);
  EXPECT_DOUBLE_EQ(robot.joints[4].upper, 2.09);
  EXPECT_DOUBLE_EQ(robot.joints[2].velocity, 1.3963);
  EXPECT_DOUBLE_EQ(robot.joints[3].velocity, 1.2218);
  EXPECT_DOUBLE_EQ(robot.base_limits.vx, 0.5);
  EXPECT_DOUBLE_EQ(robot.base_limits.wz, 1.0);
  // Mount folded into joint 1's origin: (0.2625, 0, 0.2745 + 0.15643).
  EXPECT_NEAR(robot.joints[0].origin.translation().x(), 0.2625, 1e-12);
  EXPECT_NEAR(robot.joints[0].origin.translation().z(), 0.2745 + 0.15643, 1e-12);
  // The base body carries the base box and the arm base cylinder.
  ASSERT_EQ(robot.bodies.size(), 7u);
  ASSERT_EQ(robot.bodies[0].shapes.size(), 2u);
  EXPECT_EQ(robot.bodies[0].shapes[0].shape.kind(), ShapeKind::kBox);
  EXPECT_NEAR(robot.bodies[0].shapes[0].shape.size().x(), 0.381, 1e-12);
  EXPECT_NEAR(robot.bodies[0].shapes[0].origin.translation().z(), 0.13, 1e-12);
  // Sidecar replaced the bicep cylinder with a capsule.
  ASSERT_EQ(robot.bodies[2].shapes.size(), 1u);
  EXPECT_EQ(robot.bodies[2].shapes[0].shape.kind(), ShapeKind::kCapsule);
  // The gripper rides on the last body as a rounded box; the tool frame is 0.12 m beyond.
  ASSERT_EQ(robot.bodies[6].shapes.size(), 2u);
  EXPECT_EQ(robot.bodies[6].shapes[1].shape.kind(), ShapeKind::kSuperellipsoid);
  EXPECT_NEAR(robot.tool.translation().norm(), 0.061525 + 0.12, 1e-12);
  EXPECT_TRUE((robot.bodies[0].region_box.array() == 0.8).all());
  // The base's skeleton segment runs along x through the box centre.
  EXPECT_NEAR(robot.bodies[0].segment_start.z(), 0.13, 0.2);
  EXPECT_GT((robot.bodies[0].segment_end - robot.bodies[0].segment_start).norm(), 0.1);
}

TEST(RobotLoader, WithoutSidecarUsesUrdfShapesAndDefaults) {
  RobotLoadOptions options;
  options.sidecar = "none";
  const RobotModel robot = LoadRobotModel(kData + "gen3_mobile.urdf", options);
  EXPECT_EQ(robot.num_stages(), 9);
  EXPECT_EQ(robot.bodies[2].shapes[0].shape.kind(), ShapeKind::kCylinder);
}

TEST(RobotLoader, SecondArmWithPrismaticAndFixedLinks) {
  const RobotModel robot = LoadRobotModel(kTestData + "test_arm.urdf");
  EXPECT_EQ(robot.num_joints(), 4);
  EXPECT_EQ(robot.joints[0].type, JointType::kPrismatic);
  EXPECT_EQ(robot.joints[3].type, JointType::kContinuous);
  // Deepest leaves tcp and camera share the hand: the tip is their common ancestor.
  EXPECT_EQ(robot.tip_link, "hand");
  EXPECT_NEAR(robot.joints[2].axis.norm(), 1.0, 1e-12);
  // The lidar (fixed to the chassis) is part of the base body.
  bool lidar = false;
  for (const auto& s : robot.bodies[0].shapes) lidar |= s.link == "lidar";
  EXPECT_TRUE(lidar);
  const RobotModel tcp = ParseRobotModel(
      [] {
        std::ifstream in(kTestData + "test_arm.urdf");
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      }(),
      "test_arm", "tcp");
  EXPECT_EQ(tcp.tip_link, "tcp");
  EXPECT_NEAR(tcp.tool.translation().x(), 0.08, 1e-12);
}

TEST(RobotLoader, ErrorsAreClear) {
  std::string e = ErrorOf([] { LoadRobotModel(kTestData + "does_not_exist.urdf"); });
  EXPECT_NE(e.find("does_not_exist.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;

  e = ErrorOf([] { LoadRobotModel(kTestData + "malformed.urdf"); });
  EXPECT_NE(e.find("malformed.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed URDF"), std::string::npos) << e;

  e = ErrorOf([] { LoadRobotModel(kTestData + "branching.urdf"); });
  EXPECT_NE(e.find("branches"), std::string::npos) << e;
  EXPECT_NE(e.find("--tip"), std::string::npos) << e;
  RobotLoadOptions left;
  left.tip = "left_b";
  const RobotModel robot = LoadRobotModel(kTestData + "branching.urdf", left);
  EXPECT_EQ(robot.num_joints(), 2);
  EXPECT_EQ(robot.joints[0].name, "left_1");
  EXPECT_EQ(robot.ignored_links.size(), 2u);

  e = ErrorOf([] { LoadRobotModel(kTestData + "planar_joint.urdf"); });
  EXPECT_NE(e.find("planar"), std::string::npos) << e;
  EXPECT_NE(e.find("slide_plane"), std::string::npos) << e;

  RobotLoadOptions bad_tip;
  bad_tip.tip = "nope";
  e = ErrorOf([&] { LoadRobotModel(kTestData + "test_arm.urdf", bad_tip); });
  EXPECT_NE(e.find("'nope'"), std::string::npos) << e;
}

TEST(RobotLoader, SidecarErrorsNameFileAndKey) {
  std::ifstream in(kTestData + "test_arm.urdf");
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string e = ErrorOf([&] { ParseRobotModel(xml, "arm", "", "colour: red\n", "side.yaml"); });
  EXPECT_NE(e.find("side.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'colour'"), std::string::npos) << e;
  e = ErrorOf([&] {
    ParseRobotModel(xml, "arm", "", "links:\n  ghost: {region_box: [1, 1, 1]}\n", "side.yaml");
  });
  EXPECT_NE(e.find("ghost"), std::string::npos) << e;
  e = ErrorOf([&] {
    ParseRobotModel(xml, "arm", "",
                    "links:\n  hand:\n    shapes:\n      - {type: sphere, radius: -1}\n",
                    "side.yaml");
  });
  EXPECT_NE(e.find("links.hand.shapes[0]"), std::string::npos) << e;
  e = ErrorOf([&] {
    ParseRobotModel(xml, "arm", "", "base: {velocity_limits: [1, .nan, 1]}\n", "side.yaml");
  });
  EXPECT_NE(e.find("base.velocity_limits"), std::string::npos) << e;
  // Exponents beyond int's range are refused by name, not cast (UBSan found the cast).
  e = ErrorOf([&] {
    ParseRobotModel(xml, "arm", "",
                    "links:\n  hand:\n    shapes:\n      - {type: superellipsoid, semi_axes: "
                    "[0.1, 0.1, 0.1], exponent: 3.0e17}\n",
                    "side.yaml");
  });
  EXPECT_NE(e.find("links.hand.shapes[0].exponent"), std::string::npos) << e;
  e = ErrorOf([&] {
    ParseRobotModel(xml, "arm", "",
                    "links:\n  hand:\n    shapes:\n      - {type: polynomial, bounds: [1, 1, 1], "
                    "inequalities: [[[1, 0, 0, 0], [-1, 1.0e12, 0, 0]]]}\n",
                    "side.yaml");
  });
  EXPECT_NE(e.find("links.hand.shapes[0].inequalities[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("exponents must be integers in [0, 64]"), std::string::npos) << e;
  e = ErrorOf([&] { ParseRobotModel(xml, "arm", "", "links: [unclosed\n", "side.yaml"); });
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  // A valid sidecar shape is attached with its origin composed with the link offset.
  const RobotModel robot = ParseRobotModel(
      xml, "arm", "",
      "links:\n  camera:\n    shapes:\n      - {type: ellipsoid, semi_axes: [0.01, 0.02, 0.03], "
      "origin: {xyz: [0, 0, 0.01]}}\n",
      "side.yaml");
  const auto& shapes = robot.bodies.back().shapes;
  ASSERT_FALSE(shapes.empty());
  EXPECT_EQ(shapes.back().shape.kind(), ShapeKind::kEllipsoid);
  EXPECT_NEAR(shapes.back().origin.translation().z(), 0.03, 1e-12);
}

TEST(ChainConfiguration, ParseAndValidate) {
  const RobotModel robot = LoadRobotModel(kData + "gen3_mobile.urdf");
  const auto c = ChainConfiguration::Parse("1,2,0.5,0,0.1,0.2,0.3,0.4,0.5", 6);
  EXPECT_DOUBLE_EQ(c.y, 2.0);
  EXPECT_DOUBLE_EQ(c.q[5], 0.5);
  EXPECT_NO_THROW(c.Validate(robot));
  std::string e = ErrorOf([] { ChainConfiguration::Parse("1,2", 6); });
  EXPECT_NE(e.find("expected 9"), std::string::npos) << e;
  e = ErrorOf([] { ChainConfiguration::Parse("1,2,x,0,0,0,0,0,0", 6); });
  EXPECT_NE(e.find("'x'"), std::string::npos) << e;
  ChainConfiguration nan = c;
  nan.q[2] = std::nan("");
  e = ErrorOf([&] { nan.Validate(robot); });
  EXPECT_NE(e.find("q[2] (joint_3)"), std::string::npos) << e;
  nan = c;
  nan.yaw = INFINITY;
  e = ErrorOf([&] { nan.Validate(robot); });
  EXPECT_NE(e.find("yaw"), std::string::npos) << e;
}

}  // namespace
}  // namespace spatialchain
