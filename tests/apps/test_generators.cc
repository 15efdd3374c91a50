// The scenario generators: forest counts, bounds, keep-out, columns, determinism; the
// multifaceted layout (boards, bar, targets) and that its stages are reachable by the default
// robot without touching anything.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";
const std::string kRobot = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

bool SameBoxes(const std::vector<WorldBox>& a, const std::vector<WorldBox>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].center != b[i].center || a[i].half_extents != b[i].half_extents ||
        a[i].label != b[i].label) {
      return false;
    }
  }
  return true;
}

// Signed distance from a world point to a (yawed) box: negative inside.
double BoxDistance(const WorldBox& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local =
      Eigen::AngleAxisd(-b.yaw, Eigen::Vector3d::UnitZ()) * (p - b.center);
  const Eigen::Vector3d d = local.cwiseAbs() - b.half_extents;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

bool InsideAnyBox(const std::vector<WorldBox>& boxes, const Eigen::Vector3d& p) {
  for (const WorldBox& b : boxes) {
    if (BoxDistance(b, p) <= 0.0) return true;
  }
  return false;
}

std::vector<const WorldBox*> WithLabel(const std::vector<WorldBox>& boxes, const std::string& l) {
  std::vector<const WorldBox*> out;
  for (const WorldBox& b : boxes) {
    if (b.label == l) out.push_back(&b);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Forest

TEST(Forest, CountsBoundsAndSize) {
  for (const double density : {0.4, 0.7}) {
    ForestGenerator g;
    g.density = density;
    g.seed = 3;
    const auto boxes = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
    ASSERT_EQ(boxes.size(), static_cast<std::size_t>(std::lround(density * 200.0)));
    for (const WorldBox& b : boxes) {
      EXPECT_GE(b.center.x(), 0.0);
      EXPECT_LE(b.center.x(), 20.0);
      EXPECT_GE(b.center.y(), 0.0);
      EXPECT_LE(b.center.y(), 10.0);
      EXPECT_GE(b.center.z(), 0.1);
      EXPECT_LE(b.center.z(), 2.9);
      EXPECT_TRUE(b.half_extents.isApprox(Eigen::Vector3d::Constant(0.1)));
      EXPECT_EQ(b.velocity, Eigen::Vector3d::Zero());
      EXPECT_EQ(b.yaw, 0.0);
      EXPECT_EQ(b.label, "cube");
    }
  }
}

TEST(Forest, CentresSpreadUniformly) {
  // Many cubes, no keep-out: each coordinate's mean and quartile counts match a uniform law
  // (4σ bands), which a broken mapping of the random bits would miss.
  ForestGenerator g;
  g.density = 20.0;  // 4000 cubes
  g.keep_out = 0.0;
  g.seed = 11;
  const auto boxes = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  ASSERT_EQ(boxes.size(), 4000u);
  const double n = static_cast<double>(boxes.size());
  const Eigen::Vector3d lo(0.0, 0.0, 0.1), hi(20.0, 10.0, 2.9);
  for (int axis = 0; axis < 3; ++axis) {
    double mean = 0.0;
    int below_quarter = 0;
    for (const WorldBox& b : boxes) {
      const double s = (b.center[axis] - lo[axis]) / (hi[axis] - lo[axis]);
      mean += s / n;
      if (s < 0.25) ++below_quarter;
    }
    EXPECT_NEAR(mean, 0.5, 4.0 * std::sqrt(1.0 / 12.0 / n)) << "axis " << axis;
    EXPECT_NEAR(below_quarter / n, 0.25, 4.0 * std::sqrt(0.25 * 0.75 / n)) << "axis " << axis;
  }
}

TEST(Forest, KeepOutAroundStartAndGoalOfEveryPair) {
  for (const auto& [start, goal] : ForestStartGoalPairs()) {
    for (const unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
      for (const bool columns : {false, true}) {
        ForestGenerator g;
        g.density = 0.7;
        g.seed = seed;
        g.columns = columns;
        const auto boxes = GenerateForest(g, start, goal);
        ASSERT_FALSE(boxes.empty());
        for (const WorldBox& b : boxes) {
          EXPECT_GE((b.center.head<2>() - start).norm(), 1.0);
          EXPECT_GE((b.center.head<2>() - goal).norm(), 1.0);
        }
      }
    }
  }
  // A larger keep-out is honoured too.
  ForestGenerator g;
  g.keep_out = 2.5;
  for (const WorldBox& b : GenerateForest(g, {0.5, 5.0}, {19.5, 5.0})) {
    EXPECT_GE((b.center.head<2>() - Eigen::Vector2d(0.5, 5.0)).norm(), 2.5);
    EXPECT_GE((b.center.head<2>() - Eigen::Vector2d(19.5, 5.0)).norm(), 2.5);
  }
}

TEST(Forest, DeterministicPerSeed) {
  ForestGenerator g;
  g.seed = 42;
  const auto a = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  const auto b = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  EXPECT_TRUE(SameBoxes(a, b));
  g.seed = 43;
  const auto c = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  ASSERT_EQ(a.size(), c.size());
  EXPECT_FALSE(SameBoxes(a, c));
  // Not a shifted copy either: most centres differ.
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += (a[i].center - c[i].center).norm() < 1e-9;
  EXPECT_LT(same, 3);
}

TEST(Forest, ColumnsStackFromTheFloor) {
  ForestGenerator g;
  g.columns = true;
  g.density = 0.1;  // 20 columns
  g.seed = 5;
  const auto boxes = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  ASSERT_EQ(boxes.size(), 20u * 15u);
  std::map<std::pair<double, double>, std::vector<double>> stacks;
  for (const WorldBox& b : boxes) stacks[{b.center.x(), b.center.y()}].push_back(b.center.z());
  ASSERT_EQ(stacks.size(), 20u);
  for (auto& [xy, zs] : stacks) {
    std::sort(zs.begin(), zs.end());
    ASSERT_EQ(zs.size(), 15u);
    for (std::size_t k = 0; k < zs.size(); ++k) EXPECT_NEAR(zs[k], 0.1 + 0.2 * k, 1e-9);
    EXPECT_NEAR(zs.back() + 0.1, 3.0, 1e-9);  // top face at the forest height
  }
  // The stack height follows `height` (cubes must fit entirely).
  g.height = 1.05;
  const auto low = GenerateForest(g, {0.5, 5.0}, {19.5, 5.0});
  EXPECT_EQ(low.size(), 20u * 5u);
}

TEST(Forest, InvalidOptionsAreRefused) {
  ForestGenerator g;
  std::string why;
  EXPECT_TRUE(g.IsValid(&why)) << why;
  g.density = -0.1;
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("density"), std::string::npos) << why;
  EXPECT_THROW(GenerateForest(g, {0, 0}, {1, 1}), std::invalid_argument);
  g = ForestGenerator();
  g.z_range = Eigen::Vector2d(2.0, 1.0);
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("z_range"), std::string::npos) << why;
  g = ForestGenerator();
  g.size = Eigen::Vector2d(2.0, 2.0);
  g.keep_out = 5.0;  // the discs cover the whole map
  try {
    GenerateForest(g, {1.0, 1.0}, {1.5, 1.0});
    ADD_FAILURE() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("keep_out"), std::string::npos) << e.what();
  }
}

TEST(Forest, StartGoalPairsLieOnTheMapEdges) {
  const auto pairs = ForestStartGoalPairs();
  ASSERT_EQ(pairs.size(), 3u);
  std::set<std::pair<double, double>> starts;
  for (const auto& [s, g] : pairs) {
    EXPECT_DOUBLE_EQ(s.x(), 0.5);
    EXPECT_DOUBLE_EQ(g.x(), 19.5);
    EXPECT_GT(s.y(), 0.0);
    EXPECT_LT(s.y(), 10.0);
    EXPECT_GT(g.y(), 0.0);
    EXPECT_LT(g.y(), 10.0);
    EXPECT_GE((g - s).norm(), 19.0);
    starts.insert({s.x(), s.y()});
  }
  EXPECT_EQ(starts.size(), 3u);
  EXPECT_TRUE(pairs[0].first.isApprox(Eigen::Vector2d(0.5, 5.0)));
  EXPECT_TRUE(pairs[0].second.isApprox(Eigen::Vector2d(19.5, 5.0)));
}

// ---------------------------------------------------------------------------------------------
// Multifaceted

struct Layout {
  std::vector<WorldBox> boxes;
  Task task;
};

Layout Generate(const MultifacetedGenerator& g) {
  Layout l;
  l.boxes = GenerateMultifaceted(g, &l.task);
  return l;
}

// Open face x and centre y of the bookcase, from its back wall.
std::pair<double, double> BookcaseFrame(const Layout& l) {
  const auto back = WithLabel(l.boxes, "back_wall");
  EXPECT_EQ(back.size(), 1u);
  return {back[0]->center.x() + back[0]->half_extents.x() - 0.4, back[0]->center.y()};
}

TEST(Multifaceted, BookcaseBoardsWallsAndBar) {
  MultifacetedGenerator g;
  g.jitter = 0.0;
  const Layout l = Generate(g);
  ASSERT_EQ(l.boxes.size(), 8u);  // bar, 4 boards, 2 side walls, back wall

  const auto bars = WithLabel(l.boxes, "bar");
  ASSERT_EQ(bars.size(), 1u);
  const WorldBox& bar = *bars[0];
  EXPECT_NEAR(bar.center.z() - bar.half_extents.z(), 0.75, 1e-12);  // underside
  EXPECT_NEAR(2 * bar.half_extents.y(), 3.0, 1e-12);                // long axis along y
  EXPECT_NEAR(2 * bar.half_extents.x(), 0.1, 1e-12);
  EXPECT_NEAR(2 * bar.half_extents.z(), 0.1, 1e-12);
  EXPECT_NEAR(bar.center.x(), 2.5, 1e-12);
  EXPECT_NEAR(bar.center.y(), 0.0, 1e-12);

  auto boards = WithLabel(l.boxes, "board");
  ASSERT_EQ(boards.size(), 4u);
  std::sort(boards.begin(), boards.end(),
            [](const WorldBox* a, const WorldBox* b) { return a->center.z() < b->center.z(); });
  const double z[4] = {0.03, 0.43, 0.80, 1.19}, thick[4] = {0.06, 0.02, 0.02, 0.02};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(boards[i]->center.z(), z[i], 1e-12) << i;
    EXPECT_NEAR(2 * boards[i]->half_extents.z(), thick[i], 1e-12) << i;
    EXPECT_NEAR(boards[i]->center.x() - boards[i]->half_extents.x(), 5.2, 1e-12) << i;  // flush
    EXPECT_NEAR(2 * boards[i]->half_extents.y(), 0.86, 1e-12) << i;  // between the side walls
  }
  EXPECT_NEAR(boards[0]->center.z() - boards[0]->half_extents.z(), 0.0, 1e-12);  // on the floor

  const auto sides = WithLabel(l.boxes, "side_wall");
  ASSERT_EQ(sides.size(), 2u);
  for (const WorldBox* s : sides) {
    EXPECT_NEAR(2 * s->half_extents.y(), 0.02, 1e-12);
    EXPECT_NEAR(2 * s->half_extents.z(), 1.2, 1e-12);
    EXPECT_NEAR(2 * s->half_extents.x(), 0.38, 1e-12);                        // up to the back wall
    EXPECT_NEAR(std::abs(s->center.y()) + s->half_extents.y(), 0.45, 1e-12);  // 0.9 m wide
  }
  const auto [x0, yc] = BookcaseFrame(l);
  EXPECT_NEAR(x0, 5.2, 1e-12);
  EXPECT_NEAR(yc, 0.0, 1e-12);
  const WorldBox& back = *WithLabel(l.boxes, "back_wall")[0];
  EXPECT_NEAR(2 * back.half_extents.y(), 0.9, 1e-12);
  EXPECT_NEAR(2 * back.half_extents.x(), 0.02, 1e-12);
  EXPECT_NEAR(back.center.x() + back.half_extents.x(), 5.6, 1e-12);  // 0.4 m deep
  EXPECT_NEAR(2 * back.half_extents.z(), 1.2, 1e-12);
  // No two solids overlap (touching faces are fine).
  for (std::size_t i = 0; i < l.boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < l.boxes.size(); ++j) {
      const Eigen::Vector3d gap = (l.boxes[i].center - l.boxes[j].center).cwiseAbs() -
                                  l.boxes[i].half_extents - l.boxes[j].half_extents;
      EXPECT_GT(gap.maxCoeff(), -1e-9) << l.boxes[i].label << " vs " << l.boxes[j].label;
    }
  }
}

TEST(Multifaceted, TargetsSitInsideTheRightLayer) {
  for (const unsigned seed : {1u, 2u, 3u, 4u}) {
    MultifacetedGenerator g;
    g.seed = seed;
    const Layout l = Generate(g);
    const auto [x0, yc] = BookcaseFrame(l);
    const WorldBox& bar = *WithLabel(l.boxes, "bar")[0];
    ASSERT_EQ(l.task.kind, Task::Kind::kToolTargets);
    ASSERT_EQ(l.task.targets.size(), 3u);
    EXPECT_EQ(l.task.targets[0].name, "under_bar");
    EXPECT_EQ(l.task.targets[1].name, "top_layer");
    EXPECT_EQ(l.task.targets[2].name, "middle_layer");
    for (const TaskTarget& t : l.task.targets) {
      EXPECT_DOUBLE_EQ(t.position_tolerance, 0.05);
      EXPECT_DOUBLE_EQ(t.orientation_tolerance, 0.1);
      const Eigen::Vector3d p = t.tool_pose.translation();
      EXPECT_FALSE(InsideAnyBox(l.boxes, p)) << t.name;
      // Gripper pointing +x (tool z axis), a proper rotation.
      EXPECT_TRUE(t.tool_pose.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12)) << t.name;
      EXPECT_NEAR(t.tool_pose.linear().determinant(), 1.0, 1e-12);
    }
    const Eigen::Vector3d top = l.task.targets[1].tool_pose.translation();
    const Eigen::Vector3d mid = l.task.targets[2].tool_pose.translation();
    // Between the board surfaces 0.81..1.18 and 0.44..0.79, with the gripper (±0.05) clear.
    EXPECT_GT(top.z() - 0.05, 0.81);
    EXPECT_LT(top.z() + 0.05, 1.18);
    EXPECT_GT(mid.z() - 0.05, 0.44);
    EXPECT_LT(mid.z() + 0.05, 0.79);
    for (const Eigen::Vector3d& p : {top, mid}) {
      EXPECT_NEAR(p.x() - x0, 0.15, 1e-12);  // depth behind the open face
      EXPECT_NEAR(p.y(), yc, 1e-12);
    }
    // under_bar: past the bar, low, below its underside.
    const Eigen::Vector3d ub = l.task.targets[0].tool_pose.translation();
    EXPECT_GT(ub.x(), bar.center.x() + 1.0);
    EXPECT_LT(ub.x(), x0 - 0.5);
    EXPECT_LT(ub.z(), 0.4);
  }
}

TEST(Multifaceted, ReferenceIsRoughAndPassesTheStages) {
  MultifacetedGenerator g;
  Layout l;
  l.task.start_base = Eigen::Vector3d(0.0, 0.0, 0.0);
  l.boxes = GenerateMultifaceted(g, &l.task);
  ASSERT_EQ(l.task.reference.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(l.task.reference[i + 1].isApprox(l.task.targets[i].tool_pose.translation()));
  }
  // Starts at the folded tool over the start base.
  EXPECT_NEAR(l.task.reference[0].x(), 0.8583, 1e-3);
  EXPECT_NEAR(l.task.reference[0].z(), 0.2618, 1e-3);
  // Unsafe on purpose: the segment top → middle layer cuts through a board.
  bool cuts = false;
  for (int k = 0; k <= 100; ++k) {
    const Eigen::Vector3d p =
        l.task.reference[2] + (k / 100.0) * (l.task.reference[3] - l.task.reference[2]);
    for (const WorldBox* b : WithLabel(l.boxes, "board")) cuts = cuts || BoxDistance(*b, p) < 0.0;
  }
  EXPECT_TRUE(cuts);
  // A start base moved sideways and turned moves the first point with it.
  Task moved;
  moved.start_base = Eigen::Vector3d(-1.0, 0.5, M_PI / 2);
  GenerateMultifaceted(g, &moved);
  EXPECT_NEAR(moved.reference[0].x(), -1.0 - 0.00135, 1e-6);
  EXPECT_NEAR(moved.reference[0].y(), 0.5 + 0.8583257, 1e-6);
}

TEST(Multifaceted, JitterIsBoundedAndDeterministic) {
  MultifacetedGenerator g;
  g.jitter = 0.05;
  std::set<double> bar_xs;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    g.seed = seed;
    const Layout a = Generate(g), b = Generate(g);
    EXPECT_TRUE(SameBoxes(a.boxes, b.boxes));
    const WorldBox& bar = *WithLabel(a.boxes, "bar")[0];
    EXPECT_LE(std::abs(bar.center.x() - 2.5), 0.05);
    EXPECT_LE(std::abs(bar.center.y()), 0.05);
    EXPECT_NEAR(bar.center.z() - bar.half_extents.z(), 0.75, 1e-12);  // height is not jittered
    const auto [x0, yc] = BookcaseFrame(a);
    EXPECT_LE(std::abs(x0 - 5.2), 0.05);
    EXPECT_LE(std::abs(yc), 0.05);
    bar_xs.insert(bar.center.x());
  }
  EXPECT_EQ(bar_xs.size(), 20u);  // every seed places it differently
  g.seed = 1;
  const Layout s1 = Generate(g);
  g.seed = 2;
  EXPECT_FALSE(SameBoxes(s1.boxes, Generate(g).boxes));
}

TEST(Multifaceted, InvalidOptionsAreRefused) {
  MultifacetedGenerator g;
  std::string why;
  EXPECT_TRUE(g.IsValid(&why)) << why;
  g.jitter = -1.0;
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("jitter"), std::string::npos);
  g = MultifacetedGenerator();
  g.bookcase_x = 3.0;  // no room for the under_bar stage
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("bookcase_x"), std::string::npos);
  Task task;
  EXPECT_THROW(GenerateMultifaceted(g, &task), std::invalid_argument);
  EXPECT_THROW(GenerateMultifaceted(MultifacetedGenerator(), nullptr), std::invalid_argument);
}

// --- Reachability with the default robot. ---

// Points filling each link shape (2 cm grid, body frame), for a clearance estimate.
std::vector<std::vector<Eigen::Vector3d>> FillBodies(const RobotModel& robot) {
  std::vector<std::vector<Eigen::Vector3d>> pts(robot.bodies.size());
  const double h = 0.02;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    for (const PlacedShape& s : robot.bodies[b].shapes) {
      const Eigen::AlignedBox3d bb = s.shape.BoundingBox();
      for (double x = bb.min().x(); x <= bb.max().x() + 1e-9; x += h) {
        for (double y = bb.min().y(); y <= bb.max().y() + 1e-9; y += h) {
          for (double z = bb.min().z(); z <= bb.max().z() + 1e-9; z += h) {
            if (s.shape.Contains({x, y, z})) pts[b].push_back(s.origin * Eigen::Vector3d(x, y, z));
          }
        }
      }
    }
  }
  return pts;
}

struct Clearance {
  double boxes = 1e9;  // robot to every box
  double floor = 1e9;  // arm links (not the base) to the floor
  double top = -1e9;   // highest robot point
};

Clearance Measure(const RobotModel& robot, const std::vector<std::vector<Eigen::Vector3d>>& pts,
                  const ChainConfiguration& c, const std::vector<WorldBox>& boxes) {
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &poses, &tool);
  Clearance out;
  for (std::size_t b = 0; b < poses.size(); ++b) {
    for (const Eigen::Vector3d& p : pts[b]) {
      const Eigen::Vector3d w = poses[b] * p;
      for (const WorldBox& box : boxes) out.boxes = std::min(out.boxes, BoxDistance(box, w));
      if (b > 0) out.floor = std::min(out.floor, w.z());
      out.top = std::max(out.top, w.z());
    }
  }
  return out;
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

ChainConfiguration Config(double x, double y, double yaw, std::vector<double> q) {
  ChainConfiguration c;
  c.x = x;
  c.y = y;
  c.yaw = yaw;
  c.q = Eigen::Map<Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  return c;
}

// The scenario's start posture passes `margin` under the bar, the generator's folded tool offset
// is its forward kinematics, and the under_bar stage is that posture parked past the bar.
void ExpectFoldedStartPassesUnderTheBar(const Scenario& sc, const RobotModel& robot,
                                        double margin) {
  const auto pts = FillBodies(robot);
  ChainConfiguration c = Config(0, 0, 0, {});
  c.q = sc.task.start_joints;
  c.Validate(robot);
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d tool;
  ForwardKinematics(robot, c, &poses, &tool);
  EXPECT_LT((tool.translation() - sc.task.reference[0]).norm(), 1e-6);
  EXPECT_LT((tool.translation() - sc.multifaceted->folded_tool).norm(), 1e-12);
  EXPECT_LT(AngleBetween(tool.linear(), sc.task.targets[0].tool_pose.linear()), 1e-2);
  const Clearance start = Measure(robot, pts, c, sc.obstacles);
  EXPECT_GT(start.boxes, 1.0);
  EXPECT_GT(start.floor, 0.15);
  const WorldBox& bar = *WithLabel(sc.obstacles, "bar")[0];
  EXPECT_LT(start.top, bar.center.z() - bar.half_extents.z() - margin);
  // Upright, the arm would not pass.
  ChainConfiguration upright = c;
  for (int i = 0; i < robot.num_joints(); ++i) {
    upright.q[i] = std::clamp(0.0, robot.joints[i].lower, robot.joints[i].upper);
  }
  EXPECT_GT(Measure(robot, pts, upright, sc.obstacles).top, bar.center.z() + bar.half_extents.z());

  const TaskTarget& ub = sc.task.targets[0];
  ChainConfiguration parked = c;
  parked.x = ub.tool_pose.translation().x() - tool.translation().x();
  parked.y = ub.tool_pose.translation().y() - tool.translation().y();
  ForwardKinematics(robot, parked, &poses, &tool);
  EXPECT_LT((tool.translation() - ub.tool_pose.translation()).norm(), 1e-9);
  EXPECT_GT(Measure(robot, pts, parked, sc.obstacles).boxes, 0.3);
  // Base rear edge past the bar's far face.
  EXPECT_GT(parked.x - 0.381, bar.center.x() + bar.half_extents.x() + 0.3);
}

TEST(Multifaceted, FoldedStartPassesUnderTheBarAndMatchesTheGenerator) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  EXPECT_EQ(sc.start_posture, "folded");
  ExpectFoldedStartPassesUnderTheBar(sc, LoadRobotModel(kRobot), 0.1);
}

TEST(Multifaceted, AnotherRobotStartsInItsOwnFoldedPostureAndTheTargetFollows) {
  const std::string panda = std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf";
  Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  const Scenario gen3 = sc;
  SetScenarioRobot(&sc, panda);
  const RobotModel robot = LoadRobotModel(panda);
  ASSERT_EQ(sc.task.start_joints.size(), 7);
  EXPECT_TRUE(sc.task.start_joints.isApprox(robot.postures.at("folded")));
  ExpectFoldedStartPassesUnderTheBar(sc, robot, 0.08);
  // Same world; the under_bar target moved with the Panda's tool, the layer targets did not.
  ASSERT_EQ(sc.obstacles.size(), gen3.obstacles.size());
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    EXPECT_EQ(sc.obstacles[i].center, gen3.obstacles[i].center);
  }
  EXPECT_GT(
      (sc.task.targets[0].tool_pose.translation() - gen3.task.targets[0].tool_pose.translation())
          .norm(),
      0.2);
  for (int k = 1; k < 3; ++k) {
    EXPECT_EQ(sc.task.targets[k].tool_pose.translation(),
              gen3.task.targets[k].tool_pose.translation());
  }
}

TEST(Multifaceted, StartPostureErrorsNameThePostureAndTheRobot) {
  const std::string yaml = "robot: {urdf: " + std::string(SC_SOURCE_DIR) +
                           "/data/robots/gen3_mobile.urdf}\n"
                           "world: {multifaceted: {}}\n"
                           "task: {kind: tool_targets, start: {posture: kneeling}}\n";
  try {
    ParseScenario(yaml, "bad.yaml");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("task.start.posture"), std::string::npos) << what;
    EXPECT_NE(what.find("folded"), std::string::npos) << what;  // the known ones
    EXPECT_NE(what.find("kneeling"), std::string::npos) << what;
  }
  const std::string both =
      "robot: {urdf: " + std::string(SC_SOURCE_DIR) +
      "/data/robots/gen3_mobile.urdf}\n"
      "world: {multifaceted: {}}\n"
      "task: {kind: tool_targets, start: {posture: folded, joints: [0, 0, 0, 0, 0, 0]}}\n";
  EXPECT_THROW(ParseScenario(both, "both.yaml"), std::invalid_argument);
  // A robot without that posture: the error names the scenario and the robot.
  Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  try {
    SetScenarioRobot(&sc, std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf", "none");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("multifaceted.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("it has none"), std::string::npos) << what;
  }
}

TEST(Multifaceted, LayerTargetsAreReachableWithoutContact) {
  // Witness postures found offline by damped least squares with a clearance penalty, base
  // relative to the bookcase's open face and centre (so they hold for every jitter).
  struct Witness {
    int target;
    std::vector<double> v;  // base dx, dy, yaw, then the joints
  };
  const Witness witnesses[] = {
      {1,
       {4.542331 - 5.2, 0.012520, -0.061374, -0.070018, -0.133951, -1.611104, 0.092183, -0.094041,
        -0.091778}},
      {2,
       {4.334286 - 5.2, 0.041467, -0.084708, -0.040579, 0.734346, -1.748735, 0.055773, 0.913038,
        -0.034119}},
  };
  const RobotModel robot = LoadRobotModel(kRobot);
  const auto pts = FillBodies(robot);
  for (const unsigned seed : {1u, 7u}) {
    const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml", seed);
    const Layout l{sc.obstacles, sc.task};
    const auto [x0, yc] = BookcaseFrame(l);
    for (const Witness& w : witnesses) {
      const ChainConfiguration c =
          Config(x0 + w.v[0], yc + w.v[1], w.v[2], std::vector<double>(w.v.begin() + 3, w.v.end()));
      c.Validate(robot);
      for (int j = 0; j < robot.num_joints(); ++j) {
        EXPECT_GE(c.q[j], robot.joints[j].lower);
        EXPECT_LE(c.q[j], robot.joints[j].upper);
      }
      std::vector<Eigen::Isometry3d> poses;
      Eigen::Isometry3d tool;
      ForwardKinematics(robot, c, &poses, &tool);
      const TaskTarget& t = sc.task.targets[w.target];
      EXPECT_LT((tool.translation() - t.tool_pose.translation()).norm(), 1e-4) << t.name;
      EXPECT_LT(AngleBetween(tool.linear(), t.tool_pose.linear()), 1e-4) << t.name;
      const Clearance cl = Measure(robot, pts, c, sc.obstacles);
      EXPECT_GT(cl.boxes, 0.1) << t.name;  // grid error < 0.02 m
      EXPECT_GT(cl.floor, 0.05) << t.name;
    }
  }
}

}  // namespace
}  // namespace spatialchain
