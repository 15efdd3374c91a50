#include "spatialchain/control/tool_guide.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>

#include "grid_dijkstra.h"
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
// The padded index grows with (z, y, x) as the plain one does, so ties break alike.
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
  // f(neighbour index, squared offset length) for the 26 neighbours of idx inside the grid.
  template <typename F>
  void ForNeighbours(int idx, F&& f) const {
    const auto [x, y, z] = Cell(idx);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy, nz = z + dz;
          if ((dx | dy | dz) == 0 || nx < 0 || ny < 0 || nz < 0 || nx >= n[0] || ny >= n[1] ||
              nz >= n[2]) {
            continue;
          }
          f(Index(nx, ny, nz), dx * dx + dy * dy + dz * dz);
        }
      }
    }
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

// The open cells of the search, by cost bands of width `res`/2 (a Dial queue): a move costs at
// least res (length >= res, factor >= 1), so a move out of a band lands in a later band and a
// band is complete when the search reaches it: settling band by band gives the costs of a heap
// of (cost, index) pairs with lazy deletion (internal::GridDijkstra, shared with the local
// guide). Bands further ahead than the ring holds wait in an overflow list, moved into the ring
// once per turn.
class Bands {
 public:
  Bands(double res, double max_step, const double* cost, ToolGuideWorkspace* ws)
      : inv_width_(2.0 / res), cost_(cost), ring_(ws->bands), overflow_(ws->overflow) {
    const double span = std::ceil(max_step * inv_width_) + 2.0;
    ring_size_ = static_cast<int>(std::clamp(span, 4.0, 4096.0));
    if (static_cast<int>(ring_.size()) < ring_size_) ring_.resize(ring_size_);
    for (int i = 0; i < ring_size_; ++i) ring_[i].clear();
    overflow_.clear();
  }
  std::int64_t current() const { return band_; }  // the band being settled
  std::int64_t Band(double c) const {
    return static_cast<std::int64_t>(std::floor(c * inv_width_));
  }
  // Files `cell` under its current cost (stale entries are left behind and skipped).
  void Push(int cell) {
    const std::int64_t b = Band(cost_[cell]);
    if (b <= band_) throw std::logic_error("tool guide: a move into the current cost band");
    if (b - base_ < ring_size_) {
      ring_[static_cast<std::size_t>(b % ring_size_)].push_back(cell);
      ++in_ring_;
    } else {
      overflow_.push_back(cell);
    }
  }
  // The cells of the next non-empty band (may hold stale and repeated entries); false when
  // nothing is left.
  bool Next(std::vector<int>* cells) {
    for (;;) {
      if (in_ring_ == 0) {
        if (overflow_.empty()) return false;
        std::int64_t lowest = std::numeric_limits<std::int64_t>::max();
        for (const int c : overflow_) lowest = std::min(lowest, Band(cost_[c]));
        band_ = std::max(band_, lowest - 1);
        base_ = band_ + 1;
        Refill();
      }
      ++band_;
      if (band_ - base_ >= ring_size_) {
        base_ = band_;
        Refill();
      }
      std::vector<int>& slot = ring_[static_cast<std::size_t>(band_ % ring_size_)];
      if (slot.empty()) continue;
      in_ring_ -= static_cast<std::int64_t>(slot.size());
      cells->swap(slot);
      slot.clear();
      return true;
    }
  }

 private:
  // Moves the overflow entries of the bands [base_, base_ + ring) into the ring.
  void Refill() {
    std::size_t kept = 0;
    for (const int c : overflow_) {
      const std::int64_t b = Band(cost_[c]);
      if (b - base_ < ring_size_) {
        ring_[static_cast<std::size_t>(b % ring_size_)].push_back(c);
        ++in_ring_;
      } else {
        overflow_[kept++] = c;
      }
    }
    overflow_.resize(kept);
  }

  double inv_width_;
  const double* cost_;
  std::vector<std::vector<int>>& ring_;
  std::vector<int>& overflow_;
  int ring_size_ = 0;
  std::int64_t band_ = -1;  // the band being settled
  std::int64_t base_ = 0;   // the ring holds the bands [base_, base_ + ring_size_)
  std::int64_t in_ring_ = 0;
};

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

// ws->cost: Dijkstra from the goal cell (26-connected) until the tool cell is settled: every
// cell on its optimal path is settled by then, and every unsettled one is dearer than the
// tool's. A move costs its length × (1 + blocked_cost · depth²) of the cell it leaves.
// The moves come from a table (padded index offset, length √k·res: the same values as computed
// per move); the order of the moves of one cell does not change the search.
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
  // A blocked_cost so huge that the bands would leave the integers: the plain heap search.
  if (!(static_cast<double>(g.padded()) * 4.0 * (1.0 + blocked_cost) < 1e18)) {
    auto neighbours = [&](int idx, auto&& relax) {
      const double t = ws->blocked[static_cast<std::size_t>(idx)];
      const double f = 1.0 + blocked_cost * t * t;
      g.ForNeighbours(idx, [&](int next, int length2) {
        relax(next, std::sqrt(static_cast<double>(length2)) * g.res * f);
      });
    };
    internal::GridDijkstra(goal, static_cast<std::size_t>(g.padded()), &ws->cost, &ws->heap,
                           neighbours, [&](int idx) { return idx == tool; });
    return;
  }
  FillCost(g, &ws->cost);
  ws->settled.assign(static_cast<std::size_t>(g.padded()), 0);
  double* cost = ws->cost.data();
  std::uint8_t* settled = ws->settled.data();
  const float* blocked = ws->blocked.data();
  Bands bands(g.res, length[0] * (1.0 + blocked_cost), cost, ws);  // length[0]: the diagonal
  // Settles idx: relaxes its moves. A settled cell is never improved again (c + step >= c >=
  // its cost), nor the padding.
  auto settle = [&](int idx) {
    settled[idx] = 1;
    const double c = cost[idx];
    const double t = blocked[idx];
    const double f = 1.0 + blocked_cost * t * t;
    for (int j = 0; j < 26; ++j) {
      const int next = idx + offset[j];
      const double nc = c + length[j] * f;
      if (nc < cost[next]) {
        cost[next] = nc;
        bands.Push(next);
      }
    }
  };
  cost[goal] = 0.0;
  if (goal == tool) return;
  settle(goal);
  // The cells of a band do not reach each other, so their order does not matter, but for the
  // band of the tool: the heap order settles only the cells before it in (cost, index).
  std::vector<int>& band = ws->band;
  while (bands.Next(&band)) {
    const bool last = std::isfinite(cost[tool]) && bands.Band(cost[tool]) == bands.current();
    for (const int idx : band) {
      if (settled[idx]) continue;  // a repeated entry, or one its cost left for an earlier band
      if (last && !(cost[idx] < cost[tool] || (cost[idx] == cost[tool] && idx < tool))) continue;
      settle(idx);
    }
    if (last) return;
  }
}

// ws->path: the tool, then down the cost-to-go to the goal cell (which is the goal itself).
void Descend(const Grid3& g, const Eigen::Vector3d& tool, const Eigen::Vector3d& goal, int tool_idx,
             int goal_idx, ToolGuideWorkspace* ws) {
  ws->path.assign(1, tool);
  for (int at = tool_idx; at != goal_idx;) {
    int best = -1;
    double best_cost = ws->cost[at];
    g.ForNeighbours(at, [&](int next, int) {
      if (ws->cost[next] < best_cost) {
        best_cost = ws->cost[next];
        best = next;
      }
    });
    if (best < 0) break;
    at = best;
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
