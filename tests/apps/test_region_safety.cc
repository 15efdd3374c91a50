// What the spatial-chain controller promises about its regions when obstacles move or sit too
// close: the speed bound keeps every region clear of where an obstacle can be when the next
// command takes effect, and a link already across its new region is pushed back out.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/paths.h"

namespace spatialchain {
namespace {

struct Slab {
  Eigen::Vector3d lo, hi;
};

// Points on the surface of an axis-aligned box, spacing ≤ `step` (what a sensor at that
// resolution returns).
PointCloud Surface(const Slab& s, double step) {
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d size = s.hi - s.lo;
  Eigen::Vector3i n;
  for (int k = 0; k < 3; ++k) n[k] = static_cast<int>(std::ceil(size[k] / step));
  for (int i = 0; i <= n[0]; ++i) {
    for (int j = 0; j <= n[1]; ++j) {
      for (int k = 0; k <= n[2]; ++k) {
        if (i != 0 && i != n[0] && j != 0 && j != n[1] && k != 0 && k != n[2]) continue;
        pts.push_back(s.lo +
                      Eigen::Vector3d(size[0] * i / n[0], size[1] * j / n[1], size[2] * k / n[2]));
      }
    }
  }
  PointCloud c(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) c.col(static_cast<Eigen::Index>(i)) = pts[i];
  return c;
}

// Grid points of the solid box (every point an obstacle occupies), spacing `step`.
std::vector<Eigen::Vector3d> Solid(const Slab& s, double step) {
  std::vector<Eigen::Vector3d> pts;
  for (double x = s.lo.x(); x <= s.hi.x() + 1e-12; x += step) {
    for (double y = s.lo.y(); y <= s.hi.y() + 1e-12; y += step) {
      for (double z = s.lo.z(); z <= s.hi.z() + 1e-12; z += step) pts.emplace_back(x, y, z);
    }
  }
  return pts;
}

class RegionSafety : public ::testing::Test {
 protected:
  RegionSafety() : robot_(LoadRobotModel(DataPath("robots/gen3_mobile.urdf"))) {
    task_.goal = Eigen::Vector2d(5.0, 0.0);
    task_.reference = {Eigen::Vector3d::Zero(), Eigen::Vector3d(5.0, 0.0, 0.0)};
    start_ = ChainConfiguration::Neutral(robot_);
  }

  // One tick of a fresh controller that sees `obstacle` from the base.
  ControlCommand StepOnce(SpatialChainController* controller, const Slab& obstacle) const {
    controller->Reset(task_, start_);
    Observation obs;
    obs.measured = start_;
    obs.cloud = Surface(obstacle, PerceptionSettings().resolution);  // the sensor's spacing
    obs.sensor_origins = {Eigen::Vector3d(0.0, 0.0, 0.5)};
    return controller->Step(obs);
  }

  RobotModel robot_;
  Task task_;
  ChainConfiguration start_;
};

// Obstacle points (of the box shifted by `move`) inside a region that promises clearance.
int PointsInsideSafeRegions(const SpatialChainController& c, const Slab& box,
                            const Eigen::Vector3d& move) {
  int inside = 0;
  const Slab moved{box.lo + move, box.hi + move};
  for (const Region& r : c.last_regions()) {
    if (!r.safe()) continue;
    for (const Eigen::Vector3d& p : Solid(moved, 0.02)) inside += r.Contains(p) ? 1 : 0;
  }
  return inside;
}

// A box 0.25 m ahead of the base may move at the bound for one period (and the command delay)
// in any direction towards the robot: no point of it enters a region that promises clearance.
// With no bound, the same motion does enter one (so the regions do reach the box).
TEST_F(RegionSafety, SpeedBoundKeepsRegionsClearOfWhereAnObstacleCanBe) {
  const Slab box{Eigen::Vector3d(0.63, -0.3, 0.0), Eigen::Vector3d(0.83, 0.3, 0.6)};
  const double speed = 2.0;
  for (int delay : {0, 1}) {
    ControllerSettings cs;
    cs.command_delay_steps = delay;
    const double reach = speed * cs.dt * (1 + delay);
    PerceptionSettings bounded;
    bounded.max_obstacle_speed = speed;
    SpatialChainController with(robot_, cs, bounded);
    SpatialChainController without(robot_, cs, PerceptionSettings());
    StepOnce(&with, box);
    StepOnce(&without, box);
    int safe_regions = 0;
    for (const Region& r : with.last_regions()) safe_regions += r.safe() ? 1 : 0;
    ASSERT_GT(safe_regions, 0);
    for (const Eigen::Vector3d& dir :
         {Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(-1, 1, 0).normalized(),
          Eigen::Vector3d(-1, 0, 1).normalized(), Eigen::Vector3d(-1, -1, 1).normalized()}) {
      SCOPED_TRACE("delay " + std::to_string(delay));
      EXPECT_EQ(PointsInsideSafeRegions(with, box, reach * dir), 0) << dir.transpose();
    }
    EXPECT_GT(PointsInsideSafeRegions(without, box, reach * Eigen::Vector3d(-1, 0, 0)), 0);
  }
}

// A wall 1 cm beside the base, closer than the regions' shift: the base is across its new
// region. With recovery (recovery_fraction > 0) the first command drives the base away from the
// wall by at least that share of the lost clearance, and within a few ticks the base is back
// inside its region (no relaxed rows). Held (fraction 0) a link never gets closer.
TEST_F(RegionSafety, RecoveryPushesALinkBackOutOfTheObstacleMargin) {
  const double half_width = 0.306;  // the base box of gen3_mobile.urdf is 0.612 m wide
  const double gap = 0.01;
  const Slab wall{Eigen::Vector3d(-0.6, half_width + gap, 0.0),
                  Eigen::Vector3d(1.2, half_width + gap + 0.2, 0.6)};
  ControllerSettings recover;
  recover.guide_distance = 0.0;  // no local guide: its detour would steer away from the wall too
  recover.enforce_period = false;  // solves to convergence: the outcome must not depend on load
  ASSERT_GT(recover.recovery_fraction, 0.0);
  ControllerSettings hold = recover;
  hold.recovery_fraction = 0.0;
  SpatialChainController held(robot_, hold, PerceptionSettings());
  const ControlCommand b = StepOnce(&held, wall);
  ASSERT_FALSE(b.stopped) << b.reason;
  EXPECT_GT(b.relaxed_links, 0);
  EXPECT_GE(-b.u[1], -1e-3) << "held links never get closer: " << b.u.transpose();

  // Lost clearance: what the regions keep (margin + resolution shift) minus the gap.
  const PerceptionSettings p;
  const double lost = recover.region_margin + p.resolution / std::sqrt(2.0) - gap;
  ASSERT_GT(lost, 0.0);
  SpatialChainController pushed(robot_, recover, p);
  pushed.Reset(task_, start_);
  Observation obs;
  obs.measured = start_;
  obs.cloud = Surface(wall, p.resolution);
  obs.sensor_origins = {Eigen::Vector3d(0.0, 0.0, 0.5)};
  int ticks = 0;
  for (; ticks < 8; ++ticks) {
    const ControlCommand c = pushed.Step(obs);
    ASSERT_FALSE(c.stopped) << c.reason;
    if (c.relaxed_links == 0) break;
    const double away =
        -(std::sin(obs.measured.yaw) * c.u[0] + std::cos(obs.measured.yaw) * c.u[1]);
    if (ticks == 0) {
      EXPECT_GE(away * recover.dt, 0.9 * recover.recovery_fraction * lost);
    }
    EXPECT_GE(away, -1e-3) << "tick " << ticks;
    // The plant: body velocities rotated into the world, one period.
    const double cy = std::cos(obs.measured.yaw), sy = std::sin(obs.measured.yaw);
    obs.measured.x += (cy * c.u[0] - sy * c.u[1]) * recover.dt;
    obs.measured.y += (sy * c.u[0] + cy * c.u[1]) * recover.dt;
    obs.measured.yaw += c.u[2] * recover.dt;
    obs.measured.q += c.u.tail(obs.measured.q.size()) * recover.dt;
    obs.time += recover.dt;
  }
  RecordProperty("ticks_to_recover", ticks);
  EXPECT_GT(ticks, 0) << "the base started across its region";
  EXPECT_LT(ticks, 8) << "still across its region after 8 ticks";
}

}  // namespace
}  // namespace spatialchain
