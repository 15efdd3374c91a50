#include "spatialchain/control/obstacle_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spatialchain {
namespace {

// Cell key: ix in the high 32 bits, iy in the low ones (unsigned shift: a negative ix shifted
// left is undefined behaviour before C++20).
std::int64_t Key(std::int64_t ix, std::int64_t iy) {
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(ix) << 32) ^
                                   (static_cast<std::uint64_t>(iy) & 0xffffffffu));
}

int Find(std::vector<int>* parent, int i) {
  while ((*parent)[i] != i) {
    (*parent)[i] = (*parent)[(*parent)[i]];
    i = (*parent)[i];
  }
  return i;
}

}  // namespace

bool ObstacleTrackerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = "obstacle tracker: " + m;
    return false;
  };
  if (!(cell > 0.0) || !std::isfinite(cell)) return fail("cell must be > 0");
  if (!(max_speed > 0.0) || !std::isfinite(max_speed)) return fail("max_speed must be > 0");
  if (!(size_change >= 0.0)) return fail("size_change must be >= 0");
  if (!(smoothing > 0.0 && smoothing <= 1.0)) return fail("smoothing must be in (0, 1]");
  if (min_age < 1) return fail("min_age must be >= 1");
  if (!(min_speed >= 0.0)) return fail("min_speed must be >= 0");
  return true;
}

bool TrackedObstacle::moving(const ObstacleTrackerOptions& o) const {
  return !clipped && age >= o.min_age && velocity.norm() >= o.min_speed;
}

ObstacleTracker::ObstacleTracker(ObstacleTrackerOptions options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
}

void ObstacleTracker::Reset() {
  current_.clear();
  previous_.clear();
  has_previous_ = false;
}

void ObstacleTracker::Update(double time, const PointCloud& cloud, const Eigen::Vector3d& origin,
                             double radius) {
  std::swap(previous_, current_);
  Cluster(cloud, origin, radius);
  const double dt = time - last_time_;
  if (has_previous_ && dt > 0.0) Match(dt);
  last_time_ = time;
  has_previous_ = true;
}

// Union-find over the occupied floor cells (8-connected); one obstacle per component.
void ObstacleTracker::Cluster(const PointCloud& cloud, const Eigen::Vector3d& origin,
                              double radius) {
  const double c = options_.cell;
  cell_label_.clear();
  parent_.clear();
  point_cell_.resize(static_cast<std::size_t>(cloud.cols()));
  std::vector<std::int64_t>& point_cell = point_cell_;
  for (int i = 0; i < cloud.cols(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(cloud(0, i) / c));
    const auto iy = static_cast<std::int64_t>(std::floor(cloud(1, i) / c));
    point_cell[i] = Key(ix, iy);
    if (cell_label_.emplace(point_cell[i], static_cast<int>(parent_.size())).second) {
      parent_.push_back(static_cast<int>(parent_.size()));
    }
  }
  for (const auto& [key, label] : cell_label_) {
    const std::int64_t ix = key >> 32, iy = static_cast<std::int32_t>(key & 0xffffffff);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = cell_label_.find(Key(ix + dx, iy + dy));
        if (it == cell_label_.end()) continue;
        const int a = Find(&parent_, label), b = Find(&parent_, it->second);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  std::unordered_map<int, int>& index = root_obstacle_;  // root label → obstacle
  index.clear();
  current_.clear();
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < cloud.cols(); ++i) {
    const int root = Find(&parent_, cell_label_[point_cell[i]]);
    auto [it, added] = index.emplace(root, static_cast<int>(current_.size()));
    if (added) {
      TrackedObstacle o;
      o.lo = Eigen::Vector2d::Constant(inf);
      o.hi = Eigen::Vector2d::Constant(-inf);
      o.z_lo = inf;
      o.z_hi = -inf;
      current_.push_back(o);
    }
    TrackedObstacle& o = current_[it->second];
    const Eigen::Vector3d p = cloud.col(i);
    o.lo = o.lo.cwiseMin(p.head<2>());
    o.hi = o.hi.cwiseMax(p.head<2>());
    o.z_lo = std::min(o.z_lo, p.z());
    o.z_hi = std::max(o.z_hi, p.z());
    if ((p - origin).norm() > radius - 2.0 * c) o.clipped = true;
  }
}

// Each obstacle takes the nearest previous one within the gates (centre moved at most
// max_speed · dt + one cell, extents changed at most size_change); unmatched ones start anew.
void ObstacleTracker::Match(double dt) {
  const double reach = options_.max_speed * dt + options_.cell;
  for (TrackedObstacle& o : current_) {
    const TrackedObstacle* best = nullptr;
    double best_d = reach;
    for (const TrackedObstacle& p : previous_) {
      const double d = (o.centre() - p.centre()).norm();
      const Eigen::Vector2d grow = (o.hi - o.lo) - (p.hi - p.lo);
      if (d > best_d || grow.cwiseAbs().maxCoeff() > options_.size_change) continue;
      best_d = d;
      best = &p;
    }
    if (!best) continue;
    o.age = best->age + 1;
    if (o.clipped || best->clipped) {
      o.velocity = best->velocity;  // a footprint cut by perception moves with the cut
      continue;
    }
    const Eigen::Vector2d measured = (o.centre() - best->centre()) / dt;
    o.velocity = best->velocity + options_.smoothing * (measured - best->velocity);
  }
}

}  // namespace spatialchain
