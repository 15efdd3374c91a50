#include "spatialchain/control/cloud_memory.h"

#include <cmath>
#include <stdexcept>

namespace spatialchain {
namespace {

// 21 bits per axis: ±2²⁰ voxels (±52 km at 5 cm).
constexpr std::int64_t kAxisHalfRange = std::int64_t{1} << 20;

}  // namespace

bool CloudMemoryOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& what) {
    if (why) *why = what;
    return false;
  };
  if (!(duration >= 0.0) || !std::isfinite(duration))
    return fail("duration must be finite and >= 0, got " + std::to_string(duration));
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    return fail("resolution must be finite and > 0, got " + std::to_string(resolution));
  if (max_voxels < 0) return fail("max_voxels must be >= 0, got " + std::to_string(max_voxels));
  return true;
}

CloudMemory::CloudMemory(CloudMemoryOptions options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("CloudMemoryOptions: " + why);
}

bool CloudMemory::Key(const Eigen::Vector3d& p, std::int64_t* key) const {
  std::int64_t packed = 0;
  for (int a = 0; a < 3; ++a) {
    const double cell = std::floor(p[a] / options_.resolution);
    if (!(std::abs(cell) < static_cast<double>(kAxisHalfRange))) return false;  // NaN too
    const auto i = static_cast<std::int64_t>(cell) + kAxisHalfRange;            // in [0, 2²¹)
    packed = (packed << 21) | i;
  }
  *key = packed;
  return true;
}

void CloudMemory::Update(double time, const PointCloud& cloud, const Eigen::Vector2d& centre,
                         double range, const std::function<bool(const Eigen::Vector3d&)>& moving,
                         PointCloud* out) {
  ++tick_;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
    const Eigen::Vector3d p = cloud.col(i);
    std::int64_t key;
    if (!Key(p, &key) || (moving && moving(p))) continue;
    auto it = voxels_.find(key);
    if (it == voxels_.end()) {
      if (voxels_.size() >= static_cast<std::size_t>(options_.max_voxels)) continue;
      it = voxels_.emplace(key, Voxel{}).first;
    }
    it->second = Voxel{p, time, tick_};
  }
  // Forget what aged out or left the range; count what is handed back.
  Eigen::Index extra = 0;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    const Voxel& v = it->second;
    const double d = (v.point.head<2>() - centre).norm();
    if (time - v.seen_at > options_.duration || d > range + 1.0) {
      it = voxels_.erase(it);
      continue;
    }
    if (v.tick != tick_ && d <= range) ++extra;
    ++it;
  }
  out->resize(3, cloud.cols() + extra);
  out->leftCols(cloud.cols()) = cloud;
  Eigen::Index k = cloud.cols();
  for (const auto& [key, v] : voxels_) {
    if (v.tick != tick_ && (v.point.head<2>() - centre).norm() <= range) out->col(k++) = v.point;
  }
}

}  // namespace spatialchain
