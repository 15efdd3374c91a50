// The tool guide against a plain re-statement of what it plans (issue 16: the fast planner must
// plan an optimal path): the same world-aligned grid, the inflation by distance to every point,
// a full Dijkstra with std::priority_queue (no early stop, no move table, no heuristic). On
// seeded random boards and points, tool and goal positions and options: the planner's A* gives
// the same cost_to_go, its grid path is a chain of moves from the tool cell to the goal cell
// that costs exactly that under the plain inflation, the pulled path keeps a subsequence of it
// (tool first, goal last) and the carrot lies `lookahead` along the pulled path.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/control/tool_guide.h"

namespace spatialchain {
namespace {

struct RefGrid {
  double res = 0.0;
  Eigen::Vector3d origin;
  std::array<int, 3> n{};
  int cells() const { return n[0] * n[1] * n[2]; }
  int Index(int x, int y, int z) const { return (z * n[1] + y) * n[0] + x; }
  std::array<int, 3> Cell(int i) const { return {i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])}; }
  Eigen::Vector3d Centre(int i) const {
    const auto c = Cell(i);
    return Eigen::Vector3d(origin.x() + c[0] * res, origin.y() + c[1] * res,
                           origin.z() + c[2] * res);
  }
  int IndexOf(const Eigen::Vector3d& p) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::lround((p[a] - origin[a]) / res)), 0, n[a] - 1);
    }
    return Index(c[0], c[1], c[2]);
  }
  // The 26 neighbours in the planner's order (z, y, x from −1 to 1).
  std::vector<std::pair<int, int>> Neighbours(int i) const {
    std::vector<std::pair<int, int>> out;
    const auto c = Cell(i);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if ((dx | dy | dz) == 0 || x < 0 || y < 0 || z < 0 || x >= n[0] || y >= n[1] || z >= n[2])
            continue;
          out.emplace_back(Index(x, y, z), dx * dx + dy * dy + dz * dz);
        }
    return out;
  }
};

struct RefPlan {
  bool ok = false;
  double cost_to_go = 0.0;
  double res = 0.0;  // cell size used
  RefGrid grid;
  std::vector<float> depth;  // per cell
};

RefPlan ReferencePlan(const PointCloud& cloud, const Eigen::Vector3d& tool,
                      const Eigen::Vector3d& goal, const ToolGuideOptions& o) {
  RefPlan out;
  Eigen::Vector3d lo = tool.cwiseMin(goal).array() - o.margin;
  Eigen::Vector3d hi = tool.cwiseMax(goal).array() + o.margin;
  lo.z() = std::max(lo.z(), std::min(o.floor, std::min(tool.z(), goal.z())));
  RefGrid& g = out.grid;
  double res = o.resolution;
  for (;;) {
    g.res = res;
    g.origin = (lo / res).array().floor() * res;
    double total = 1;
    for (int a = 0; a < 3; ++a) {
      g.n[a] = static_cast<int>(std::ceil((hi[a] - g.origin[a]) / res)) + 1;
      total *= g.n[a];
    }
    out.res = res;
    if (total <= o.max_cells) break;
    res *= std::max(1.05, std::cbrt(total / o.max_cells));
  }
  // Depth into the inflation: every point against every cell of its box of half-width w + res.
  std::vector<float>& depth = out.depth;
  depth.assign(g.cells(), 0.0f);
  for (int i = 0; i < cloud.cols() && o.inflation > 0.0; ++i) {
    if (!cloud.col(i).allFinite()) continue;
    const Eigen::Vector3d lo_cell = (cloud.col(i) - g.origin).array() / g.res - o.inflation / g.res;
    const int r = static_cast<int>(std::ceil(o.inflation / g.res)) + 2;
    for (int z = std::max(0, static_cast<int>(lo_cell.z()) - 1);
         z < std::min(g.n[2], static_cast<int>(lo_cell.z()) + 2 * r); ++z)
      for (int y = std::max(0, static_cast<int>(lo_cell.y()) - 1);
           y < std::min(g.n[1], static_cast<int>(lo_cell.y()) + 2 * r); ++y)
        for (int x = std::max(0, static_cast<int>(lo_cell.x()) - 1);
             x < std::min(g.n[0], static_cast<int>(lo_cell.x()) + 2 * r); ++x) {
          const int c = g.Index(x, y, z);
          const double d = (g.Centre(c) - cloud.col(i)).norm();
          if (d < o.inflation)
            depth[c] = std::max(depth[c], static_cast<float>(1.0 - d / o.inflation));
        }
  }
  // Full Dijkstra from the goal cell.
  const int goal_idx = g.IndexOf(goal), tool_idx = g.IndexOf(tool);
  std::vector<double> cost(g.cells(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[goal_idx] = 0.0;
  open.emplace(0.0, goal_idx);
  while (!open.empty()) {
    const auto [c, i] = open.top();
    open.pop();
    if (c > cost[i]) continue;
    const double t = depth[i];
    for (const auto& [j, l2] : g.Neighbours(i)) {
      const double nc =
          c + std::sqrt(static_cast<double>(l2)) * g.res * (1.0 + o.blocked_cost * t * t);
      if (nc < cost[j]) open.emplace(cost[j] = nc, j);
    }
  }
  if (!std::isfinite(cost[tool_idx])) return out;
  out.ok = true;
  out.cost_to_go = cost[tool_idx];
  return out;
}

// The plain cell index of a padded index of the planner (one cell of padding on every side).
int Unpad(const RefGrid& g, int idx) {
  const int mx = g.n[0] + 2, my = g.n[1] + 2;
  return g.Index(idx % mx - 1, (idx / mx) % my - 1, idx / (mx * my) - 1);
}

// The planner's grid path against the reference: a chain of 26-moves from the tool cell to the
// goal cell, whose cost under the plain inflation (a move costs its length × the factor of the
// cell nearer the goal) is returned.
double GridPathCost(const RefPlan& ref, const ToolGuideOptions& o, const std::vector<int>& padded,
                    int tool_idx, int goal_idx, const std::string& where) {
  const RefGrid& g = ref.grid;
  std::vector<int> cells;
  for (const int p : padded) cells.push_back(Unpad(g, p));
  EXPECT_EQ(cells.front(), tool_idx) << where;
  EXPECT_EQ(cells.back(), goal_idx) << where;
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < cells.size(); ++i) {
    const auto a = g.Cell(cells[i]), b = g.Cell(cells[i + 1]);
    int l2 = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(a[k] - b[k]), 1) << where << " move " << i;
      l2 += (a[k] - b[k]) * (a[k] - b[k]);
    }
    EXPECT_GT(l2, 0) << where << " move " << i;
    const double t = ref.depth[cells[i + 1]];
    total += std::sqrt(static_cast<double>(l2)) * g.res * (1.0 + o.blocked_cost * t * t);
  }
  return total;
}

// The point `lookahead` metres along a polyline (its end when shorter).
Eigen::Vector3d PointAlong(const std::vector<Eigen::Vector3d>& path, double lookahead) {
  double left = lookahead;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double l = (path[i] - path[i - 1]).norm();
    if (left <= l) return path[i - 1] + (path[i] - path[i - 1]) * (left / l);
    left -= l;
  }
  return path.back();
}

// Boards (a sampled rectangle at a random height) and scattered points near tool and goal.
PointCloud RandomCloud(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  const int boards = static_cast<int>(u(*rng) * 3);
  for (int b = 0; b < boards; ++b) {
    const double x0 = -0.3 + 0.6 * u(*rng), y0 = -0.3 + 0.6 * u(*rng), z = 0.2 + 0.8 * u(*rng);
    const double step = 0.03 + 0.04 * u(*rng);
    for (double x = x0; x < x0 + 0.6; x += step)
      for (double y = y0; y < y0 + 0.5; y += step) pts.emplace_back(x, y, z);
  }
  const int scattered = static_cast<int>(u(*rng) * 60);
  for (int k = 0; k < scattered; ++k) pts.emplace_back(u(*rng), u(*rng) - 0.5, 1.2 * u(*rng));
  PointCloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t k = 0; k < pts.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = pts[k];
  if (c.cols() > 3 && u(*rng) < 0.2) c(1, 2) = std::nan("");  // a non-finite point is skipped
  return c;
}

TEST(ToolGuideReference, PlansAnOptimalPathOfThePlainStatement) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int detours = 0, blocked_starts = 0, coarsened = 0;
  for (int trial = 0; trial < 120; ++trial) {
    PointCloud cloud = RandomCloud(&rng);
    const Eigen::Vector3d tool(0.1 + 0.8 * u(rng), -0.4 + 0.8 * u(rng), 0.05 + 1.1 * u(rng));
    const Eigen::Vector3d goal =
        trial % 7 == 0 ? tool
                       : Eigen::Vector3d(0.1 + 0.8 * u(rng), -0.4 + 0.8 * u(rng), 1.1 * u(rng));
    ToolGuideOptions o;
    o.margin = 0.15 + 0.25 * u(rng);
    o.resolution = 0.04 + 0.04 * u(rng);
    o.inflation = trial % 11 == 0 ? 0.0 : 0.05 + 0.15 * u(rng);
    o.blocked_cost = trial % 13 == 0 ? 0.0 : 80.0 * u(rng);
    if (trial % 9 == 4) {  // all in a dense blob at a huge cost: moves span many cost bands
      o.blocked_cost = 3000.0 + 20000.0 * u(rng);
      cloud.conservativeResize(3, cloud.cols() + 150);
      for (int i = 0; i < 150; ++i) {
        cloud.col(cloud.cols() - 1 - i) =
            0.5 * (tool + goal) +
            0.3 * (Eigen::Vector3d(u(rng), u(rng), u(rng)).array() - 0.5).matrix();
      }
    }
    o.floor = 0.1 * u(rng);
    if (trial % 23 == 5) o.blocked_cost = 1e15;  // beyond the cost bands: the heap search
    if (trial % 5 == 0) o.max_cells = 2000 + static_cast<int>(6000 * u(rng));
    const double lookahead = 0.1 + 0.5 * u(rng);
    ToolGuideWorkspace ws;  // reused: a plan must not see the previous one
    PlanToolGuide(RandomCloud(&rng), goal, tool, lookahead, o, &ws);
    // The drawn tool, then two more around the same goal.
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d at =
          k == 0 ? tool : Eigen::Vector3d(u(rng), -0.5 + u(rng), 0.05 + 1.1 * u(rng));
      const ToolGuideResult r = PlanToolGuide(cloud, at, goal, lookahead, o, &ws);
      const RefPlan ref = ReferencePlan(cloud, at, goal, o);
      ASSERT_EQ(r.ok, ref.ok) << "trial " << trial;
      if (!ref.ok) continue;
      const std::string where = "trial " + std::to_string(trial) + " tool " + std::to_string(k);
      EXPECT_NEAR(r.cost_to_go, ref.cost_to_go, 1e-9 * std::max(1.0, ref.cost_to_go)) << where;
      const int tool_idx = ref.grid.IndexOf(at), goal_idx = ref.grid.IndexOf(goal);
      const double path_cost = GridPathCost(ref, o, ws.grid_path, tool_idx, goal_idx, where);
      EXPECT_NEAR(path_cost, ref.cost_to_go, 1e-9 * std::max(1.0, ref.cost_to_go)) << where;
      // The pulled path: the tool, a subsequence of the grid path's cell centres, the goal.
      ASSERT_GE(ws.path.size(), 2u) << where;
      EXPECT_EQ(ws.path.front(), at) << where;
      EXPECT_EQ(ws.path.back(), goal) << where;
      std::size_t next = 1;
      for (std::size_t i = 1; i + 1 < ws.path.size(); ++i) {
        while (next + 1 < ws.grid_path.size() &&
               (ref.grid.Centre(Unpad(ref.grid, ws.grid_path[next])) - ws.path[i]).norm() > 1e-12)
          ++next;
        EXPECT_LT(next + 1, ws.grid_path.size())
            << where << " vertex " << i << " off the grid path";
        ++next;
      }
      EXPECT_LT((r.carrot - PointAlong(ws.path, lookahead)).norm(), 1e-12) << where;
      detours += ref.cost_to_go > 1.3 * r.straight + 0.1;
      blocked_starts += r.start_blocked;
      coarsened += ref.res > o.resolution;
    }
  }
  // The draws cover detours, tools inside the inflation and coarsened grids.
  EXPECT_GT(detours, 5);
  EXPECT_GT(blocked_starts, 3);
  EXPECT_GT(coarsened, 5);
}

}  // namespace
}  // namespace spatialchain
