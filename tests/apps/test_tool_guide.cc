// The tool guide (apps/tool_guide.h): a 3-D grid path around a board that lies across the
// straight segment, the straight segment in free space, determinism, coarsening and bad input.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/sim/paths.h"
#include "spatialchain/control/tool_guide.h"
#include "spatialchain/formulation/robot_loader.h"

namespace spatialchain {
namespace {

// A horizontal board x ∈ [0, 1], y ∈ [−0.5, 0.5] at height z, sampled every 0.05 m.
PointCloud Board(double z) {
  PointCloud c(3, 21 * 21);
  int k = 0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) c.col(k++) = Eigen::Vector3d(0.05 * i, -0.5 + 0.05 * j, z);
  }
  return c;
}

double DistanceToCloud(const PointCloud& c, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < c.cols(); ++i) d = std::min(d, (c.col(i) - p).norm());
  return d;
}

double Length(const std::vector<Eigen::Vector3d>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) s += (path[i] - path[i - 1]).norm();
  return s;
}

TEST(ToolGuide, GoesAroundABoardOnTheStraightSegment) {
  const PointCloud board = Board(0.5);
  const Eigen::Vector3d tool(0.7, 0.0, 0.7), goal(0.7, 0.0, 0.3);
  ToolGuideOptions o;
  ToolGuideWorkspace ws;
  const ToolGuideResult r = PlanToolGuide(board, tool, goal, 0.3, o, &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_FALSE(r.start_blocked);
  ASSERT_GE(ws.path.size(), 3u);
  EXPECT_EQ(ws.path.front(), tool);
  EXPECT_EQ(ws.path.back(), goal);
  // Around the nearest edge (x = 1): twice the way past it, not through the board.
  EXPECT_GT(Length(ws.path), 1.8 * r.straight);
  double closest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : ws.path) closest = std::min(closest, DistanceToCloud(board, p));
  EXPECT_GT(closest, 0.5 * o.inflation);
  // The carrot heads for that edge, `lookahead` along the plan, still above the board.
  EXPECT_GT(r.carrot.x(), tool.x() + 0.1);
  EXPECT_GT(r.carrot.z(), 0.5);
  EXPECT_LE((r.carrot - tool).norm(), 0.3 + 1e-9);
  EXPECT_GT((r.carrot - tool).norm(), 0.15);
}

TEST(ToolGuide, FreeSpaceGivesTheStraightSegment) {
  const PointCloud empty(3, 0);
  const Eigen::Vector3d tool(0.3, -0.2, 0.9), goal(1.3, 0.4, 0.5);
  ToolGuideWorkspace ws;
  const ToolGuideResult r = PlanToolGuide(empty, tool, goal, 0.4, ToolGuideOptions(), &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.cost_to_go, r.straight, 0.25 * r.straight);  // grid path of a diagonal
  const Eigen::Vector3d ideal = tool + 0.4 * (goal - tool).normalized();
  EXPECT_LT((r.carrot - ideal).norm(), 0.1) << r.carrot.transpose();
  // At the goal the carrot is the goal.
  const ToolGuideResult at = PlanToolGuide(empty, goal, goal, 0.4, ToolGuideOptions(), &ws);
  ASSERT_TRUE(at.ok);
  EXPECT_LT((at.carrot - goal).norm(), 1e-12);
}

TEST(ToolGuide, IsDeterministicAndReusesItsWorkspace) {
  const PointCloud board = Board(0.5);
  const Eigen::Vector3d tool(0.4, 0.1, 0.8), goal(0.5, -0.1, 0.2);
  ToolGuideWorkspace a, b;
  const ToolGuideResult r1 = PlanToolGuide(board, tool, goal, 0.3, ToolGuideOptions(), &a);
  const ToolGuideResult r2 = PlanToolGuide(board, tool, goal, 0.3, ToolGuideOptions(), &a);
  const ToolGuideResult r3 = PlanToolGuide(board, tool, goal, 0.3, ToolGuideOptions(), &b);
  EXPECT_EQ(r1.carrot, r2.carrot);
  EXPECT_EQ(r1.carrot, r3.carrot);
  EXPECT_EQ(r1.cost_to_go, r3.cost_to_go);
}

TEST(ToolGuide, LargeBoxesAreCoarsenedToTheCellBudget) {
  const PointCloud empty(3, 0);
  ToolGuideOptions o;
  o.margin = 3.0;
  o.max_cells = 20000;
  ToolGuideWorkspace ws;
  const ToolGuideResult r =
      PlanToolGuide(empty, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(4, 0, 1), 0.4, o, &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_LE(r.cells, o.max_cells + o.max_cells / 5);  // rounding of the box to whole cells
  EXPECT_GT(r.carrot.x(), 0.2);
}

TEST(ToolGuide, BadInputIsRejectedOrRefused) {
  ToolGuideOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.resolution = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("resolution"), std::string::npos) << why;
  o = ToolGuideOptions();
  o.inflation = std::nan("");
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("inflation"), std::string::npos) << why;
  o = ToolGuideOptions();
  o.max_cells = 10;
  EXPECT_FALSE(o.IsValid(&why));
  // A non-finite tool position: no plan, the carrot stays the goal.
  ToolGuideWorkspace ws;
  const Eigen::Vector3d goal(1, 0, 0.5);
  const ToolGuideResult r = PlanToolGuide(PointCloud(3, 0), Eigen::Vector3d(NAN, 0, 0), goal, 0.3,
                                          ToolGuideOptions(), &ws);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.carrot, goal);
}

TEST(ToolGuide, NonFinitePointsAreSkipped) {
  PointCloud board = Board(0.5);
  board(0, 3) = NAN;
  board(2, 7) = std::numeric_limits<double>::infinity();
  ToolGuideWorkspace ws;
  const ToolGuideResult r = PlanToolGuide(board, Eigen::Vector3d(0.7, 0.0, 0.7),
                                          Eigen::Vector3d(0.7, 0.0, 0.3), 0.3, ToolGuideOptions(),
                                          &ws);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.carrot.allFinite());
  EXPECT_GT(r.carrot.z(), 0.5);
}

TEST(ToolGuide, TheControllerRefusesBadGuideSettings) {
  const RobotModel robot = LoadRobotModel(DefaultRobotPath());
  ControllerSettings c;
  c.tool_guide_resolution = 1e-5;
  try {
    SpatialChainController controller(robot, c, PerceptionSettings());
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tool guide: resolution"), std::string::npos) << e.what();
  }
  c = ControllerSettings();
  c.tool_guide_inflation = 1e6;
  EXPECT_THROW(SpatialChainController(robot, c, PerceptionSettings()), std::invalid_argument);
  c.tool_guide = false;  // off: not checked
  EXPECT_NO_THROW(SpatialChainController(robot, c, PerceptionSettings()));
}

}  // namespace
}  // namespace spatialchain
