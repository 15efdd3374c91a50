// Ray sensors (lidar, depth camera): a fan of rays from a frame on the robot, first hits on the
// true boxes through BoxRayCaster (Embree).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "box_ray_caster.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/sim/sensor.h"

namespace spatialchain {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

Eigen::Matrix3d RotationRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .matrix();
}

// Top centre of the body-frame bounding box of the base link's shapes (all base-body shapes if
// the base link has none; the frame origin if the body has no shapes at all).
Eigen::Vector3d BaseTopCentre(const RobotModel& robot) {
  const std::vector<PlacedShape>& shapes = robot.bodies.front().shapes;
  const bool any_own = std::any_of(shapes.begin(), shapes.end(),
                                   [&](const PlacedShape& s) { return s.link == robot.root_link; });
  Eigen::AlignedBox3d box;
  for (const PlacedShape& s : shapes) {
    if (any_own && s.link != robot.root_link) continue;
    const Eigen::AlignedBox3d local = s.shape.BoundingBox();
    for (int k = 0; k < 8; ++k) {
      box.extend(s.origin * local.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
    }
  }
  if (box.isEmpty()) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(box.center().x(), box.center().y(), box.max().z());
}

// `count` angles spread over `fov` centred on 0: a full turn has no repeated seam ray.
std::vector<double> Angles(double fov, double resolution, bool full_turn) {
  std::vector<double> a;
  if (full_turn) {
    const int n = std::max(1, static_cast<int>(std::lround(kTwoPi / resolution)));
    for (int i = 0; i < n; ++i) a.push_back(-0.5 * kTwoPi + kTwoPi * i / n);
    return a;
  }
  const int steps = static_cast<int>(std::floor(fov / resolution + 1e-9));
  for (int i = 0; i <= steps; ++i) a.push_back(-0.5 * steps * resolution + i * resolution);
  return a;
}

}  // namespace

SensorMount ResolveSensorMount(const SensorSettings& s, const RobotModel& robot) {
  SensorMount m;
  Eigen::Isometry3d link_in_body = Eigen::Isometry3d::Identity();
  if (!s.link.empty()) {
    bool found = false;
    std::string known;
    for (std::size_t b = 0; b < robot.bodies.size() && !found; ++b) {
      for (const Body::LinkFrame& lf : robot.bodies[b].links) {
        known += (known.empty() ? "" : ", ") + lf.link;
        if (lf.link != s.link) continue;
        m.body = static_cast<int>(b);
        link_in_body = lf.offset;
        found = true;
        break;
      }
    }
    if (!found) {
      throw std::invalid_argument("perception.sensor.link: robot '" + robot.name +
                                  "' has no link '" + s.link + "' (links: " + known + ")");
    }
  }
  Eigen::Isometry3d sensor_in_link = Eigen::Isometry3d::Identity();
  sensor_in_link.linear() = RotationRpy(s.origin_rpy);
  if (s.origin_xyz) {
    sensor_in_link.translation() = *s.origin_xyz;
  } else if (s.link.empty()) {
    sensor_in_link.translation() = BaseTopCentre(robot);
  }
  m.in_body = link_in_body * sensor_in_link;
  return m;
}

RaySensor::RaySensor(const SensorSettings& settings, const RobotModel& robot,
                     Eigen::Matrix3Xd directions)
    : robot_(robot),
      settings_(settings),
      mount_(ResolveSensorMount(settings, robot)),
      directions_(std::move(directions)),
      caster_(std::make_unique<BoxRayCaster>()),
      rng_(settings.seed) {
  hits_.resize(3, directions_.cols());
}

RaySensor::~RaySensor() = default;

Eigen::Isometry3d RaySensor::FramePose(const ChainConfiguration& config) {
  Eigen::Isometry3d tool;
  ForwardKinematics(robot_, config, &bodies_, &tool);
  return bodies_[mount_.body] * mount_.in_body;
}

void RaySensor::Sense(const std::vector<WorldBox>& world, const ChainConfiguration& config,
                      double t, SensorReading* out) {
  const Eigen::Isometry3d pose = FramePose(config);
  const Eigen::Vector3d origin = pose.translation();
  caster_->Update(world, t);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < directions_.cols(); ++i) {
    const Eigen::Vector3d d = pose.linear() * directions_.col(i);
    double r = 0.0;
    int box = -1;
    if (!caster_->Cast(origin, d, settings_.range, &r, &box)) continue;
    if (settings_.dropout > 0.0 && uniform(rng_) < settings_.dropout) continue;
    if (settings_.range_noise > 0.0) r = std::max(0.0, r + settings_.range_noise * normal(rng_));
    hits_.col(count++) = origin + r * d;
  }
  out->cloud = hits_.leftCols(count);
  out->origins.assign(1, origin);
}

Eigen::Matrix3Xd LidarSensor::Directions(const SensorSettings& s) {
  const std::vector<double> az =
      Angles(s.horizontal_fov, s.horizontal_resolution, s.horizontal_fov >= kTwoPi - 1e-9);
  const std::vector<double> el = Angles(s.vertical_fov, s.vertical_resolution, false);
  Eigen::Matrix3Xd d(3, static_cast<Eigen::Index>(az.size() * el.size()));
  Eigen::Index col = 0;
  for (double e : el) {
    for (double a : az) {
      d.col(col++) =
          Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    }
  }
  return d;
}

LidarSensor::LidarSensor(const SensorSettings& settings, const RobotModel& robot)
    : RaySensor(settings, robot, Directions(settings)) {}

Eigen::Matrix3Xd DepthCameraSensor::Directions(const SensorSettings& s) {
  const double focal = 0.5 * s.width / std::tan(0.5 * s.camera_fov);  // [pixels]
  Eigen::Matrix3Xd d(3, static_cast<Eigen::Index>(s.width) * s.height);
  Eigen::Index col = 0;
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      const double right = u + 0.5 - 0.5 * s.width, down = v + 0.5 - 0.5 * s.height;
      d.col(col++) = Eigen::Vector3d(focal, -right, -down).normalized();
    }
  }
  return d;
}

DepthCameraSensor::DepthCameraSensor(const SensorSettings& settings, const RobotModel& robot)
    : RaySensor(settings, robot, Directions(settings)) {}

double RayPointSpacing(const SensorSettings& s, double distance) {
  switch (s.kind) {
    case SensorKind::kIdeal:
      return 0.0;
    case SensorKind::kLidar:
      return distance *
             std::max(s.horizontal_resolution, s.vertical_fov > 0.0 ? s.vertical_resolution : 0.0);
    case SensorKind::kDepthCamera:
      return distance * s.camera_fov / s.width;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace spatialchain
