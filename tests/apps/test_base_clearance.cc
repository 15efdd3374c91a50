// Self-collision with the base: the base plane (control/base_clearance.h) and the episode where
// a ducking arm came down on its own base.
#include <random>

#include <gtest/gtest.h>

#include "spatialchain/control/base_clearance.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

using internal::BasePlane;
using internal::ClosestBasePlane;

Eigen::Isometry3d RandomPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(5 * u(*rng), 5 * u(*rng), 0.3);
  t.linear() = Eigen::AngleAxisd(3.14159 * u(*rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

// Balls anywhere outside or touching the box: the plane holds every ball on its side now (the
// present pose is always allowed) and the whole box on the other side, `min(margin, s)` off.
TEST(BaseClearance, PlaneSeparatesTheBoxFromThePresentLink) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.4, -0.3, -0.2), Eigen::Vector3d(0.4, 0.3, 0.1));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Isometry3d pose = RandomPose(&rng);
    Eigen::Matrix3Xd local(3, 4);
    Eigen::VectorXd radii(4);
    for (int i = 0; i < 4; ++i) {
      local.col(i) = Eigen::Vector3d(0.9 * u(rng), 0.9 * u(rng), 0.1 + 0.6 * std::abs(u(rng)));
      radii[i] = 0.05 * std::abs(u(rng));
    }
    const double margin = 0.1 * std::abs(u(rng));
    const BasePlane p = ClosestBasePlane(box, pose, pose * local, radii, margin);
    const double hold = std::min(margin, p.separation);
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(p.normal.dot(pose * local.col(i)) - radii[i], p.offset - 1e-9) << trial;
    }
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner =
          pose * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      EXPECT_LE(p.normal.dot(corner), p.offset - hold + 1e-9) << trial;
    }
    EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
    EXPECT_LT(p.normal.dot(-pose.linear().col(2)), 0.5);  // never the floor face
  }
}

TEST(BaseClearance, LinkAboveTheBaseGetsTheTopFaceAtTheMargin) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.4, -0.3, -0.2), Eigen::Vector3d(0.4, 0.3, 0.1));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1.0, 2.0, 0.3);
  Eigen::Matrix3Xd pts(3, 2);
  pts << 0.0, 0.1, 0.0, 0.0, 0.6, 0.9;  // base frame: 0.5 m above the top face
  const BasePlane p = ClosestBasePlane(box, pose, pose * pts, Eigen::VectorXd::Zero(2), 0.05);
  EXPECT_NEAR(p.separation, 0.5, 1e-12);
  EXPECT_TRUE(p.normal.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(p.offset, 0.3 + 0.1 + 0.05, 1e-12);  // world z of the top face + margin
  // Closer than the margin: held where it is.
  pts.row(2) << 0.12, 0.5;
  EXPECT_NEAR(ClosestBasePlane(box, pose, pose * pts, Eigen::VectorXd::Zero(2), 0.05).offset,
              0.3 + 0.12, 1e-12);
}

// Forest 0.7, pair 0, seed 610001 (fresh family 600000): the shoulder ducks under a cube and the
// wrist came down on the base (a self-contact; the regions are the world's free space only).
TEST(BaseClearance, DuckingArmKeepsOffItsBase) {
  Scenario sc =
      LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/forest_d07.yaml", 610001u);
  SetForestEpisode(&sc, 0.0, 0);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.contact_kind << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination;
  Scenario off = sc;
  off.controller.base_clearance = -1.0;
  const EpisodeResult without = RunEpisode(off);
  EXPECT_TRUE(without.contact) << "no self-contact without the plane: the test shows nothing";
  EXPECT_EQ(without.contact_kind, "self");
}

}  // namespace
}  // namespace spatialchain
