#include "spatialchain/control/tool_guide.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>

#include "polyline.h"

namespace spatialchain {

bool ToolGuideOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "tool guide: " + m;
    return false;
  };
  if (!(resolution >= 1e-3) || !std::isfinite(resolution)) {
    return fail("resolution must be >= 0.001 m");
  }
  if (!(margin >= 0.0) || !(margin <= 50.0)) return fail("margin must be in [0, 50] m");
  if (!std::isfinite(floor)) return fail("floor must be finite");
  if (!(inflation >= 0.0) || !(inflation <= 5.0)) return fail("inflation must be in [0, 5] m");
  if (!(blocked_cost >= 0.0) || !std::isfinite(blocked_cost))
    return fail("blocked_cost must be >= 0");
  if (max_cells < 1000 || max_cells > 100000000) return fail("max_cells must be in [1000, 1e8]");
  return true;
}

namespace {

// The box grid of one call: world-aligned (corners on multiples of the cell size), since a grid
// that moved with the tool would rasterise the boards differently at every sub-cell position
// and the plan would flip. The buffers hold it padded by one cell on every side (m = n + 2),
// so that the search needs no bounds checks: the padding's cost is −∞, which no move improves.
struct Grid3 {
  double res = 0.0;
  Eigen::Vector3d origin;  // centre of cell (0, 0, 0)
  std::array<int, 3> n{};  // cells per axis
  std::array<int, 3> m{};  // padded

  // Cells per axis for cell size `r` (the box [lo, hi] rounded out to whole cells).
  std::int64_t Size(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double r) {
    res = r;
    origin = (lo / res).array().floor() * res;
    std::int64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      n[a] = static_cast<int>(std::ceil((hi[a] - origin[a]) / res)) + 1;
      total *= n[a];
      m[a] = n[a] + 2;
    }
    return total;
  }
  int cells() const { return n[0] * n[1] * n[2]; }
  int padded() const { return m[0] * m[1] * m[2]; }
  int Index(int x, int y, int z) const { return ((z + 1) * m[1] + y + 1) * m[0] + x + 1; }
  std::array<int, 3> Cell(int idx) const {
    return {idx % m[0] - 1, (idx / m[0]) % m[1] - 1, idx / (m[0] * m[1]) - 1};
  }
  int IndexOf(const Eigen::Vector3d& p) const {  // clamped into the grid
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::lround((p[a] - origin[a]) / res)), 0, n[a] - 1);
    }
    return Index(c[0], c[1], c[2]);
  }
  Eigen::Vector3d Centre(int idx) const {
    const auto c = Cell(idx);
    return Eigen::Vector3d(origin.x() + c[0] * res, origin.y() + c[1] * res,
                           origin.z() + c[2] * res);
  }
};

// ws->blocked: depth 1 − d/w at distance d < w from a perceived point (the deepest one wins).
// d is computed exactly as |(origin + res·cell) − p| (the same rounding, so the same depths);
// the squared distance only skips the cells and rows that are certainly beyond w, the bulk of
// the (2r+1)³ box of a point, before the square root.
void Inflate(const PointCloud& cloud, const Grid3& g, double w, ToolGuideWorkspace* ws) {
  ws->blocked.assign(static_cast<std::size_t>(g.padded()), 0.0f);
  if (w <= 0.0) return;
  const double res = g.res;
  const auto& n = g.n;
  const int r = static_cast<int>(std::ceil(w / res));
  const double beyond2 = w * w * (1.0 + 1e-9);  // sq > beyond2 ⇒ sqrt(sq) > w, whatever rounding
  float* blocked = ws->blocked.data();
  for (int i = 0; i < cloud.cols(); ++i) {
    const Eigen::Vector3d p = cloud.col(i);
    if (!p.allFinite() || (p.array() < (g.origin.array() - w)).any() ||
        (p.array() > (g.origin.array() + res * (Eigen::Array3d(n[0], n[1], n[2]) - 1.0) + w))
            .any()) {
      continue;
    }
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(std::lround((p[a] - g.origin[a]) / res));
    const int x0 = std::max(0, c[0] - r), x1 = std::min(n[0] - 1, c[0] + r);
    for (int z = std::max(0, c[2] - r); z <= std::min(n[2] - 1, c[2] + r); ++z) {
      const double dz = (g.origin.z() + res * z) - p.z();
      if (dz * dz > beyond2) continue;
      for (int y = std::max(0, c[1] - r); y <= std::min(n[1] - 1, c[1] + r); ++y) {
        const double dy = (g.origin.y() + res * y) - p.y();
        if (dy * dy + dz * dz > beyond2) continue;
        float* row = blocked + g.Index(0, y, z);
        for (int x = x0; x <= x1; ++x) {
          const double dx = (g.origin.x() + res * x) - p.x();
          const double sq = (dx * dx + dy * dy) + dz * dz;  // Eigen's squaredNorm order
          if (sq > beyond2) continue;
          const double d = std::sqrt(sq);
          if (d >= w) continue;
          row[x] = std::max(row[x], static_cast<float>(1.0 - d / w));
        }
      }
    }
  }
}

// −∞ on the padding of the grid, +∞ inside.
void FillCost(const Grid3& g, std::vector<double>* cost) {
  cost->assign(static_cast<std::size_t>(g.padded()), std::numeric_limits<double>::infinity());
  const auto& m = g.m;
  for (int z = 0; z < m[2]; ++z) {
    for (int y = 0; y < m[1]; ++y) {
      double* row = cost->data() + static_cast<std::size_t>(z * m[1] + y) * m[0];
      if (z == 0 || y == 0 || z + 1 == m[2] || y + 1 == m[1]) {
        std::fill(row, row + m[0], -std::numeric_limits<double>::infinity());
      } else {
        row[0] = row[m[0] - 1] = -std::numeric_limits<double>::infinity();
      }
    }
  }
}

// ws->cost and ws->parent: an A* search from the goal cell (26-connected) until the tool cell
// is settled. A move costs its length × (1 + blocked_cost · depth²) of the cell it leaves, so
// never less than its length: the straight distance to the tool is a consistent heuristic, and
// every settled cell has its exact cost-to-go, the tool's parent chain an optimal path. Unlike a
// plain Dijkstra from the goal, which settles every cell cheaper than the tool (a ball round
// the goal), it settles the cells near the ellipsoid of the two ends (issue 16: 3–10× fewer on
// the multifaceted task). The heuristic is shrunk by 1e-9 so that rounding cannot make it
// inconsistent. Open cells in a binary heap of (cost + heuristic, index): deterministic.
void CostToGo(const Grid3& g, int goal, int tool, double blocked_cost, ToolGuideWorkspace* ws) {
  std::array<int, 26> offset{};
  std::array<double, 26> length{};
  int k = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx | dy | dz) == 0) continue;
        offset[k] = (dz * g.m[1] + dy) * g.m[0] + dx;
        length[k++] = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz)) * g.res;
      }
    }
  }
  FillCost(g, &ws->cost);
  ws->settled.assign(static_cast<std::size_t>(g.padded()), 0);
  ws->parent.resize(static_cast<std::size_t>(g.padded()));
  double* cost = ws->cost.data();
  int* parent = ws->parent.data();
  std::uint8_t* settled = ws->settled.data();
  const float* blocked = ws->blocked.data();
  const auto target = g.Cell(tool);
  const double h_scale = g.res * (1.0 - 1e-9);
  auto heuristic = [&](int idx) {
    const auto c = g.Cell(idx);
    const double dx = c[0] - target[0], dy = c[1] - target[1], dz = c[2] - target[2];
    return h_scale * std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  auto& open = ws->heap;
  open.clear();
  const auto greater = std::greater<std::pair<double, int>>();
  cost[goal] = 0.0;
  parent[goal] = goal;
  open.emplace_back(heuristic(goal), goal);
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), greater);
    const int idx = open.back().second;
    open.pop_back();
    if (settled[idx]) continue;  // a stale entry
    settled[idx] = 1;
    if (idx == tool) return;
    const double c = cost[idx];
    const double t = blocked[idx];
    const double f = 1.0 + blocked_cost * t * t;
    for (int j = 0; j < 26; ++j) {
      const int next = idx + offset[j];
      const double nc = c + length[j] * f;
      if (nc < cost[next]) {  // never true on the padding (−∞)
        cost[next] = nc;
        parent[next] = idx;
        open.emplace_back(nc + heuristic(next), next);
        std::push_heap(open.begin(), open.end(), greater);
      }
    }
  }
}

// ws->grid_path and ws->path: the tool, then up the tool's parent chain to the goal cell (which
// is the goal itself). Costs fall strictly along the chain, so it ends.
void Descend(const Grid3& g, const Eigen::Vector3d& tool, const Eigen::Vector3d& goal, int tool_idx,
             int goal_idx, ToolGuideWorkspace* ws) {
  ws->grid_path.assign(1, tool_idx);
  ws->path.assign(1, tool);
  for (int at = tool_idx; at != goal_idx;) {
    at = ws->parent[static_cast<std::size_t>(at)];
    ws->grid_path.push_back(at);
    ws->path.push_back(at == goal_idx ? goal : g.Centre(at));
  }
  if (ws->path.size() == 1) ws->path.push_back(goal);
}

// String pulling: a grid path of a diagonal zig-zags between equal-cost cell sequences. From
// each kept vertex skip to the furthest later one whose straight segment goes no deeper into
// the inflation than the grid path between them.
void PullStrings(const Grid3& g, ToolGuideWorkspace* ws) {
  auto depth_at = [&](const Eigen::Vector3d& p) {
    return ws->blocked[static_cast<std::size_t>(g.IndexOf(p))];
  };
  // The segment's start cell is exempt: a tool inside the inflation (pressed on a board) must
  // not license shortcuts at its own depth.
  auto clear = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, float allowed) {
    const int steps = static_cast<int>(std::ceil((b - a).norm() / (0.5 * g.res)));
    for (int i = 1; i < steps; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / steps);
      if ((p - a).norm() < g.res) continue;
      if (depth_at(p) > allowed) return false;
    }
    return true;
  };
  auto& path = ws->path;
  std::size_t kept = 1;  // path[0 .. kept) is the pulled path
  for (std::size_t from = 0; from + 1 < path.size();) {
    std::size_t to = from + 1;
    float deepest = depth_at(path[to]);
    for (std::size_t j = from + 2; j < path.size(); ++j) {
      deepest = std::max(deepest, depth_at(path[j]));
      if (!clear(path[from], path[j], deepest + 1e-6f)) break;
      to = j;
    }
    path[kept++] = path[to];
    from = to;
  }
  path.resize(kept);
}

}  // namespace

ToolGuideResult PlanToolGuide(const PointCloud& cloud, const Eigen::Vector3d& tool,
                              const Eigen::Vector3d& goal, double lookahead,
                              const ToolGuideOptions& o, ToolGuideWorkspace* ws) {
  ToolGuideResult out;
  out.carrot = goal;
  out.straight = (goal - tool).norm();
  std::string why;
  if (!tool.allFinite() || !goal.allFinite() || !o.IsValid(&why)) return out;

  Eigen::Vector3d lo = tool.cwiseMin(goal).array() - o.margin;
  Eigen::Vector3d hi = tool.cwiseMax(goal).array() + o.margin;
  lo.z() = std::max(lo.z(), std::min(o.floor, std::min(tool.z(), goal.z())));
  if (((hi - lo).array() > 1e3).any()) return out;  // tool and goal kilometres apart
  Grid3 g;
  double res = o.resolution;
  // Coarsened until it fits the cell budget.
  for (std::int64_t total = g.Size(lo, hi, res); total > o.max_cells; total = g.Size(lo, hi, res)) {
    res *= std::max(1.05, std::cbrt(static_cast<double>(total) / o.max_cells));
  }
  out.cells = g.cells();
  Inflate(cloud, g, o.inflation, ws);
  const int goal_idx = g.IndexOf(goal), tool_idx = g.IndexOf(tool);
  CostToGo(g, goal_idx, tool_idx, o.blocked_cost, ws);
  if (!std::isfinite(ws->cost[tool_idx])) return out;
  out.ok = true;
  out.cost_to_go = ws->cost[tool_idx];
  out.start_blocked = ws->blocked[static_cast<std::size_t>(tool_idx)] > 0.0f;
  Descend(g, tool, goal, tool_idx, goal_idx, ws);
  PullStrings(g, ws);
  out.carrot = internal::PointAlong(ws->path, lookahead);  // `lookahead` metres along the plan
  return out;
}

}  // namespace spatialchain
