// Moving obstacles and getting unstuck: the crossing generator, the stuck monitor, one
// crossing episode.
#include <cmath>

#include <gtest/gtest.h>

#include "spatialchain/control/stuck_monitor.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

TEST(Crossing, PeopleCrossTheWayAtBoundedSpeedsDeterministically) {
  CrossingGenerator g;
  g.people = 5;
  g.seed = 3;
  const auto a = GenerateCrossing(g, Eigen::Vector2d::Zero());
  const auto b = GenerateCrossing(g, Eigen::Vector2d::Zero());
  ASSERT_EQ(a.size(), static_cast<std::size_t>(g.people + g.cubes));
  int people = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].center, b[i].center);
    if (a[i].label.rfind("person_", 0) != 0) {
      EXPECT_EQ(a[i].velocity.norm(), 0.0);
      EXPECT_GE(a[i].center.z(), g.arm_z.x());
      EXPECT_LE(a[i].center.z(), g.arm_z.y());
      continue;
    }
    ++people;
    const double speed = a[i].velocity.norm();
    EXPECT_GE(speed, g.min_speed);
    EXPECT_LE(speed, g.max_speed);
    EXPECT_LT(a[i].center.y() * a[i].velocity.y(), 0.0);  // walking towards the way
    EXPECT_GE(std::abs(a[i].center.y()), 1.5);
    EXPECT_NEAR(a[i].half_extents.z(), 0.8, 1e-12);
  }
  EXPECT_EQ(people, g.people);
  g.seed = 4;
  EXPECT_NE(GenerateCrossing(g, Eigen::Vector2d::Zero())[0].center, a[0].center);
}

TEST(Crossing, BadGeneratorIsAClearError) {
  const std::string base = "task: {kind: base_goal, goal: [12, 0]}\n";
  try {
    ParseScenario(base + "world: {crossing: {people: 3, max_speed: -1}}\n", "c.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("world.crossing.max_speed"), std::string::npos) << e.what();
  }
}

TEST(Crossing, ShippedScenarioReachesTheGoalWithoutContact) {
  const Scenario sc = LoadScenario(DataPath("scenarios/crossing.yaml"));
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_FALSE(r.contact);
}

// The staged pocket (data/scenarios/pocket.yaml): the stuck detector fires, and the run then
// reaches the goal around the U without contact; with detection off the base oscillates at
// the mouth of the U until the time limit.
TEST(StuckAndRecovery, StagedPocketIsDetectedAndLeft) {
  const Scenario sc = LoadScenario(DataPath("scenarios/pocket.yaml"));
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_GE(r.stuck_events, 1);
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_FALSE(r.contact) << r.contact_body << " with " << r.contact_obstacle;
  Scenario blind = sc;
  blind.controller.stuck_time = 1e3;
  const EpisodeResult b = RunEpisode(blind);
  EXPECT_EQ(b.stuck_events, 0);
  EXPECT_FALSE(b.success) << "the pocket is no trap without the detector: the test shows nothing";
  EXPECT_FALSE(b.contact);
}

TEST(StuckMonitor, FiresOnceWhenMovingCommandsMakeNoProgress) {
  StuckMonitor m(StuckMonitorOptions{2.0, 0.1, 0.3, 0.05});
  int events = 0;
  double fired_at = -1;
  for (int k = 0; k <= 100; ++k) {  // 5 s standing still with moving commands
    const double t = 0.05 * k;
    if (m.Update(t, 1.0 + 1e-4 * k, Eigen::Vector2d(1.0, 0.0), true)) {
      ++events;
      if (fired_at < 0) fired_at = t;
    }
  }
  EXPECT_EQ(events, 2);  // after 2 s, then after 2 more s (the window restarts)
  EXPECT_NEAR(fired_at, 2.0, 0.051);
}

TEST(StuckMonitor, NeitherProgressNorADetourNorAStopIsStuck) {
  StuckMonitor progress(StuckMonitorOptions{2.0, 0.1, 0.3, 0.05});
  StuckMonitor detour(StuckMonitorOptions{2.0, 0.1, 0.3, 0.05});
  StuckMonitor stopped(StuckMonitorOptions{2.0, 0.1, 0.3, 0.05});
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.05 * k;
    EXPECT_FALSE(progress.Update(t, 0.02 * k, Eigen::Vector2d(0.02 * k, 0.0), true));
    EXPECT_FALSE(detour.Update(t, 1.0, Eigen::Vector2d(0.0, 0.02 * k), true));
    EXPECT_FALSE(stopped.Update(t, 1.0, Eigen::Vector2d(1.0, 0.0), false));
  }
}

TEST(StuckMonitor, BacksOffAlongTheOwnPath) {
  StuckMonitor m(StuckMonitorOptions{2.0, 0.1, 0.3, 0.05});
  for (int k = 0; k <= 40; ++k) m.Update(0.05 * k, 0.0, Eigen::Vector2d(0.05 * k, 0.0), true);
  const Eigen::Vector2d back = m.BackAlongPath(1.0);
  EXPECT_NEAR(back.x(), 1.0, 0.051);
  EXPECT_NEAR(back.y(), 0.0, 1e-12);
  EXPECT_NEAR(m.BackAlongPath(100.0).x(), 0.0, 1e-12);
}

}  // namespace
}  // namespace spatialchain
