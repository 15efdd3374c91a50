#include "spatialchain/control/local_guide.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "grid_dijkstra.h"
#include "polyline.h"

namespace spatialchain {

bool LocalGuideOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "local guide: " + m;
    return false;
  };
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return fail("resolution must be > 0");
  if (!(radius > resolution) || !std::isfinite(radius))
    return fail("radius must exceed the resolution");
  if (radius / resolution > 500.0) return fail("radius / resolution must be <= 500");
  if (!(low_half_width >= 0.0) || !(high_half_width >= 0.0))
    return fail("half-widths must be >= 0");
  if (!(blocked_cost >= 0.0)) return fail("blocked_cost must be >= 0");
  if (!(switch_factor >= 1.0) || !(switch_slack >= 0.0)) {
    return fail("switch_factor must be >= 1 and switch_slack >= 0");
  }
  if (dwell_calls < 0 || !(dwell_factor >= 1.0) || !(dwell_slack >= 0.0)) {
    return fail("dwell_calls must be >= 0, dwell_factor >= 1 and dwell_slack >= 0");
  }
  return true;
}

namespace {

using StencilCells = std::vector<LocalGuideWorkspace::StencilCell>;
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// The square grid of one call: n × n world-aligned cells about the base. World-aligned (origin
// on a multiple of res): a grid that moved with the base would rasterise the same obstacles
// differently at every sub-cell base position, and the plan would flip between routes from
// one tick to the next.
struct Grid {
  double res = 0.0;
  int n = 0;
  Eigen::Vector2d origin;  // centre of cell 0

  Grid(const Eigen::Vector2d& base, const LocalGuideOptions& o) : res(o.resolution) {
    const int half = static_cast<int>(std::ceil(o.radius / res));
    n = 2 * half + 1;
    origin = ((base / res).array().round() - static_cast<double>(half)).matrix() * res;
  }
  int IndexOf(const Eigen::Vector2d& p) const {  // clamped into the grid
    const int ix = std::clamp(static_cast<int>(std::lround((p.x() - origin.x()) / res)), 0, n - 1);
    const int iy = std::clamp(static_cast<int>(std::lround((p.y() - origin.y()) / res)), 0, n - 1);
    return iy * n + ix;
  }
  Eigen::Vector2d Centre(int idx) const {
    return Eigen::Vector2d(origin.x() + (idx % n) * res, origin.y() + (idx / n) * res);
  }
  std::size_t cells() const { return static_cast<std::size_t>(n) * n; }
  // The 8-neighbour k of idx, or -1 outside the grid.
  int Neighbour(int idx, int k) const {
    const int x = idx % n + kDx[k], y = idx / n + kDy[k];
    return x < 0 || y < 0 || x >= n || y >= n ? -1 : y * n + x;
  }
};

// The cells within radius w (metres) and their depth, 0 at the rim to 1 at the centre; kept
// in the workspace per radius in cells (two radii per tick).
const StencilCells& Stencil(double w, double res, LocalGuideWorkspace* ws) {
  const double key = w / res;
  for (const auto& [radius, cells] : ws->stencils) {
    if (radius == key) return cells;
  }
  if (ws->stencils.size() > 8) ws->stencils.clear();  // options changed between calls
  StencilCells cells;
  const int r = static_cast<int>(std::ceil(w / res));
  const double w2 = (w / res) * (w / res);
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const double d2 = dx * dx + dy * dy;
      if (d2 > w2) continue;
      cells.push_back({dx, dy, static_cast<float>(1.0 - std::sqrt(d2 / w2))});
    }
  }
  ws->stencils.emplace_back(key, std::move(cells));
  return ws->stencils.back().second;
}

// ws->blocked: depth into the inflation of the obstacles, 0 at its rim to 1 at the point — a
// smooth penalty, so that a base standing inside the (conservative) inflation is not pushed
// back out the way it came by a cliff in the cost. The points are binned into cells first (the
// cloud samples surfaces finer than the grid), keeping the widest inflation each cell needs,
// then each occupied cell is inflated once.
void Rasterise(const Eigen::Ref<const PointCloud>& cloud, const Grid& g, const LocalGuideOptions& o,
               LocalGuideWorkspace* ws) {
  ws->blocked.assign(g.cells(), 0.0f);
  ws->cost.assign(g.cells(), 0.0);  // here: inflation radius per occupied cell
  for (int i = 0; i < cloud.cols(); ++i) {
    const double z = cloud(2, i);
    if (z > o.high_top) continue;
    const double w = z <= o.low_top ? o.low_half_width : o.high_half_width;
    double& slot = ws->cost[g.IndexOf(cloud.col(i).head<2>())];
    slot = std::max(slot, w + 0.5 * std::sqrt(2.0) * g.res);  // the point anywhere in its cell
  }
  for (int cy = 0; cy < g.n; ++cy) {
    for (int cx = 0; cx < g.n; ++cx) {
      const double w = ws->cost[static_cast<std::size_t>(cy) * g.n + cx];
      if (w <= 0.0) continue;
      for (const LocalGuideWorkspace::StencilCell& c : Stencil(w, g.res, ws)) {
        const int x = cx + c.dx, y = cy + c.dy;
        if (x < 0 || y < 0 || x >= g.n || y >= g.n) continue;
        float& depth = ws->blocked[static_cast<std::size_t>(y) * g.n + x];
        depth = std::max(depth, c.depth);
      }
    }
  }
}

// ws->cost: Dijkstra from the goal cell (8-connected); cost of a move = its length × (1 +
// blocked_cost · depth²) of the cell it leaves (the one being expanded). It stops once the base
// cell and `prev_end` are settled: the descents only step to cells cheaper than where they are, all
// of which are settled by then (every unsettled cell costs at least the last settled one), so the
// plan is the one a search over the whole grid gives.
void CostToGo(const Grid& g, int goal, int base, int prev_end, const LocalGuideOptions& o,
              LocalGuideWorkspace* ws) {
  int pending = prev_end >= 0 && prev_end != base ? 2 : 1;
  auto neighbours = [&](int idx, auto&& relax) {
    const double factor = 1.0 + o.blocked_cost * ws->blocked[idx] * ws->blocked[idx];
    for (int k = 0; k < 8; ++k) {
      const int next = g.Neighbour(idx, k);
      if (next >= 0) relax(next, (k < 4 ? 1.0 : std::sqrt(2.0)) * g.res * factor);
    }
  };
  auto settled = [&](int idx) { return (idx == base || idx == prev_end) && --pending == 0; };
  internal::GridDijkstra(goal, g.cells(), &ws->cost, &ws->heap, neighbours, settled);
}

// Down the cost-to-go from a cell to the goal, appending cell centres.
void Descend(const Grid& g, int from, int goal, const LocalGuideWorkspace& ws,
             std::vector<Eigen::Vector2d>* path) {
  int at = from;
  while (at != goal) {
    int best = -1;
    double best_cost = ws.cost[at];
    for (int k = 0; k < 8; ++k) {
      const int next = g.Neighbour(at, k);
      if (next >= 0 && ws.cost[next] < best_cost) {
        best_cost = ws.cost[next];
        best = next;
      }
    }
    if (best < 0) break;
    at = best;
    path->push_back(g.Centre(at));
  }
}

// Cost of following the previous plan from the base: to its nearest vertex (`*near`), then
// along it, then the new cost-to-go from its end (it was planned towards an older goal).
double PreviousPlanCost(const Grid& g, const Eigen::Vector2d& base, const LocalGuideOptions& o,
                        const LocalGuideWorkspace& ws, std::size_t* near) {
  auto weight = [&](const Eigen::Vector2d& p) {
    const double depth = ws.blocked[g.IndexOf(p)];
    return 1.0 + o.blocked_cost * depth * depth;
  };
  const auto& prev = ws.previous;
  *near = 0;
  for (std::size_t i = 1; i < prev.size(); ++i) {
    if ((prev[i] - base).squaredNorm() < (prev[*near] - base).squaredNorm()) *near = i;
  }
  double c = (prev[*near] - base).norm() * weight(prev[*near]);
  for (std::size_t i = *near + 1; i < prev.size(); ++i) {
    c += (prev[i] - prev[i - 1]).norm() * weight(prev[i]);
  }
  return c + ws.cost[g.IndexOf(prev.back())];
}

}  // namespace

LocalGuideResult PlanLocalGuide(const Eigen::Ref<const PointCloud>& cloud,
                                const Eigen::Vector2d& base, const Eigen::Vector2d& goal,
                                double lookahead, const LocalGuideOptions& o,
                                LocalGuideWorkspace* ws) {
  LocalGuideResult out;
  out.carrot = goal;
  const Grid g(base, o);
  Rasterise(cloud, g, o, ws);
  const int goal_idx = g.IndexOf(goal), base_idx = g.IndexOf(base);
  const bool has_previous = ws->previous.size() >= 2;
  const int prev_end = has_previous ? g.IndexOf(ws->previous.back()) : -1;
  CostToGo(g, goal_idx, base_idx, prev_end, o, ws);
  if (!std::isfinite(ws->cost[base_idx])) {
    ws->calls_since_switch = std::min(ws->calls_since_switch + 1, 1 << 20);
    return out;
  }
  out.ok = true;
  out.cost_to_go = ws->cost[base_idx];
  out.start_blocked = ws->blocked[base_idx] > 0.0f;
  ws->path.assign(1, base);  // the new plan
  Descend(g, base_idx, goal_idx, *ws, &ws->path);
  if (has_previous) {
    std::size_t near = 0;
    const double c = PreviousPlanCost(g, base, o, *ws, &near);
    const bool dwelling = ws->calls_since_switch < o.dwell_calls;
    const double factor = dwelling ? o.dwell_factor : o.switch_factor;
    const double slack = dwelling ? o.dwell_slack : o.switch_slack;
    if (std::isfinite(c) && c <= factor * out.cost_to_go + slack) {
      // Follow it on, extended from its end to the present goal.
      ws->path.assign(1, base);
      ws->path.insert(ws->path.end(), ws->previous.begin() + static_cast<std::ptrdiff_t>(near),
                      ws->previous.end());
      Descend(g, prev_end, goal_idx, *ws, &ws->path);
      out.kept_previous = true;
    } else {
      out.switched = true;
    }
  }
  ws->calls_since_switch = out.switched ? 0 : std::min(ws->calls_since_switch + 1, 1 << 20);
  // Kept without its first vertex (this tick's base), which the next tick would walk back to.
  ws->previous.assign(ws->path.begin() + (ws->path.size() > 1 ? 1 : 0), ws->path.end());
  out.carrot = internal::PointAlong(ws->path, lookahead);  // `lookahead` metres along the plan
  return out;
}

}  // namespace spatialchain
