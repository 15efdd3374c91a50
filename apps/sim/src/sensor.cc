#include "spatialchain/sim/sensor.h"
#include "spatialchain/sim/limits.h"

#include <cmath>
#include <stdexcept>

#include "spatialchain/regions/obstacle_box.h"

namespace spatialchain {

const char* ToString(SensorKind kind) {
  switch (kind) {
    case SensorKind::kIdeal:
      return "ideal";
    case SensorKind::kLidar:
      return "lidar";
    case SensorKind::kDepthCamera:
      return "depth_camera";
  }
  return "?";
}

SensorKind ParseSensorKind(const std::string& name) {
  if (name == "ideal") return SensorKind::kIdeal;
  if (name == "lidar") return SensorKind::kLidar;
  if (name == "depth_camera") return SensorKind::kDepthCamera;
  throw std::invalid_argument("unknown sensor '" + name + "' (known: ideal, lidar, depth_camera)");
}

bool SensorSettings::IsValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(range > 0.0) || !std::isfinite(range)) return fail("range must be finite and > 0");
  if (!(range_noise >= 0.0) || !std::isfinite(range_noise))
    return fail("range_noise must be finite and >= 0");
  if (!(dropout >= 0.0 && dropout < 1.0)) return fail("dropout must be in [0, 1)");
  if (!(horizontal_fov > 0.0) || !(vertical_fov >= 0.0) || !(horizontal_resolution > 0.0) ||
      !(vertical_resolution > 0.0))
    return fail("lidar fields of view and resolutions must be > 0");
  constexpr double kPi = 3.14159265358979323846;
  if (horizontal_fov > 2.0 * kPi + 1e-9 || vertical_fov > kPi)
    return fail("lidar fields of view: expected horizontal <= 2π and vertical <= π, got " +
                std::to_string(horizontal_fov) + " and " + std::to_string(vertical_fov));
  if (kind == SensorKind::kLidar &&
      (horizontal_fov / horizontal_resolution + 1.0) * (vertical_fov / vertical_resolution + 1.0) >
          kMaxSensorRays)
    return fail("lidar: more than 4e6 rays per scan (kMaxSensorRays; coarser resolutions)");
  if (width < 1 || height < 1 || width * static_cast<double>(height) > kMaxSensorRays)
    return fail("camera width × height must be in [1, 4e6] (kMaxSensorRays)");
  if (!(camera_fov > 0.0 && camera_fov < 3.1)) return fail("camera_fov must be in (0, 3.1) rad");
  return true;
}

Sensor::~Sensor() = default;

IdealSensor::IdealSensor(const RobotModel& robot, double radius, double resolution)
    : robot_(robot), radius_(radius), resolution_(resolution) {}

void IdealSensor::Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config,
                        double t, SensorReading* out) {
  if (sampled_for_ != &world || samples_.size() != world.size()) {
    samples_.clear();
    for (const WorldBox& b : world) {
      ObstacleBox ob;
      ob.center = b.center;
      ob.half_extents = b.half_extents;
      ob.yaw = b.yaw;
      PointCloud pc(3, 0);
      SampleBoxSurface(ob, resolution_, &pc);
      samples_.push_back(std::move(pc));
    }
    sampled_for_ = &world;
  }
  const Eigen::Vector3d sensor(config.x, config.y, robot_.base_height);
  Eigen::Index count = 0;
  visible_.clear();
  for (std::size_t i = 0; i < world.size(); ++i) {
    const double d = (world[i].CenterAt(t) - sensor).norm() - world[i].half_extents.norm();
    if (d > radius_) continue;
    visible_.push_back(i);
    count += samples_[i].cols();
  }
  out->cloud.resize(3, count);
  Eigen::Index col = 0;
  for (const std::size_t i : visible_) {
    const Eigen::Vector3d shift = t * world[i].velocity;
    for (Eigen::Index c = 0; c < samples_[i].cols(); ++c) {
      const Eigen::Vector3d p = samples_[i].col(c) + shift;
      if ((p - sensor).norm() <= radius_) out->cloud.col(col++) = p;
    }
  }
  out->cloud.conservativeResize(3, col);
  out->origins.assign(1, sensor);
}

std::unique_ptr<Sensor> MakeSensor(const SensorSettings& settings, const RobotModel& robot,
                                   double radius, double resolution) {
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument("perception.sensor: " + why);
  switch (settings.kind) {
    case SensorKind::kIdeal:
      return std::make_unique<IdealSensor>(robot, radius, resolution);
    case SensorKind::kLidar:
      return std::make_unique<LidarSensor>(settings, robot);
    case SensorKind::kDepthCamera:
      return std::make_unique<DepthCameraSensor>(settings, robot);
  }
  throw std::invalid_argument(std::string("perception.sensor: unknown kind ") +
                              std::to_string(static_cast<int>(settings.kind)));
}

}  // namespace spatialchain
