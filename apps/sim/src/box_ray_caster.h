// First hits of rays on the world's boxes, through Embree (Debian libembree-dev). Private to
// apps/sim: no Embree type leaves box_ray_caster.cc.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/sim/world.h"

namespace spatialchain {

class BoxRayCaster {
 public:
  BoxRayCaster();
  ~BoxRayCaster();
  BoxRayCaster(const BoxRayCaster&) = delete;
  BoxRayCaster& operator=(const BoxRayCaster&) = delete;

  // Places the boxes at time t (12 triangles each). The scene is built again when the boxes
  // change and refitted when only time moves boxes with a velocity; otherwise nothing is done.
  void Update(const std::vector<WorldBox>& world, double t);
  // First hit along origin + s·direction (unit), 0 < s ≤ range: its distance and box index.
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double range,
            double* distance, int* box) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spatialchain
