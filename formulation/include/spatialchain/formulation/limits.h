// Size caps of the robot files (URDF and sidecar YAML): a larger or non-regular file (a device,
// a FIFO) is an error naming it, instead of a read without end. README "File formats".
#pragma once

#include <cstddef>
#include <cstdint>

namespace spatialchain {

inline constexpr std::uintmax_t kMaxRobotFileBytes = 64ull << 20;  // 64 MiB
// Links of one URDF (the ground truth checks link pairs: quadratic in the count).
inline constexpr std::size_t kMaxRobotLinks = 1000;
// Named postures in a sidecar (`postures:`).
inline constexpr std::size_t kMaxRobotPostures = 100;

}  // namespace spatialchain
