// SpatialChainController's perception: the tracked obstacles, the cloud memory and the k-d tree
// the regions are built in.
#include <functional>

#include "spatial_chain_impl.h"

namespace spatialchain {

void SpatialChainController::Impl::UpdatePerception(const Observation& obs) {
  if (perception.track_obstacles) {
    const Eigen::Vector3d origin = obs.sensor_origins.empty()
                                       ? Eigen::Vector3d(obs.measured.x, obs.measured.y, 0.0)
                                       : obs.sensor_origins.front();
    obstacles.Update(obs.time, obs.cloud, origin, perception.radius);
  }
  tree.Rebuild(Perceive(obs));
}

// A point of a tracked moving obstacle (footprint grown by a guide cell): not remembered.
bool SpatialChainController::Impl::OnMovingObstacle(const Eigen::Vector3d& p) const {
  const double grow = settings.guide_resolution;
  for (const TrackedObstacle& o : obstacles.obstacles()) {
    if (!o.moving(obstacles.options())) continue;
    if ((p.head<2>().array() >= o.lo.array() - grow).all() &&
        (p.head<2>().array() <= o.hi.array() + grow).all()) {
      return true;
    }
  }
  return false;
}

const PointCloud& SpatialChainController::Impl::Perceive(const Observation& obs) {
  if (perception.memory <= 0.0) return obs.cloud;
  std::function<bool(const Eigen::Vector3d&)> moving;
  if (perception.track_obstacles)
    moving = [this](const Eigen::Vector3d& p) { return OnMovingObstacle(p); };
  memory.Update(obs.time, obs.cloud, Eigen::Vector2d(obs.measured.x, obs.measured.y),
                perception.radius, moving, &remembered_cloud);
  return remembered_cloud;
}

}  // namespace spatialchain
