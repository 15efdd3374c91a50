// The obstacle tracker: clusters of the cloud, matched tick to tick, with velocities from the
// clouds alone; and the crossing episode it turns from a contact into a success.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/control/obstacle_tracker.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

// Surface samples (spacing 0.05) of an axis-aligned box at `centre`, half extents `half`.
void AddBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
            std::vector<Eigen::Vector3d>* pts) {
  const double step = 0.05;
  Eigen::Vector3i n = ((2 * half) / step).array().ceil().cast<int>();
  for (int i = 0; i <= n[0]; ++i) {
    for (int j = 0; j <= n[1]; ++j) {
      for (int k = 0; k <= n[2]; ++k) {
        if (i != 0 && i != n[0] && j != 0 && j != n[1] && k != 0 && k != n[2]) continue;
        const Eigen::Vector3d t(static_cast<double>(i) / n[0], static_cast<double>(j) / n[1],
                                static_cast<double>(k) / n[2]);
        pts->push_back(centre - half + 2 * half.cwiseProduct(t));
      }
    }
  }
}

PointCloud ToCloud(const std::vector<Eigen::Vector3d>& pts) {
  PointCloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  return c;
}

const TrackedObstacle* Near(const ObstacleTracker& t, const Eigen::Vector2d& p) {
  for (const TrackedObstacle& o : t.obstacles()) {
    if ((o.centre() - p).norm() < 0.1) return &o;
  }
  return nullptr;
}

TEST(ObstacleTracker, EstimatesAWalkersVelocityAndKeepsACubeStatic) {
  ObstacleTracker tracker;
  const Eigen::Vector2d v(0.1, -0.35);
  const Eigen::Vector3d person(1.5, 1.0, 0.8), cube(-1.0, 0.5, 1.0);
  const double dt = 0.05;
  for (int tick = 0; tick <= 20; ++tick) {
    const double t = tick * dt;
    std::vector<Eigen::Vector3d> pts;
    AddBox(person + Eigen::Vector3d(v.x(), v.y(), 0.0) * t, Eigen::Vector3d(0.225, 0.225, 0.8),
           &pts);
    AddBox(cube, Eigen::Vector3d::Constant(0.1), &pts);
    tracker.Update(t, ToCloud(pts), Eigen::Vector3d::Zero(), 3.0);
  }
  ASSERT_EQ(tracker.obstacles().size(), 2u);
  const Eigen::Vector2d now = person.head<2>() + v * 20 * dt;
  const TrackedObstacle* p = Near(tracker, now);
  const TrackedObstacle* c = Near(tracker, cube.head<2>());
  ASSERT_NE(p, nullptr);
  ASSERT_NE(c, nullptr);
  EXPECT_LT((p->velocity - v).norm(), 0.01) << p->velocity.transpose();
  EXPECT_TRUE(p->moving(tracker.options()));
  EXPECT_EQ(p->age, 20);
  EXPECT_LT(c->velocity.norm(), 1e-9);
  EXPECT_FALSE(c->moving(tracker.options()));
  EXPECT_NEAR(p->z_hi - p->z_lo, 1.6, 1e-9);
}

TEST(ObstacleTracker, ObstaclesAtTheEdgeOfPerceptionAreClippedAndNotTrusted) {
  ObstacleTracker tracker;
  for (int tick = 0; tick <= 10; ++tick) {
    std::vector<Eigen::Vector3d> pts;
    AddBox(Eigen::Vector3d(2.9 - 0.02 * tick, 0.0, 0.5), Eigen::Vector3d::Constant(0.2), &pts);
    tracker.Update(0.05 * tick, ToCloud(pts), Eigen::Vector3d::Zero(), 3.0);
  }
  ASSERT_EQ(tracker.obstacles().size(), 1u);
  EXPECT_TRUE(tracker.obstacles()[0].clipped);
  EXPECT_FALSE(tracker.obstacles()[0].moving(tracker.options()));
}

TEST(ObstacleTracker, AJumpBeyondTheSpeedGateStartsANewTrack) {
  ObstacleTracker tracker;
  for (int tick = 0; tick <= 5; ++tick) {
    std::vector<Eigen::Vector3d> pts;
    AddBox(Eigen::Vector3d(tick == 5 ? 1.0 : 0.0, 1.0, 0.5), Eigen::Vector3d::Constant(0.2), &pts);
    tracker.Update(0.05 * tick, ToCloud(pts), Eigen::Vector3d::Zero(), 3.0);
  }
  ASSERT_EQ(tracker.obstacles().size(), 1u);
  EXPECT_EQ(tracker.obstacles()[0].age, 0);
  EXPECT_EQ(tracker.obstacles()[0].velocity.norm(), 0.0);
}

TEST(ObstacleTracker, BadOptionsAreClearErrors) {
  ObstacleTrackerOptions o;
  o.smoothing = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("smoothing"), std::string::npos) << why;
  EXPECT_THROW(ObstacleTracker{o}, std::invalid_argument);
}

// Crossing k = 3, seed 11 (the protocol's rep 10): two people come down on the base's left
// while a third stands off its right; knowing only the speed bound, the base is boxed in and
// a person walks into it. With the tracker the guide sees where they will be and the base
// reaches the goal without contact.
TEST(ObstacleTracker, CrossingSeed11IsAContactWithoutTrackingAndASuccessWithIt) {
  Scenario sc = LoadScenario(DataPath("scenarios/crossing.yaml"), 11u);
  ASSERT_TRUE(sc.perception.track_obstacles);
  const EpisodeResult tracked = RunEpisode(sc);
  EXPECT_TRUE(tracked.success) << tracked.termination;
  EXPECT_FALSE(tracked.contact) << tracked.contact_body << " with " << tracked.contact_obstacle;
  sc.perception.track_obstacles = false;
  const EpisodeResult bound_only = RunEpisode(sc);
  EXPECT_TRUE(bound_only.contact) << bound_only.termination;
}

}  // namespace
}  // namespace spatialchain
