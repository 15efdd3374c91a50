// Ray sensors (lidar, depth camera): first hits on the true boxes (occlusion), points on the
// surfaces, noise and dropout at their stated rates, seeded, mounts on links, moving boxes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/scenario.h"
#include "spatialchain/sim/sensor.h"

namespace spatialchain {
namespace {

const std::string kTestArm = std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf";
const std::string kGen3 = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";

WorldBox Box(const Eigen::Vector3d& c, const Eigen::Vector3d& half, double yaw = 0.0) {
  WorldBox b;
  b.center = c;
  b.half_extents = half;
  b.yaw = yaw;
  return b;
}

// |signed distance| of p to the surface of box b placed at time t.
double SurfaceDistance(const WorldBox& b, const Eigen::Vector3d& p, double t) {
  const Eigen::Vector3d local =
      Eigen::AngleAxisd(-b.yaw, Eigen::Vector3d::UnitZ()) * (p - b.CenterAt(t));
  const Eigen::Vector3d q = local.cwiseAbs() - b.half_extents;
  const double outside = q.cwiseMax(0.0).norm();
  return outside > 0.0 ? outside : -q.maxCoeff();
}

double NearestSurface(const std::vector<WorldBox>& world, const Eigen::Vector3d& p, double t) {
  double best = std::numeric_limits<double>::infinity();
  for (const WorldBox& b : world) best = std::min(best, SurfaceDistance(b, p, t));
  return best;
}

int PointsOn(const WorldBox& b, const PointCloud& cloud, double tolerance, double t = 0.0) {
  int n = 0;
  for (Eigen::Index i = 0; i < cloud.cols(); ++i)
    n += SurfaceDistance(b, cloud.col(i), t) < tolerance;
  return n;
}

// Six slabs enclosing a 6 × 6 × 4 m room around (0, 0, 1): every ray hits something.
std::vector<WorldBox> Room() {
  return {Box({3.1, 0, 1}, {0.1, 3.2, 2.2}), Box({-3.1, 0, 1}, {0.1, 3.2, 2.2}),
          Box({0, 3.1, 1}, {3.2, 0.1, 2.2}), Box({0, -3.1, 1}, {3.2, 0.1, 2.2}),
          Box({0, 0, 3.1}, {3.2, 3.2, 0.1}), Box({0, 0, -1.1}, {3.2, 3.2, 0.1})};
}

SensorSettings Lidar(double noise = 0.0, double dropout = 0.0, unsigned seed = 1) {
  SensorSettings s;
  s.kind = SensorKind::kLidar;
  s.range = 6.0;
  s.horizontal_resolution = 0.02;
  s.vertical_resolution = 0.05;
  s.range_noise = noise;
  s.dropout = dropout;
  s.seed = seed;
  return s;
}

class SensorTest : public ::testing::Test {
 protected:
  RobotModel robot_ = LoadRobotModel(kTestArm);
  ChainConfiguration config_ = ChainConfiguration::Neutral(robot_);
  SensorReading Read(const SensorSettings& s, const std::vector<WorldBox>& world, double t = 0.0) {
    SensorReading r;
    MakeSensor(s, robot_, 3.0, 0.05)->Sense(world, config_, t, &r);
    return r;
  }
};

TEST_F(SensorTest, DefaultMountIsTheTopCentreOfTheBaseShapes) {
  // test_arm: chassis box 0.6 × 0.4 × 0.3 centred 0.15 above the base frame (yawed 0.2).
  config_.x = 1.0;
  config_.y = -2.0;
  config_.yaw = 0.7;
  const SensorReading r = Read(Lidar(), {});
  ASSERT_EQ(r.origins.size(), 1u);
  EXPECT_LT((r.origins[0] - Eigen::Vector3d(1.0, -2.0, robot_.base_height + 0.3)).norm(), 1e-12);
  EXPECT_EQ(r.cloud.cols(), 0);
  // gen3_mobile: base_link box 0.762 × 0.612 × 0.26 centred 0.13 above the floor.
  const RobotModel gen3 = LoadRobotModel(kGen3);
  EXPECT_LT((ResolveSensorMount(Lidar(), gen3).in_body.translation() - Eigen::Vector3d(0, 0, 0.26))
                .norm(),
            1e-12);
}

TEST_F(SensorTest, MountOnANamedLinkFollowsTheArm) {
  config_.q << 0.3, 0.7, -0.9, 1.1;
  config_.x = 0.5;
  config_.yaw = -0.4;
  SensorSettings s = Lidar();
  s.link = "camera";
  s.origin_xyz = Eigen::Vector3d(0.01, 0.02, 0.03);
  const SensorReading r = Read(s, {});
  Eigen::Vector3d expected = Eigen::Vector3d::Constant(std::nan(""));
  for (const auto& [name, pose] : LinkPoses(robot_, config_)) {
    if (name == "camera") expected = pose * Eigen::Vector3d(0.01, 0.02, 0.03);
  }
  ASSERT_EQ(r.origins.size(), 1u);
  EXPECT_LT((r.origins[0] - expected).norm(), 1e-12);
  s.link = "no_such_link";
  EXPECT_THROW(Read(s, {}), std::invalid_argument);
}

TEST_F(SensorTest, BoxHiddenBehindAnotherYieldsNoPoints) {
  const WorldBox hidden = Box({4.0, 0.2, 0.3}, {0.3, 0.3, 0.3});
  const WorldBox wall = Box({2.0, 0.0, 0.3}, {0.1, 1.0, 1.0});
  ASSERT_GT(PointsOn(hidden, Read(Lidar(), {hidden}).cloud, 1e-4), 10);  // seen when alone
  const PointCloud cloud = Read(Lidar(), {hidden, wall}).cloud;
  EXPECT_EQ(PointsOn(hidden, cloud, 0.05), 0);
  EXPECT_EQ(PointsOn(wall, cloud, 1e-4), cloud.cols());
  EXPECT_GT(cloud.cols(), 100);
  // Only the face towards the sensor (x = 1.9) is seen.
  for (Eigen::Index i = 0; i < cloud.cols(); ++i) EXPECT_NEAR(cloud(0, i), 1.9, 1e-4);
}

TEST_F(SensorTest, LidarPointsLieOnBoxSurfaces) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<WorldBox> world;
  for (int i = 0; i < 25; ++i) {
    const Eigen::Vector3d c(2.5 * u(rng), 2.5 * u(rng), 0.3 + u(rng));
    if (c.head<2>().norm() < 0.8) continue;
    const Eigen::Vector3d half(0.15 + 0.05 * u(rng), 0.15 + 0.05 * u(rng), 0.2 + 0.1 * u(rng));
    world.push_back(Box(c, half, 3.0 * u(rng)));
  }
  const PointCloud exact = Read(Lidar(), world).cloud;
  ASSERT_GT(exact.cols(), 500);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < exact.cols(); ++i)
    worst = std::max(worst, NearestSurface(world, exact.col(i), 0.0));
  EXPECT_LT(worst, 1e-4);
  // With noise, points stay within a few σ of a surface (the shift is along the ray).
  const double sigma = 0.01;
  const PointCloud noisy = Read(Lidar(sigma), world).cloud;
  EXPECT_EQ(noisy.cols(), exact.cols());
  int beyond_3sigma = 0;
  for (Eigen::Index i = 0; i < noisy.cols(); ++i) {
    const double d = NearestSurface(world, noisy.col(i), 0.0);
    EXPECT_LT(d, 6.0 * sigma);
    beyond_3sigma += d > 3.0 * sigma;
  }
  EXPECT_LT(beyond_3sigma, 0.01 * noisy.cols());
}

TEST_F(SensorTest, DropoutRateIsTheStatedOne) {
  const Eigen::Index rays = LidarSensor::Directions(Lidar()).cols();
  ASSERT_EQ(Read(Lidar(), Room()).cloud.cols(), rays);  // the room catches every ray
  for (double p : {0.1, 0.5}) {
    const double kept = static_cast<double>(Read(Lidar(0.0, p), Room()).cloud.cols());
    const double mean = (1.0 - p) * rays, sd = std::sqrt(rays * p * (1.0 - p));
    EXPECT_NEAR(kept, mean, 5.0 * sd) << "dropout " << p;
  }
}

TEST_F(SensorTest, RangeNoiseHasTheStatedStd) {
  const double sigma = 0.01;
  const SensorReading exact = Read(Lidar(), Room());
  const SensorReading noisy = Read(Lidar(sigma), Room());
  ASSERT_EQ(exact.cloud.cols(), noisy.cloud.cols());
  const Eigen::Vector3d o = exact.origins[0];
  const Eigen::Index n = exact.cloud.cols();
  double sum = 0.0, sum2 = 0.0, off_ray = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = exact.cloud.col(i) - o, b = noisy.cloud.col(i) - o;
    const double e = b.norm() - a.norm();
    sum += e;
    sum2 += e * e;
    off_ray = std::max(off_ray, (b - a.normalized() * b.norm()).norm());
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(sd, sigma, 5.0 * sigma / std::sqrt(2.0 * n));
  EXPECT_LT(off_ray, 1e-9);  // noise moves a point along its ray only
}

TEST_F(SensorTest, SameSeedSameCloudOtherSeedOtherCloud) {
  const std::vector<WorldBox> world = Room();
  auto a = MakeSensor(Lidar(0.01, 0.2, 5), robot_, 3.0, 0.05);
  auto b = MakeSensor(Lidar(0.01, 0.2, 5), robot_, 3.0, 0.05);
  auto c = MakeSensor(Lidar(0.01, 0.2, 6), robot_, 3.0, 0.05);
  for (int tick = 0; tick < 3; ++tick) {
    SensorReading ra, rb, rc;
    a->Sense(world, config_, 0.05 * tick, &ra);
    b->Sense(world, config_, 0.05 * tick, &rb);
    c->Sense(world, config_, 0.05 * tick, &rc);
    ASSERT_EQ(ra.cloud.cols(), rb.cloud.cols());
    EXPECT_EQ(ra.cloud, rb.cloud);
    EXPECT_FALSE(ra.cloud.cols() == rc.cloud.cols() && ra.cloud == rc.cloud);
  }
}

TEST_F(SensorTest, DepthCameraSeesItsFieldOfViewOnly) {
  SensorSettings s;
  s.kind = SensorKind::kDepthCamera;
  s.range = 6.0;
  s.width = 64;
  s.height = 48;
  s.camera_fov = 1.2;
  const SensorReading r = Read(s, Room());
  ASSERT_EQ(r.cloud.cols(), 64 * 48);  // one point per pixel in the room
  const double focal = 32.0 / std::tan(0.6);
  const double v_half = std::atan(24.0 / focal), pixel = std::atan(1.0 / focal);
  double h_max = 0.0, v_max = 0.0;
  for (Eigen::Index i = 0; i < r.cloud.cols(); ++i) {
    const Eigen::Vector3d p = r.cloud.col(i) - r.origins[0];  // base yaw 0: camera axes = world
    ASSERT_GT(p.x(), 0.0);
    h_max = std::max(h_max, std::abs(std::atan2(p.y(), p.x())));
    v_max = std::max(v_max, std::abs(std::atan2(p.z(), p.x())));
  }
  EXPECT_LE(h_max, 0.6 + 1e-9);
  EXPECT_GE(h_max, 0.6 - pixel);
  EXPECT_LE(v_max, v_half + 1e-9);
  EXPECT_GE(v_max, v_half - pixel);
  // A box beside the camera (60° off its axis, outside the ±34° field) is not seen; ahead, it is.
  const double off = 1.05;
  EXPECT_EQ(
      Read(s, {Box({2 * std::cos(off), 2 * std::sin(off), 0.3}, {0.2, 0.2, 0.2})}).cloud.cols(), 0);
  EXPECT_GT(Read(s, {Box({2, 0, 0.3}, {0.2, 0.2, 0.2})}).cloud.cols(), 20);
}

TEST_F(SensorTest, MovingBoxIsSeenWhereItIsAtT) {
  WorldBox moving = Box({2.0, 0.0, 0.3}, {0.2, 0.3, 0.3});
  moving.velocity = Eigen::Vector3d(0.5, -0.25, 0.0);
  const std::vector<WorldBox> world = {moving};
  auto sensor = MakeSensor(Lidar(), robot_, 3.0, 0.05);
  for (double t : {0.0, 1.0, 2.0}) {  // one sensor: the scene is refitted between ticks
    SensorReading r;
    sensor->Sense(world, config_, t, &r);
    ASSERT_GT(r.cloud.cols(), 20) << "t = " << t;
    EXPECT_EQ(PointsOn(moving, r.cloud, 1e-4, t), r.cloud.cols()) << "t = " << t;
    if (t > 0.0) {
      EXPECT_EQ(PointsOn(moving, r.cloud, 1e-3, 0.0), 0) << "t = " << t;
    }
  }
}

TEST_F(SensorTest, ScenarioSelectsTheSensor) {
  const Scenario sc = ParseScenario(
      "task: {kind: base_goal, goal: [5, 1]}\n"
      "perception: {radius: 2.5, sensor: {kind: lidar, range_noise: 0.01}}\n",
      "case.yaml");
  EXPECT_EQ(sc.sensor.kind, SensorKind::kLidar);
  EXPECT_FALSE(sc.sensor.origin_xyz.has_value());
  EXPECT_DOUBLE_EQ(sc.sensor.range, 2.5);
  const RobotModel gen3 = LoadRobotModel(kGen3);
  EXPECT_NE(dynamic_cast<LidarSensor*>(MakeSensor(sc.sensor, gen3, 2.5, 0.05).get()), nullptr);
  SensorSettings bad = Lidar();
  bad.vertical_fov = 4.0;
  EXPECT_THROW(MakeSensor(bad, gen3, 3.0, 0.05), std::invalid_argument);
  EXPECT_NEAR(RayPointSpacing(Lidar(), 2.0), 0.1, 1e-12);
}

}  // namespace
}  // namespace spatialchain
