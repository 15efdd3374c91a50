// Size caps of the simulator's inputs (scenario files, generators, sensors): a scenario asking
// for more is rejected with an error naming the file and the field, instead of allocating
// gigabytes or running for minutes. README "File formats" lists them.
#pragma once

#include <cstdint>

namespace spatialchain {

// Bytes of a scenario file and of a steps.csv (audit); devices and FIFOs are refused.
inline constexpr std::uintmax_t kMaxScenarioFileBytes = 16ull << 20;  // 16 MiB
inline constexpr std::uintmax_t kMaxStepsFileBytes = 1ull << 30;      // 1 GiB
// Boxes of one world: explicit obstacles + forest cubes (columns: every stacked cube) +
// crossing people and cubes. The shipped forests hold a few hundred.
inline constexpr long kMaxWorldBoxes = 20000;
// Extent of a world [m]: |coordinate| of an obstacle centre, its half extents, each side of a
// forest map, the crossing length.
inline constexpr double kMaxWorldExtent = 1000.0;
// Surface samples of every box at perception.resolution (the ideal sensor samples each box
// once): Σ area / resolution².
inline constexpr double kMaxIdealSamples = 2e7;
// Rays of one scan: lidar (azimuths × elevations) and depth camera (width × height).
inline constexpr double kMaxSensorRays = 4e6;
// Finest grid cell [m] of the local guide and the tool guide (controller.guide_resolution,
// tool_guide_resolution); finer grids of the same extent grow quadratically.
inline constexpr double kMinGuideResolution = 0.01;
// Points of task.reference and entries of task.targets.
inline constexpr long kMaxTaskPoints = 100000;

}  // namespace spatialchain
