// Sensors: the world → the point cloud of one tick (what the controller's Observation holds).
// A sensor sees the true world; the controller sees only its output.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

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
  virtual void Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config, double t,
                     SensorReading* out) = 0;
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
  std::vector<std::size_t> visible_;  // obstacles near enough this tick (kept across ticks)
};

// Where a ray sensor sits: body `body` of the robot (0 = base) and the sensor frame in it.
struct SensorMount {
  int body = 0;
  Eigen::Isometry3d in_body = Eigen::Isometry3d::Identity();
};
// The mount of the settings (link, origin; defaults as documented on SensorSettings). Throws
// std::invalid_argument for a link the robot does not have.
SensorMount ResolveSensorMount(const SensorSettings& settings, const RobotModel& robot);

class BoxRayCaster;  // apps/sim/src: Embree behind it

// A sensor that casts a fixed fan of rays (unit directions in the sensor frame) from a frame on
// the robot and returns each ray's first hit on the true boxes within `range` (so nearer boxes
// occlude farther ones), with Gaussian noise along the ray and random dropouts drawn from a
// std::mt19937 seeded with `settings.seed` (same seed and calls ⇒ same clouds). The robot's own
// links and the floor are not in the scene: the cloud holds obstacle surfaces only.
class RaySensor : public Sensor {
 public:
  ~RaySensor() override;
  void Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config, double t,
             SensorReading* out) override;
  const Eigen::Matrix3Xd& directions() const { return directions_; }
  const SensorMount& mount() const { return mount_; }
  // World pose of the sensor frame with the robot at `config`.
  Eigen::Isometry3d FramePose(const ChainConfiguration& config);

 protected:
  RaySensor(const SensorSettings& settings, const RobotModel& robot, Eigen::Matrix3Xd directions);

 private:
  const RobotModel& robot_;
  SensorSettings settings_;
  SensorMount mount_;
  Eigen::Matrix3Xd directions_;
  std::unique_ptr<BoxRayCaster> caster_;
  std::mt19937 rng_;
  std::vector<Eigen::Isometry3d> bodies_;
  PointCloud hits_ = PointCloud(3, 0);
};

// A scanner: rings of elevation −vertical_fov/2 … +vertical_fov/2 every vertical_resolution,
// azimuths across horizontal_fov every horizontal_resolution (a full turn without repeating
// the seam ray).
class LidarSensor final : public RaySensor {
 public:
  LidarSensor(const SensorSettings& settings, const RobotModel& robot);
  static Eigen::Matrix3Xd Directions(const SensorSettings& settings);
};

// A pinhole depth camera: width × height pixels, horizontal field of view camera_fov, square
// pixels, optical axis +x of the sensor frame (image right = −y, image down = −z); one ray through
// each pixel centre, its hit returned as a point (noise along the ray).
class DepthCameraSensor final : public RaySensor {
 public:
  DepthCameraSensor(const SensorSettings& settings, const RobotModel& robot);
  static Eigen::Matrix3Xd Directions(const SensorSettings& settings);
};

// Largest gap between the hits of neighbouring rays on a surface facing the sensor at
// `distance` (lidar: the coarser angular step; camera: one pixel); the ideal sensor: 0. Tell the
// controller `perception.resolution` ≥ this at the distance where obstacles meet the robot.
double RayPointSpacing(const SensorSettings& settings, double distance);

// The sensor of the settings (ideal: radius / resolution of the perception settings).
// Throws std::invalid_argument for invalid settings or an unknown link.
std::unique_ptr<Sensor> MakeSensor(const SensorSettings& settings, const RobotModel& robot,
                                   double radius, double resolution);

}  // namespace spatialchain
