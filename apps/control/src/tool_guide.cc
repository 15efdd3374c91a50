#include "spatialchain/control/tool_guide.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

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

ToolGuideResult PlanToolGuide(const PointCloud& cloud, const Eigen::Vector3d& tool,
                              const Eigen::Vector3d& goal, double lookahead,
                              const ToolGuideOptions& o, ToolGuideWorkspace* ws) {
  ToolGuideResult out;
  out.carrot = goal;
  out.straight = (goal - tool).norm();
  std::string why;
  if (!tool.allFinite() || !goal.allFinite() || !o.IsValid(&why)) return out;

  // World-aligned box (corners on multiples of the cell size): a grid that moved with the tool
  // would rasterise the boards differently at every sub-cell position and the plan would flip.
  Eigen::Vector3d lo = tool.cwiseMin(goal).array() - o.margin;
  Eigen::Vector3d hi = tool.cwiseMax(goal).array() + o.margin;
  lo.z() = std::max(lo.z(), std::min(o.floor, std::min(tool.z(), goal.z())));
  if (((hi - lo).array() > 1e3).any()) return out;  // tool and goal kilometres apart
  // Cells per axis for a cell size (the box rounded out to whole world-aligned cells).
  double res = o.resolution;
  Eigen::Vector3d origin;
  std::array<int, 3> n{};
  auto size_grid = [&] {
    origin = (lo / res).array().floor() * res;  // cell 0 centre
    std::int64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      n[a] = static_cast<int>(std::ceil((hi[a] - origin[a]) / res)) + 1;
      total *= n[a];
    }
    return total;
  };
  // Coarsened until it fits the cell budget.
  for (std::int64_t total = size_grid(); total > o.max_cells; total = size_grid()) {
    res *= std::max(1.05, std::cbrt(static_cast<double>(total) / o.max_cells));
  }
  const int cells = n[0] * n[1] * n[2];
  out.cells = cells;
  auto index = [&](int x, int y, int z) { return (z * n[1] + y) * n[0] + x; };
  auto cell_of = [&](const Eigen::Vector3d& p) {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) {
      c[a] = std::clamp(static_cast<int>(std::lround((p[a] - origin[a]) / res)), 0, n[a] - 1);
    }
    return c;
  };
  auto centre = [&](int idx) {
    const int x = idx % n[0], y = (idx / n[0]) % n[1], z = idx / (n[0] * n[1]);
    return Eigen::Vector3d(origin.x() + x * res, origin.y() + y * res, origin.z() + z * res);
  };

  // Inflation: depth 1 − d/w at distance d < w from a perceived point (the deepest one wins).
  ws->blocked.assign(static_cast<std::size_t>(cells), 0.0f);
  const double w = o.inflation;
  if (w > 0.0) {
    const int r = static_cast<int>(std::ceil(w / res));
    for (int i = 0; i < cloud.cols(); ++i) {
      const Eigen::Vector3d p = cloud.col(i);
      if (!p.allFinite() || (p.array() < (origin.array() - w)).any() ||
          (p.array() > (origin.array() + res * (Eigen::Array3d(n[0], n[1], n[2]) - 1.0) + w))
              .any()) {
        continue;
      }
      std::array<int, 3> c{};
      for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(std::lround((p[a] - origin[a]) / res));
      for (int z = std::max(0, c[2] - r); z <= std::min(n[2] - 1, c[2] + r); ++z) {
        for (int y = std::max(0, c[1] - r); y <= std::min(n[1] - 1, c[1] + r); ++y) {
          for (int x = std::max(0, c[0] - r); x <= std::min(n[0] - 1, c[0] + r); ++x) {
            const double d = (origin + res * Eigen::Vector3d(x, y, z) - p).norm();
            if (d >= w) continue;
            float& depth = ws->blocked[static_cast<std::size_t>(index(x, y, z))];
            depth = std::max(depth, static_cast<float>(1.0 - d / w));
          }
        }
      }
    }
  }

  // Dijkstra from the goal cell (26-connected) until the tool cell is settled: every cell on
  // its optimal path is settled by then, and every unsettled one is dearer than the tool's.
  const auto gc = cell_of(goal), tc = cell_of(tool);
  const int goal_idx = index(gc[0], gc[1], gc[2]), tool_idx = index(tc[0], tc[1], tc[2]);
  const double inf = std::numeric_limits<double>::infinity();
  ws->cost.assign(static_cast<std::size_t>(cells), inf);
  ws->heap.clear();
  ws->cost[goal_idx] = 0.0;
  ws->heap.emplace_back(0.0, goal_idx);
  const auto greater = std::greater<std::pair<double, int>>();
  auto factor = [&](int idx) {
    const double t = ws->blocked[static_cast<std::size_t>(idx)];
    return 1.0 + o.blocked_cost * t * t;
  };
  while (!ws->heap.empty()) {
    std::pop_heap(ws->heap.begin(), ws->heap.end(), greater);
    const auto [c, idx] = ws->heap.back();
    ws->heap.pop_back();
    if (c > ws->cost[idx]) continue;
    if (idx == tool_idx) break;
    const int x = idx % n[0], y = (idx / n[0]) % n[1], z = idx / (n[0] * n[1]);
    const double f = factor(idx);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy, nz = z + dz;
          if ((dx | dy | dz) == 0 || nx < 0 || ny < 0 || nz < 0 || nx >= n[0] || ny >= n[1] ||
              nz >= n[2]) {
            continue;
          }
          const int nidx = index(nx, ny, nz);
          const double nc =
              c + std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz)) * res * f;
          if (nc < ws->cost[nidx]) {
            ws->cost[nidx] = nc;
            ws->heap.emplace_back(nc, nidx);
            std::push_heap(ws->heap.begin(), ws->heap.end(), greater);
          }
        }
      }
    }
  }
  if (!std::isfinite(ws->cost[tool_idx])) return out;
  out.ok = true;
  out.cost_to_go = ws->cost[tool_idx];
  out.start_blocked = ws->blocked[static_cast<std::size_t>(tool_idx)] > 0.0f;

  // Down the cost-to-go from the tool cell to the goal cell.
  ws->path.assign(1, tool);
  for (int at = tool_idx; at != goal_idx;) {
    const int x = at % n[0], y = (at / n[0]) % n[1], z = at / (n[0] * n[1]);
    int best = -1;
    double best_cost = ws->cost[at];
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy, nz = z + dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= n[0] || ny >= n[1] || nz >= n[2]) continue;
          const int nidx = index(nx, ny, nz);
          if (ws->cost[nidx] < best_cost) {
            best_cost = ws->cost[nidx];
            best = nidx;
          }
        }
      }
    }
    if (best < 0) break;
    at = best;
    ws->path.push_back(at == goal_idx ? goal : centre(at));
  }
  if (ws->path.size() == 1) ws->path.push_back(goal);

  // String pulling: a grid path of a diagonal zig-zags between equal-cost cell sequences. From
  // each kept vertex skip to the furthest later one whose straight segment goes no deeper into
  // the inflation than the grid path between them.
  auto depth_at = [&](const Eigen::Vector3d& p) {
    const auto c = cell_of(p);
    return ws->blocked[static_cast<std::size_t>(index(c[0], c[1], c[2]))];
  };
  // The segment's start cell is exempt: a tool inside the inflation (pressed on a board) must
  // not license shortcuts at its own depth.
  auto clear = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, float allowed) {
    const int steps = static_cast<int>(std::ceil((b - a).norm() / (0.5 * res)));
    for (int i = 1; i < steps; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / steps);
      if ((p - a).norm() < res) continue;
      if (depth_at(p) > allowed) return false;
    }
    return true;
  };
  std::size_t kept = 1;  // ws->path[0 .. kept) is the pulled path
  for (std::size_t from = 0; from + 1 < ws->path.size();) {
    std::size_t to = from + 1;
    float deepest = depth_at(ws->path[to]);
    for (std::size_t j = from + 2; j < ws->path.size(); ++j) {
      deepest = std::max(deepest, depth_at(ws->path[j]));
      if (!clear(ws->path[from], ws->path[j], deepest + 1e-6f)) break;
      to = j;
    }
    ws->path[kept++] = ws->path[to];
    from = to;
  }
  ws->path.resize(kept);

  out.carrot = internal::PointAlong(ws->path, lookahead);  // `lookahead` metres along the plan
  return out;
}

}  // namespace spatialchain
