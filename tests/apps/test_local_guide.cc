// The base carrot's local guide (apps/local_guide.h): a 2-D grid path around a wall that lies
// across the straight segment, the straight segment in free space, the hysteresis that keeps
// the previous plan, height classes of the inflation, and bad options.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "spatialchain/control/local_guide.h"

namespace spatialchain {
namespace {

// A wall x = 2, y ∈ [y0, y1], sampled every 0.05 m at height z. Goals stay inside the grid
// (base ± radius, 3 m): one outside is clipped into it.
PointCloud Wall(double y0, double y1, double z) {
  const int n = static_cast<int>(std::lround((y1 - y0) / 0.05)) + 1;
  PointCloud c(3, n);
  for (int i = 0; i < n; ++i) c.col(i) = Eigen::Vector3d(2.0, y0 + 0.05 * i, z);
  return c;
}

TEST(LocalGuide, GoesAroundAWallOnTheStraightSegment) {
  const PointCloud wall = Wall(-0.6, 1.5, 0.2);  // open on the −y side beyond −0.6
  const Eigen::Vector2d base(0, 0), goal(2.9, 0);
  LocalGuideOptions o;
  LocalGuideWorkspace ws;
  const LocalGuideResult r = PlanLocalGuide(wall, base, goal, 1.0, o, &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.start_blocked);
  // Around the wall's free end (y < −0.6 − the base inflation), not through it.
  EXPECT_GT(r.cost_to_go, 3.3);
  double lowest = 0.0;
  for (const Eigen::Vector2d& p : ws.path) lowest = std::min(lowest, p.y());
  EXPECT_LT(lowest, -0.6 - o.low_half_width + 0.15);
  for (const Eigen::Vector2d& p : ws.path) {
    if (p.y() > -0.6) {
      EXPECT_GT(std::abs(p.x() - 2.0), 0.5 * o.low_half_width) << p.transpose();
    }
  }
  EXPECT_LT(r.carrot.y(), -0.1);  // the carrot already heads for the free end
  EXPECT_NEAR((r.carrot - base).norm(), 1.0, 0.1);
}

TEST(LocalGuide, FreeSpaceGivesTheStraightSegment) {
  LocalGuideWorkspace ws;
  const LocalGuideResult r = PlanLocalGuide(PointCloud(3, 0), Eigen::Vector2d(0, 0),
                                            Eigen::Vector2d(2.5, 0), 1.0, LocalGuideOptions(), &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.cost_to_go, 2.5, 1e-9);
  EXPECT_NEAR(r.carrot.x(), 1.0, 1e-9);
  EXPECT_NEAR(r.carrot.y(), 0.0, 1e-9);
}

TEST(LocalGuide, PointsAboveTheArmDoNotBlockAndHighPointsBlockLess) {
  LocalGuideOptions o;
  LocalGuideWorkspace ws;
  const Eigen::Vector2d base(0, 0), goal(2.9, 0);
  // Above high_top: ignored, the way is straight.
  const LocalGuideResult above =
      PlanLocalGuide(Wall(-1.5, 1.5, o.high_top + 0.1), base, goal, 1.0, o, &ws);
  ASSERT_TRUE(above.ok);
  EXPECT_NEAR(above.cost_to_go, 2.9, 1e-9);
  // A short wall at arm height (inflated by the arm half-width) costs a smaller detour than
  // the same wall at base height (inflated by the footprint).
  LocalGuideWorkspace a, b;
  const LocalGuideResult high =
      PlanLocalGuide(Wall(-0.3, 0.3, 0.5 * (o.low_top + o.high_top)), base, goal, 1.0, o, &a);
  const LocalGuideResult low = PlanLocalGuide(Wall(-0.3, 0.3, 0.1), base, goal, 1.0, o, &b);
  ASSERT_TRUE(high.ok && low.ok);
  EXPECT_GT(high.cost_to_go, 2.95);
  EXPECT_LT(high.cost_to_go, low.cost_to_go);
}

TEST(LocalGuide, KeepsThePreviousPlanWhileItIsNearlyAsGood) {
  // A wall straight across, open at both ends alike: two routes of equal length.
  const PointCloud wall = Wall(-0.8, 0.8, 0.2);
  LocalGuideOptions o;
  LocalGuideWorkspace ws;
  const LocalGuideResult first =
      PlanLocalGuide(wall, Eigen::Vector2d(0, 0), Eigen::Vector2d(2.9, 0), 1.0, o, &ws);
  ASSERT_TRUE(first.ok);
  EXPECT_FALSE(first.kept_previous);
  const double side = first.carrot.y() > 0 ? 1.0 : -1.0;
  // The base moved slightly towards the other side: the old route is still followed.
  const LocalGuideResult second =
      PlanLocalGuide(wall, Eigen::Vector2d(0.1, -side * 0.1), Eigen::Vector2d(2.9, 0), 1.0, o, &ws);
  ASSERT_TRUE(second.ok);
  EXPECT_TRUE(second.kept_previous);
  EXPECT_GT(side * second.carrot.y(), 0.0);
  // Without hysteresis the new optimum wins.
  o.switch_factor = 1.0;
  o.switch_slack = 0.0;
  LocalGuideWorkspace fresh;
  PlanLocalGuide(wall, Eigen::Vector2d(0, 0), Eigen::Vector2d(2.9, 0), 1.0, o, &fresh);
  const LocalGuideResult strict = PlanLocalGuide(wall, Eigen::Vector2d(0.1, -side * 0.4),
                                                 Eigen::Vector2d(2.9, 0), 1.0, o, &fresh);
  ASSERT_TRUE(strict.ok);
  EXPECT_LT(side * strict.carrot.y(), 0.0);
}

TEST(LocalGuide, AfterASwitchTheNextOneNeedsTheDwellMargin) {
  const PointCloud wall = Wall(-0.8, 0.8, 0.2);
  LocalGuideOptions o;  // default hysteresis
  o.dwell_calls = 10;
  o.dwell_factor = 3.0;
  o.dwell_slack = 5.0;
  LocalGuideWorkspace ws;
  const Eigen::Vector2d goal(2.9, 0);
  const LocalGuideResult first = PlanLocalGuide(wall, Eigen::Vector2d(0, 0), goal, 1.0, o, &ws);
  ASSERT_TRUE(first.ok);
  const double side = first.carrot.y() > 0 ? 1.0 : -1.0;
  // Pushed well to the other side: the hysteresis lets the route switch.
  const LocalGuideResult second =
      PlanLocalGuide(wall, Eigen::Vector2d(0.1, -side * 0.7), goal, 1.0, o, &ws);
  ASSERT_TRUE(second.switched);
  EXPECT_LT(side * second.carrot.y(), 0.0);
  // Back to the first side within the dwell: the second route is kept.
  const LocalGuideResult third =
      PlanLocalGuide(wall, Eigen::Vector2d(0.1, side * 0.7), goal, 1.0, o, &ws);
  EXPECT_FALSE(third.switched);
  EXPECT_TRUE(third.kept_previous);
  EXPECT_LT(side * third.carrot.y(), 0.0);
  // Once the dwell is over the plain hysteresis holds again.
  for (int i = 0; i < o.dwell_calls; ++i) {
    PlanLocalGuide(wall, Eigen::Vector2d(0.1, -side * 0.7), goal, 1.0, o, &ws);
  }
  const LocalGuideResult later =
      PlanLocalGuide(wall, Eigen::Vector2d(0.1, side * 0.7), goal, 1.0, o, &ws);
  EXPECT_TRUE(later.switched);
  EXPECT_GT(side * later.carrot.y(), 0.0);
}

TEST(LocalGuide, BadOptionsNameTheField) {
  LocalGuideOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.resolution = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("resolution"), std::string::npos) << why;
  o = LocalGuideOptions();
  o.radius = 1000.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("radius"), std::string::npos) << why;
  o = LocalGuideOptions();
  o.blocked_cost = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("blocked_cost"), std::string::npos) << why;
  o = LocalGuideOptions();
  o.dwell_factor = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("dwell_factor"), std::string::npos) << why;
}

}  // namespace
}  // namespace spatialchain
