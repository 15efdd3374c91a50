// Size caps of scenario files and generators (apps/sim/include/spatialchain/sim/limits.h): a
// scenario asking for an enormous world is an error naming the file and the field, raised
// before anything big is allocated (each case must fail in well under a second).
#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/sim/limits.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

using testing_util::ErrorOf;

const std::string kTask = "task: {kind: base_goal, start: {base: [1, 5, 0]}, goal: [19, 5]}\n";

// The error of parsing `yaml`, and the seconds it took.
std::string ParseError(const std::string& yaml, double* seconds = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = ErrorOf([&] { ParseScenario(yaml, "caps.yaml"); });
  if (seconds != nullptr) {
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return e;
}

TEST(SizeCaps, HugeForestIsRejectedBeforeGenerating) {
  // 1e6 cubes per m² over 20 × 10 m: 2e8 boxes (~14 GB) before the cap.
  double seconds = 0.0;
  const std::string e =
      ParseError("world: {forest: {density: 1.0e6, size: [20, 10]}}\n" + kTask, &seconds);
  EXPECT_NE(e.find("caps.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("world.forest.density"), std::string::npos) << e;
  EXPECT_NE(e.find("kMaxWorldBoxes"), std::string::npos) << e;
  EXPECT_LT(seconds, 2.0);
}

TEST(SizeCaps, ForestCapCountsStackedColumnCubes) {
  ForestGenerator g;
  g.size = Eigen::Vector2d(20.0, 10.0);
  g.density = 0.9 * kMaxWorldBoxes / 200.0;  // 0.9 × the cap in floating cubes
  std::string why;
  EXPECT_TRUE(g.IsValid(&why)) << why;
  g.columns = true;  // height 3 / cube 0.2 = 15 cubes per column
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("density"), std::string::npos) << why;
  EXPECT_NE(why.find("15 levels"), std::string::npos) << why;
  g.columns = false;
  g.density = 0.0;
  g.size = Eigen::Vector2d(20.0, 2.0 * kMaxWorldExtent);
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_NE(why.find("size"), std::string::npos) << why;
}

TEST(SizeCaps, HugeObstaclesAndTooManyOfThemAreRejected) {
  std::string e =
      ParseError("world: {obstacles: [{center: [1.0e7, 0, 0], size: [1, 1, 1]}]}\n" + kTask);
  EXPECT_NE(e.find("world.obstacles[0].center"), std::string::npos) << e;
  e = ParseError("world: {obstacles: [{center: [5, 5, 1], half_extents: [1.0e5, 1, 1]}]}\n" +
                 kTask);
  EXPECT_NE(e.find("world.obstacles[0].half_extents"), std::string::npos) << e;
  std::string many = "world:\n  obstacles: [";
  for (long i = 0; i <= kMaxWorldBoxes; ++i) many += "{center: [5, 5, 5], size: [1, 1, 1]},";
  many.back() = ']';
  e = ParseError(many + "\n" + kTask);
  EXPECT_NE(e.find("world.obstacles"), std::string::npos) << e;
  EXPECT_NE(e.find("kMaxWorldBoxes"), std::string::npos) << e;
}

TEST(SizeCaps, IdealSensorSamplesAreCapped) {
  // A 400 m wall sampled at 5 cm by the ideal sensor: 1e9 samples.
  const std::string wall = "world: {obstacles: [{center: [5, 20, 1], size: [400, 1, 400]}]}\n";
  std::string e = ParseError(wall + kTask);
  EXPECT_NE(e.find("perception.resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("kMaxIdealSamples"), std::string::npos) << e;
  // A ray sensor does not sample surfaces: the same wall loads.
  e = ParseError(wall + kTask + "perception: {sensor: lidar}\n");
  EXPECT_EQ(e, "");
}

TEST(SizeCaps, GuideGridsAndSensorRaysAreCapped) {
  std::string e = ParseError(kTask + "controller: {guide_resolution: 0.001}\n");
  EXPECT_NE(e.find("controller.guide_resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("kMinGuideResolution"), std::string::npos) << e;
  e = ParseError(kTask + "controller: {tool_guide_resolution: 0.0001}\n");
  EXPECT_NE(e.find("controller.tool_guide_resolution"), std::string::npos) << e;
  e = ParseError(kTask + "perception: {sensor: {kind: lidar, horizontal_resolution: 1.0e-5}}\n");
  EXPECT_NE(e.find("kMaxSensorRays"), std::string::npos) << e;
}

TEST(SizeCaps, DevicesAreNotReadAsFiles) {
  // /dev/zero never ends: without the regular-file check the read would not either.
  std::string e = ErrorOf([] { LoadScenario("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero: not a regular file"), std::string::npos) << e;
  e = ParseError("robot: {urdf: /dev/zero}\n" + kTask);
  EXPECT_NE(e.find("robot.urdf: file not found: '/dev/zero'"), std::string::npos) << e;
}

}  // namespace
}  // namespace spatialchain
