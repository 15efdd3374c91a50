// Dijkstra over the cells of a guide grid (private to the local and tool guides).
#pragma once

#include <algorithm>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace spatialchain {
namespace internal {

// Cost-to-go from `source` into `cost` (size `cells`, infinity where unreached), with `heap` as
// scratch. `stop(idx)` is asked once per settled cell; true ends the search there.
// `neighbours(idx, relax)` calls relax(next, step) for every move out of idx.
template <typename Neighbours, typename Stop>
void GridDijkstra(int source, std::size_t cells, std::vector<double>* cost,
                  std::vector<std::pair<double, int>>* heap, Neighbours&& neighbours, Stop&& stop) {
  cost->assign(cells, std::numeric_limits<double>::infinity());
  heap->clear();
  (*cost)[source] = 0.0;
  heap->emplace_back(0.0, source);
  const auto greater = std::greater<std::pair<double, int>>();
  while (!heap->empty()) {
    std::pop_heap(heap->begin(), heap->end(), greater);
    const auto [c, idx] = heap->back();
    heap->pop_back();
    if (c > (*cost)[idx]) continue;
    if (stop(idx)) break;
    neighbours(idx, [&, c = c](int next, double step) {
      const double nc = c + step;
      if (nc < (*cost)[next]) {
        (*cost)[next] = nc;
        heap->emplace_back(nc, next);
        std::push_heap(heap->begin(), heap->end(), greater);
      }
    });
  }
}

}  // namespace internal
}  // namespace spatialchain
