// Settings of the simulated sensor (scenario `perception.sensor`): what the controller's point
// cloud is made of. Parsed once when the scenario is loaded.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace spatialchain {

enum class SensorKind {
  kIdeal,        // surface samples of every obstacle inside the perception sphere (the paper's)
  kLidar,        // rays from a scanner on a link, first hit on the true obstacles (occlusion)
  kDepthCamera,  // a pinhole depth camera on a link
};
const char* ToString(SensorKind kind);
// "ideal" | "lidar" | "depth_camera"; throws std::invalid_argument listing them otherwise.
SensorKind ParseSensorKind(const std::string& name);

struct SensorSettings {
  SensorKind kind = SensorKind::kIdeal;
  // Sensor frame: on link `link` (empty: the base link) at `origin_xyz` / `origin_rpy` in it
  // (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)). The sensor looks along the frame's +x
  // (lidar: azimuth 0, elevation 0; camera: optical axis), +z is up. Without `origin_xyz`: on the
  // base, the top centre of the base link's collision shapes (a scanner on the base top); on
  // another link, its frame origin.
  std::string link;
  std::optional<Eigen::Vector3d> origin_xyz;
  Eigen::Vector3d origin_rpy = Eigen::Vector3d::Zero();
  double range = 3.0;  // [m] (ideal: the perception radius is used)
  // Lidar: horizontal / vertical field of view and resolution [rad]; the vertical field is
  // centred on elevation 0 (±vertical_fov / 2), the horizontal one on azimuth 0.
  double horizontal_fov = 2.0 * 3.14159265358979323846;
  double horizontal_resolution = 0.0087;  // ≈ 0.5°
  double vertical_fov = 1.5708;           // ±45°
  double vertical_resolution = 0.035;     // ≈ 2°
  // Depth camera: image size and horizontal field of view (square pixels).
  int width = 160, height = 120;
  double camera_fov = 1.5;
  double range_noise = 0.0;  // std of Gaussian range noise along the ray [m]
  double dropout = 0.0;      // probability that a ray returns nothing
  unsigned seed = 1;

  bool IsValid(std::string* why) const;
};

}  // namespace spatialchain
