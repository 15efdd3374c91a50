// A plain URDF without a sidecar (issue 11, "any arm on any base"): every value a sidecar would
// supply gets its documented default (robot_loader.h "Defaults"), the region boxes hold the
// collision shapes, velocity limits come from the URDF, and the chain solves a small reach.
// What cannot be defaulted fails with the file and the field named.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

using testing_util::ErrorOf;

const std::string kGen3 = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

RobotModel LoadWithoutSidecar(const std::string& path) {
  RobotLoadOptions o;
  o.sidecar = "none";
  return LoadRobotModel(path, o);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every corner of every shape's bounding box lies inside the body's region box (SPEC §4: centre
// the segment midpoint, half-extents ‖p2 − p1‖/2 + a along it, b and c across), whichever way
// the across axes turn: the distance from the segment's line must stay below min(b, c).
void ExpectBoxesCoverShapes(const RobotModel& robot) {
  for (const Body& body : robot.bodies) {
    if (body.shapes.empty()) continue;
    const Eigen::Vector3d& box = body.region_box;
    ASSERT_TRUE((box.array() > 0).all()) << body.name;
    const Eigen::Vector3d mid = 0.5 * (body.segment_start + body.segment_end);
    const double half = 0.5 * (body.segment_end - body.segment_start).norm();
    const Eigen::Vector3d d =
        half > 0 ? Eigen::Vector3d((body.segment_end - body.segment_start) / (2 * half))
                 : Eigen::Vector3d::UnitX();
    for (const auto& s : body.shapes) {
      const Eigen::AlignedBox3d local = s.shape.BoundingBox();
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d x =
            s.origin * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) - mid;
        const double t = x.dot(d);
        EXPECT_LE(std::abs(t), half + box.x() - kRegionBoxClearance + 1e-12) << body.name;
        EXPECT_LE((x - t * d).norm(), std::min(box.y(), box.z()) - kRegionBoxClearance + 1e-12)
            << body.name;
      }
    }
  }
}

TEST(RobotDefaults, ShippedUrdfWithoutSidecarGetsDocumentedDefaults) {
  const RobotModel robot = LoadWithoutSidecar(kGen3);
  EXPECT_EQ(robot.num_stages(), 9);
  EXPECT_EQ(robot.tip_link, "tool_frame");  // the deepest chain
  EXPECT_EQ(robot.sources.tip.rfind("default", 0), 0u) << robot.sources.tip;
  EXPECT_EQ(robot.sources.base_limits.rfind("default", 0), 0u);
  EXPECT_EQ(robot.sources.home.rfind("default", 0), 0u);
  EXPECT_DOUBLE_EQ(robot.base_limits.vx, BaseLimits{}.vx);
  EXPECT_DOUBLE_EQ(robot.base_limits.wz, BaseLimits{}.wz);
  EXPECT_EQ(robot.base_height, 0.0);
  // Velocity limits are the URDF's.
  EXPECT_DOUBLE_EQ(robot.joints[0].velocity, 1.3963);
  EXPECT_DOUBLE_EQ(robot.joints[5].velocity, 1.2218);
  // The root link is the base, with the paper's base box; arm links get the arm box.
  EXPECT_EQ(robot.bodies[0].name, "base_link");
  EXPECT_TRUE(robot.bodies[0].region_box.isApprox(DefaultBaseRegionBox()));
  for (std::size_t b = 1; b < robot.bodies.size(); ++b) {
    EXPECT_TRUE(robot.bodies[b].region_box.isApprox(DefaultArmRegionBox())) << b;
    EXPECT_EQ(robot.bodies[b].region_box_source.rfind("default", 0), 0u);
    EXPECT_GT((robot.bodies[b].segment_end - robot.bodies[b].segment_start).norm(), 0.0) << b;
  }
  ExpectBoxesCoverShapes(robot);
  // With its sidecar, the sidecar's values are recorded as such.
  const RobotModel with = LoadRobotModel(kGen3);
  EXPECT_NE(with.sources.tip.find("gen3_mobile.sidecar.yaml"), std::string::npos);
  EXPECT_NE(with.bodies[0].region_box_source.find("links.base_link.region_box"), std::string::npos);
}

// A long base and a fat link: the paper boxes would not hold them, the defaults grow.
TEST(RobotDefaults, RegionBoxesGrowToCoverLargeShapes) {
  const char* urdf = R"(<robot name="big">
    <link name="cart"><collision><origin xyz="0 0 0.3"/>
      <geometry><box size="2.4 1.6 0.6"/></geometry></collision></link>
    <joint name="j1" type="revolute"><parent link="cart"/><child link="boom"/>
      <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="0.7" effort="1"/></joint>
    <link name="boom"><collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.25" length="1.0"/></geometry></collision></link>
  </robot>)";
  const RobotModel robot = ParseRobotModel(urdf, "big.urdf");
  EXPECT_DOUBLE_EQ(robot.joints[0].velocity, 0.7);
  // Base: 1.2 m half-length, segment ±0.4 → 0.8 beyond the ends; across √(0.8² + 0.3²).
  EXPECT_NEAR(robot.bodies[0].region_box.x(), 0.8 + kRegionBoxClearance, 1e-12);
  EXPECT_NEAR(robot.bodies[0].region_box.y(), std::hypot(0.8, 0.3) + kRegionBoxClearance, 1e-9);
  EXPECT_EQ(robot.bodies[0].region_box.y(), robot.bodies[0].region_box.z());
  EXPECT_EQ(robot.bodies[0].region_box_source, "default (shape extents + clearance)");
  // Boom: radius 0.25 across (the bounding-box corner √2 · 0.25) is beyond the paper's 0.3.
  EXPECT_GT(robot.bodies[1].region_box.y(), DefaultArmRegionBox().y());
  ExpectBoxesCoverShapes(robot);
}

// What has no default: errors name the file and the joint/field.
TEST(RobotDefaults, MissingLimitsAreErrorsNamingFileAndField) {
  const std::string head = R"(<robot name="r"><link name="b"><collision>
      <geometry><box size="0.4 0.4 0.2"/></geometry></collision></link>)";
  auto load = [&](const std::string& joint) {
    return ErrorOf(
        [&] { ParseRobotModel(head + joint + R"(<link name="a"/></robot>)", "arm.urdf"); });
  };
  std::string e = load(R"(<joint name="elbow" type="revolute"><parent link="b"/>
      <child link="a"/><axis xyz="0 0 1"/></joint>)");
  EXPECT_NE(e.find("arm.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("elbow"), std::string::npos) << e;  // urdfdom's own message
  EXPECT_NE(e.find("limit"), std::string::npos) << e;
  e = load(R"(<joint name="spin" type="continuous"><parent link="b"/><child link="a"/>
      <axis xyz="0 0 1"/></joint>)");
  EXPECT_NE(e.find("'spin'"), std::string::npos) << e;
  EXPECT_NE(e.find("velocity limit"), std::string::npos) << e;
  e = load(R"(<joint name="slow" type="revolute"><parent link="b"/><child link="a"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="0" effort="1"/></joint>)");
  EXPECT_NE(e.find("arm.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("'slow'"), std::string::npos) << e;
  EXPECT_NE(e.find("<limit velocity>"), std::string::npos) << e;
  // A sidecar home that does not fit the chain names the sidecar and the entry.
  const std::string xml = ReadText(kGen3);
  e = ErrorOf([&] { ParseRobotModel(xml, "g.urdf", "", "home: [0, 0]\n", "g.sidecar.yaml"); });
  EXPECT_NE(e.find("g.sidecar.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("home: expected 6"), std::string::npos) << e;
  e = ErrorOf(
      [&] { ParseRobotModel(xml, "g.urdf", "", "home: [0, 3, 0, 0, 0, 0]\n", "g.sidecar.yaml"); });
  EXPECT_NE(e.find("home[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("joint_2"), std::string::npos) << e;
  // Named postures: checked like home, errors name the posture.
  const RobotModel named = ParseRobotModel(
      xml, "g.urdf", "", "postures: {low: [0, 1, -1, 0, 1, 0], zero: [0, 0, 0, 0, 0, 0]}\n",
      "g.sidecar.yaml");
  ASSERT_EQ(named.postures.size(), 2u);
  EXPECT_DOUBLE_EQ(named.postures.at("low")[2], -1.0);
  e = ErrorOf(
      [&] { ParseRobotModel(xml, "g.urdf", "", "postures: {low: [0, 1]}\n", "g.sidecar.yaml"); });
  EXPECT_NE(e.find("postures.low: expected 6"), std::string::npos) << e;
  e = ErrorOf([&] {
    ParseRobotModel(xml, "g.urdf", "", "postures: {low: [0, 3, 0, 0, 0, 0]}\n", "g.sidecar.yaml");
  });
  EXPECT_NE(e.find("postures.low[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("joint_2"), std::string::npos) << e;
  e = ErrorOf([&] { ParseRobotModel(xml, "g.urdf", "", "postures: [1, 2]\n", "g.sidecar.yaml"); });
  EXPECT_NE(e.find("postures: expected a mapping"), std::string::npos) << e;
  // A base without any shape is usable but warned about.
  const RobotModel bare = ParseRobotModel(
      R"(<robot name="bare"><link name="b"/><joint name="j" type="revolute"><parent link="b"/>
      <child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
      </joint><link name="a"/></robot>)",
      "bare.urdf");
  ASSERT_FALSE(bare.warnings.empty());
  EXPECT_NE(bare.warnings.back().find("no collision shape"), std::string::npos);
}

// The sidecar-less chain solves a reach of 3 cm in one tick with the default backend.
TEST(RobotDefaults, SidecarLessChainSolvesASmallReach) {
  const RobotModel robot = LoadWithoutSidecar(kGen3);
  ChainConfiguration c = ChainConfiguration::Neutral(robot);
  c.q << 0.2, 0.6, 1.2, -0.3, 0.9, 0.1;
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  SpatialChainTask task;
  PoseTarget target;
  target.pose = tool;
  target.pose.translation() += Eigen::Vector3d(0.01, 0.02, 0.02);
  target.components = PoseComponents::kPosition;
  target.weights = Eigen::Vector3d::Constant(1e3);
  task.tool_target = target;
  const StagewiseProblem problem = BuildSpatialChainProblem(robot, c, task);
  const auto solver = MakeSolver("alddp");
  const SolveResult r =
      solver->Solve(problem, Eigen::VectorXd::Zero(robot.num_stages()), SolverOptions{});
  ASSERT_TRUE(r.solved()) << r.BriefReport();
  ForwardKinematics(robot, StepConfiguration(robot, c, r.us, task.dt), &bodies, &tool);
  EXPECT_LT((tool.translation() - target.pose.translation()).norm(), 2e-3);
  EXPECT_LT(r.max_violation, 1e-6);
}

}  // namespace
}  // namespace spatialchain
