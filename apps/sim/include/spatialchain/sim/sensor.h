// Sensors: the world → the point cloud of one tick (what the controller's Observation holds).
// A sensor sees the true world; the controller sees only its output.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/regions/point_cloud.h"
#include "spatialchain/sim/sensor_settings.h"
#include "spatialchain/sim/world.h"

namespace spatialchain {

struct SensorReading {
  PointCloud cloud = PointCloud(3, 0);
  std::vector<Eigen::Vector3d> origins;
};

class Sensor {
 public:
  virtual ~Sensor();
  // The reading at time t with the robot at `config` (the true configuration).
  virtual void Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config,
                     double t, SensorReading* out) = 0;
};

// Surface samples of every obstacle at `resolution`, kept where they lie inside the sphere of
// `radius` about the base (x, y, base height): the perception of the paper's simulations.
// Samples are made once per obstacle and moved with it.
class IdealSensor final : public Sensor {
 public:
  IdealSensor(const RobotModel& robot, double radius, double resolution);
  void Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config, double t,
             SensorReading* out) override;

 private:
  const RobotModel& robot_;
  double radius_, resolution_;
  const std::vector<WorldBox>* sampled_for_ = nullptr;
  std::vector<PointCloud> samples_;
};

// The sensor of the settings (ideal: radius / resolution of the perception settings).
// Throws std::invalid_argument for invalid settings or a kind not built here.
std::unique_ptr<Sensor> MakeSensor(const SensorSettings& settings, const RobotModel& robot,
                                   double radius, double resolution);

}  // namespace spatialchain
