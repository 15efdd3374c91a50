// Walking along the guides' plans (internal to apps/src).
#pragma once

#include <vector>

namespace spatialchain::internal {

// The point `distance` along the polyline from its first vertex (its last vertex when the
// polyline is shorter). Vec: a fixed-size Eigen vector.
template <class Vec>
Vec PointAlong(const std::vector<Vec>& path, double distance) {
  if (path.empty()) return Vec::Zero();
  double walked = 0.0;
  Vec last = path.front();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - last).norm();
    if (walked + seg >= distance && seg > 0.0)
      return last + (distance - walked) / seg * (path[i] - last);
    walked += seg;
    last = path[i];
  }
  return last;
}

}  // namespace spatialchain::internal
