// replay_robot.h: the links and per-tick poses of a real robot (gen3_mobile) in replay form.
#include <cmath>

#include <gtest/gtest.h>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/report/replay_robot.h"

namespace spatialchain::report {
namespace {

TEST(ReplayRobot, LinksAndPosesFollowTheBodies) {
  const RobotModel robot =
      LoadRobotModel(std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf");
  const std::vector<ReplayLink> links = ReplayLinks(robot);
  ASSERT_EQ(links.size(), robot.bodies.size());
  int shapes = 0;
  for (std::size_t b = 0; b < links.size(); ++b) {
    EXPECT_EQ(links[b].name, robot.bodies[b].name);
    ASSERT_EQ(links[b].shapes.size(), robot.bodies[b].shapes.size());
    for (std::size_t k = 0; k < links[b].shapes.size(); ++k) {
      const PlacedShape& s = robot.bodies[b].shapes[k];
      const ReplayShape& r = links[b].shapes[k];
      EXPECT_FALSE(r.kind.empty());
      EXPECT_NEAR(r.radius, s.shape.radius(), 0);
      const Eigen::Vector3d t = s.origin.translation();
      EXPECT_NEAR(r.origin.p[0], t.x(), 1e-12);
      EXPECT_NEAR(r.origin.p[2], t.z(), 1e-12);
      ++shapes;
    }
  }
  EXPECT_GT(shapes, 3);
  ChainConfiguration c;
  c.x = 1.5;
  c.y = -0.5;
  c.yaw = 0.7;
  c.q = Eigen::VectorXd::LinSpaced(robot.num_joints(), -0.4, 0.6);
  std::vector<Eigen::Isometry3d> bodies;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &bodies, &tool);
  const std::vector<ReplayPose> poses = ReplayLinkPoses(robot, c);
  ASSERT_EQ(poses.size(), bodies.size());
  for (std::size_t b = 0; b < poses.size(); ++b) {
    const ReplayPose& p = poses[b];
    const Eigen::Quaterniond q(p.q[3], p.q[0], p.q[1], p.q[2]);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((q.toRotationMatrix() - bodies[b].rotation()).norm(), 1e-12);
    EXPECT_LT((Eigen::Vector3d(p.p[0], p.p[1], p.p[2]) - bodies[b].translation()).norm(), 1e-12);
  }
  EXPECT_NEAR(poses[0].p[0], 1.5, 1e-12);
  // A frame of this robot encodes.
  ReplayData d;
  d.links = links;
  ReplayFrame f;
  f.link_poses = poses;
  d.frames = {f};
  EXPECT_EQ(DecodeReplay(EncodeReplay(d)).links.size(), links.size());
}

TEST(ReplayRobot, ShapesWithoutADrawingBecomeTheirBoundingBox) {
  const PlacedShape s{"l", "test", Shape::Superellipsoid(Eigen::Vector3d(0.1, 0.2, 0.3), 4),
                      Eigen::Translation3d(1.0, 0.0, 0.0) * Eigen::Isometry3d::Identity()};
  const ReplayShape r = ToReplayShape(s);
  EXPECT_EQ(r.kind, "bounds");
  EXPECT_NEAR(r.size[0], 0.1, 1e-9);
  EXPECT_NEAR(r.size[2], 0.3, 1e-9);
  EXPECT_NEAR(r.origin.p[0], 1.0, 1e-9);
  const PlacedShape cap{"l", "test", Shape::Capsule(0.05, 0.4), Eigen::Isometry3d::Identity()};
  const ReplayShape rc = ToReplayShape(cap);
  EXPECT_EQ(rc.kind, "capsule");
  EXPECT_NEAR(rc.length, 0.4, 1e-12);
}

}  // namespace
}  // namespace spatialchain::report
