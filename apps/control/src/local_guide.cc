#include "spatialchain/control/local_guide.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "polyline.h"

namespace spatialchain {

bool LocalGuideOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "local guide: " + m;
    return false;
  };
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return fail("resolution must be > 0");
  if (!(radius > resolution) || !std::isfinite(radius)) return fail("radius must exceed the resolution");
  if (radius / resolution > 500.0) return fail("radius / resolution must be <= 500");
  if (!(low_half_width >= 0.0) || !(high_half_width >= 0.0)) return fail("half-widths must be >= 0");
  if (!(blocked_cost >= 0.0)) return fail("blocked_cost must be >= 0");
  if (!(switch_factor >= 1.0) || !(switch_slack >= 0.0)) {
    return fail("switch_factor must be >= 1 and switch_slack >= 0");
  }
  if (dwell_calls < 0 || !(dwell_factor >= 1.0) || !(dwell_slack >= 0.0)) {
    return fail("dwell_calls must be >= 0, dwell_factor >= 1 and dwell_slack >= 0");
  }
  return true;
}

LocalGuideResult PlanLocalGuide(const PointCloud& cloud, const Eigen::Vector2d& base,
                                const Eigen::Vector2d& goal, double lookahead,
                                const LocalGuideOptions& o, LocalGuideWorkspace* ws) {
  LocalGuideResult out;
  out.carrot = goal;
  const double res = o.resolution;
  const int half = static_cast<int>(std::ceil(o.radius / res));
  const int n = 2 * half + 1;
  // World-aligned cells (origin on a multiple of res): a grid that moved with the base would
  // rasterise the same obstacles differently at every sub-cell base position, and the plan
  // would flip between routes from one tick to the next.
  const Eigen::Vector2d origin =
      ((base / res).array().round() - static_cast<double>(half)).matrix() * res;  // cell 0 centre
  auto cell_of = [&](const Eigen::Vector2d& p, int* ix, int* iy) {
    *ix = std::clamp(static_cast<int>(std::lround((p.x() - origin.x()) / res)), 0, n - 1);
    *iy = std::clamp(static_cast<int>(std::lround((p.y() - origin.y()) / res)), 0, n - 1);
  };
  auto centre = [&](int ix, int iy) { return Eigen::Vector2d(origin.x() + ix * res, origin.y() + iy * res); };

  // Bin the points into cells first (the cloud samples surfaces finer than the grid), keeping
  // the widest inflation each cell needs, then inflate each occupied cell once.
  const std::size_t cells = static_cast<std::size_t>(n) * n;
  ws->blocked.assign(cells, 0.0f);
  ws->cost.assign(cells, 0.0);  // here: inflation radius per occupied cell
  for (int i = 0; i < cloud.cols(); ++i) {
    const double z = cloud(2, i);
    if (z > o.high_top) continue;
    const double w = z <= o.low_top ? o.low_half_width : o.high_half_width;
    int cx = 0, cy = 0;
    cell_of(cloud.col(i).head<2>(), &cx, &cy);
    double& slot = ws->cost[static_cast<std::size_t>(cy) * n + cx];
    slot = std::max(slot, w + 0.5 * std::sqrt(2.0) * res);  // the point anywhere in its cell
  }
  // Depth into the inflation, 0 at its rim to 1 at the point: a smooth penalty, so that a base
  // standing inside the (conservative) inflation is not pushed back out the way it came by a
  // cliff in the cost. Per inflation radius (two per tick) the cell offsets and their depths
  // are computed once and kept in the workspace.
  auto stencil = [&](double w) -> const std::vector<LocalGuideWorkspace::StencilCell>& {
    // Keyed by the radius in cells (the stencil's own unit).
    const double key = w / res;
    for (const auto& [radius, cells] : ws->stencils) {
      if (radius == key) return cells;
    }
    if (ws->stencils.size() > 8) ws->stencils.clear();  // options changed between calls
    std::vector<LocalGuideWorkspace::StencilCell> cells;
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
  };
  for (int cy = 0; cy < n; ++cy) {
    for (int cx = 0; cx < n; ++cx) {
      const double w = ws->cost[static_cast<std::size_t>(cy) * n + cx];
      if (w <= 0.0) continue;
      for (const LocalGuideWorkspace::StencilCell& c : stencil(w)) {
        const int x = cx + c.dx, y = cy + c.dy;
        if (x < 0 || y < 0 || x >= n || y >= n) continue;
        float& depth = ws->blocked[static_cast<std::size_t>(y) * n + x];
        depth = std::max(depth, c.depth);
      }
    }
  }

  // Dijkstra from the goal cell (8-connected); cost of a move = its length × (1 + blocked_cost ·
  // depth²) of the cell it enters. It stops once the base cell and the previous plan's end
  // cell are settled: the descents below only step to cells cheaper than where they are, all
  // of which are settled by then (every unsettled cell costs at least the last settled one),
  // so the plan is the one a search over the whole grid gives.
  int gx = 0, gy = 0, bx = 0, by = 0;
  cell_of(goal, &gx, &gy);
  cell_of(base, &bx, &by);
  int prev_end = -1;
  if (ws->previous.size() >= 2) {
    int ex = 0, ey = 0;
    cell_of(ws->previous.back(), &ex, &ey);
    prev_end = ey * n + ex;
  }
  int pending = prev_end >= 0 && prev_end != by * n + bx ? 2 : 1;
  const double inf = std::numeric_limits<double>::infinity();
  ws->cost.assign(static_cast<std::size_t>(n) * n, inf);
  ws->heap.clear();
  const int goal_idx = gy * n + gx;
  ws->cost[goal_idx] = 0.0;
  ws->heap.emplace_back(0.0, goal_idx);
  const auto greater = std::greater<std::pair<double, int>>();
  const int ddx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, ddy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!ws->heap.empty()) {
    std::pop_heap(ws->heap.begin(), ws->heap.end(), greater);
    const auto [c, idx] = ws->heap.back();
    ws->heap.pop_back();
    if (c > ws->cost[idx]) continue;
    if ((idx == by * n + bx || idx == prev_end) && --pending == 0) break;
    const int x = idx % n, y = idx / n;
    for (int k = 0; k < 8; ++k) {
      const int nx = x + ddx[k], ny = y + ddy[k];
      if (nx < 0 || ny < 0 || nx >= n || ny >= n) continue;
      const int nidx = ny * n + nx;
      const double step = (k < 4 ? 1.0 : std::sqrt(2.0)) * res;
      const double factor = 1.0 + o.blocked_cost * ws->blocked[idx] * ws->blocked[idx];
      const double nc = c + step * factor;
      if (nc < ws->cost[nidx]) {
        ws->cost[nidx] = nc;
        ws->heap.emplace_back(nc, nidx);
        std::push_heap(ws->heap.begin(), ws->heap.end(), greater);
      }
    }
  }
  int idx = by * n + bx;
  if (!std::isfinite(ws->cost[idx])) {
    ws->calls_since_switch = std::min(ws->calls_since_switch + 1, 1 << 20);
    return out;
  }
  out.ok = true;
  out.cost_to_go = ws->cost[idx];
  out.start_blocked = ws->blocked[idx] > 0.0f;
  // Down the cost-to-go from a cell to the goal, appending cell centres.
  auto descend = [&](int from, std::vector<Eigen::Vector2d>* path) {
    int at = from;
    while (at != goal_idx) {
      const int x = at % n, y = at / n;
      int best = -1;
      double best_cost = ws->cost[at];
      for (int k = 0; k < 8; ++k) {
        const int nx = x + ddx[k], ny = y + ddy[k];
        if (nx < 0 || ny < 0 || nx >= n || ny >= n) continue;
        const int nidx = ny * n + nx;
        if (ws->cost[nidx] < best_cost) {
          best_cost = ws->cost[nidx];
          best = nidx;
        }
      }
      if (best < 0) break;
      at = best;
      path->push_back(centre(at % n, at / n));
    }
  };
  // The new plan.
  ws->path.clear();
  ws->path.push_back(base);
  descend(idx, &ws->path);
  // Cost of following the previous plan from the base: to its nearest vertex, then along it,
  // then the new cost-to-go from its end (it was planned towards an older goal).
  auto weight = [&](const Eigen::Vector2d& p) {
    int x = 0, y = 0;
    cell_of(p, &x, &y);
    const double depth = ws->blocked[static_cast<std::size_t>(y) * n + x];
    return 1.0 + o.blocked_cost * depth * depth;
  };
  if (ws->previous.size() >= 2) {
    std::size_t near = 0;
    for (std::size_t i = 1; i < ws->previous.size(); ++i) {
      if ((ws->previous[i] - base).squaredNorm() < (ws->previous[near] - base).squaredNorm()) near = i;
    }
    double c = (ws->previous[near] - base).norm() * weight(ws->previous[near]);
    for (std::size_t i = near + 1; i < ws->previous.size(); ++i) {
      c += (ws->previous[i] - ws->previous[i - 1]).norm() * weight(ws->previous[i]);
    }
    int ex = 0, ey = 0;
    cell_of(ws->previous.back(), &ex, &ey);
    c += ws->cost[static_cast<std::size_t>(ey) * n + ex];
    const bool dwelling = ws->calls_since_switch < o.dwell_calls;
    const double factor = dwelling ? o.dwell_factor : o.switch_factor;
    const double slack = dwelling ? o.dwell_slack : o.switch_slack;
    if (std::isfinite(c) && c <= factor * out.cost_to_go + slack) {
      // Follow it on, extended from its end to the present goal.
      ws->path.assign(1, base);
      ws->path.insert(ws->path.end(), ws->previous.begin() + static_cast<std::ptrdiff_t>(near),
                      ws->previous.end());
      descend(ey * n + ex, &ws->path);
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
