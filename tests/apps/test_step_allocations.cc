// Heap allocations of the spatial-chain controller's Step once warmed up (issue #16), counted
// per phase on shipped scenarios: the simulator builds each observation outside the counted
// region (a wrapping controller counts only the inner Step). Prints the figures per phase.
#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "spatial_chain_test_hooks.h"
#include "spatialchain/control/spatial_chain_controller.h"
#include "spatialchain/regions/kdtree_cloud.h"
#include "spatialchain/regions/polytope.h"
#include "spatialchain/regions/region_builder.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";
constexpr const char* kCountedId = "allocation-counted-spatial-chain";

using internal::kNumStepPhases;
using internal::StepPhase;
using PhaseCounts = std::array<long, kNumStepPhases>;

// Allocations of each Step of the wrapped spatial-chain controller, per phase, in tick order.
std::vector<PhaseCounts>* g_counts = nullptr;
PhaseCounts g_tick{};
int g_phase = 0;

// Books what was allocated since the last phase change to the phase that ends.
void OnPhase(StepPhase next) {
  g_tick[g_phase] += g_allocations.exchange(0);
  if (next != StepPhase::kDone) g_phase = static_cast<int>(next);
}

class CountingController final : public Controller {
 public:
  CountingController(const RobotModel& robot, const ControllerSettings& s,
                     const PerceptionSettings& p)
      : Controller(robot, s.dt), inner_(robot, s, p) {}
  std::string id() const override { return kCountedId; }

 private:
  void DoReset(const Task& task, const ChainConfiguration& start) override {
    inner_.Reset(task, start);
  }
  ControlCommand DoStep(const Observation& obs) override {
    g_tick.fill(0);
    g_phase = 0;
    g_allocations = 0;
    internal::spatial_chain_test_hooks.phase = &OnPhase;
    g_counting = true;
    inner_.Step(obs, &cmd_);
    g_counting = false;
    internal::spatial_chain_test_hooks.phase = nullptr;
    g_tick[g_phase] += g_allocations.exchange(0);  // Step's own checks after the last phase
    if (g_counts != nullptr) g_counts->push_back(g_tick);
    return cmd_;
  }
  SpatialChainController inner_;
  ControlCommand cmd_;
};

struct Counts {
  std::vector<PhaseCounts> per_tick;  // after the warm-up
  std::string termination;
  long Total(int tick) const {
    return std::accumulate(per_tick[tick].begin(), per_tick[tick].end(), 0L);
  }
  long Phase(StepPhase p) const {
    long sum = 0;
    for (const PhaseCounts& c : per_tick) sum += c[static_cast<int>(p)];
    return sum;
  }
};

// Runs `scenario` (seed 1) for warmup + ticks steps and counts the last `ticks` steps.
Counts CountSteps(const std::string& scenario, int warmup, int ticks) {
  RegisterController(kCountedId, [](const RobotModel& r, const ControllerSettings& s,
                                    const PerceptionSettings& p) {
    return std::make_unique<CountingController>(r, s, p);
  });
  const Scenario sc = LoadScenario(kScenarios + scenario, 1u);
  EpisodeOptions o;
  o.controller = kCountedId;
  o.record_steps = false;
  o.max_steps = warmup + ticks;
  std::vector<PhaseCounts> all;
  g_counts = &all;
  const EpisodeResult r = RunEpisode(sc, o);
  g_counts = nullptr;
  Counts c;
  c.termination = r.termination;
  if (static_cast<int>(all.size()) > warmup) c.per_tick.assign(all.begin() + warmup, all.end());
  // The figures of the issue: allocations per phase over the counted ticks.
  std::printf("%s, %zu ticks after %d:", scenario.c_str(), c.per_tick.size(), warmup);
  for (int p = 0; p < kNumStepPhases; ++p) {
    std::printf(" %s %ld", internal::ToString(static_cast<StepPhase>(p)),
                c.Phase(static_cast<StepPhase>(p)));
  }
  std::printf("\n");
  return c;
}

// Not yet allocation-free (issue #16): the problem, its data and the backend's model data are
// rebuilt every tick (the collision rows change with the regions). What is: the command and
// the safety check (with the warm start kept for the next tick).
void ExpectCommandAndSafetyAllocateNothing(const Counts& c, int warmup) {
  for (int i = 0; i < static_cast<int>(c.per_tick.size()); ++i) {
    EXPECT_EQ(c.per_tick[i][static_cast<int>(StepPhase::kCommand)], 0) << "tick " << warmup + i;
    EXPECT_EQ(c.per_tick[i][static_cast<int>(StepPhase::kSafety)], 0) << "tick " << warmup + i;
    EXPECT_GT(c.Total(i), 0) << "tick " << warmup + i;  // the counter sees the step
  }
}

TEST(StepAllocations, ForestCommandAndSafetyCheckAllocateNothing) {
  const Counts c = CountSteps("forest_d04.yaml", 100, 60);
  ASSERT_EQ(c.per_tick.size(), 60u) << c.termination;
  ExpectCommandAndSafetyAllocateNothing(c, 100);
}

TEST(StepAllocations, MultifacetedCommandAndSafetyCheckAllocateNothing) {
  const Counts c = CountSteps("multifaceted.yaml", 100, 60);
  ASSERT_EQ(c.per_tick.size(), 60u) << c.termination;
  ExpectCommandAndSafetyAllocateNothing(c, 100);
}

// A region that is the seed's box (no obstacle plane: the common case in a sparse scene) is
// rebuilt into the same Region without allocating, for every link of a tick.
TEST(StepAllocations, BoxRegionsRebuildWithoutAllocating) {
  PointCloud far(3, 2);
  far << 50.0, -50.0, 50.0, -50.0, 1.0, 1.0;
  const KdTreeCloud tree(far);
  std::vector<LinkSeed> seeds(2);
  seeds[0].p1 = Eigen::Vector3d(0.0, 0.0, 0.5);
  seeds[0].p2 = Eigen::Vector3d(0.3, 0.0, 0.5);
  seeds[1].p1 = Eigen::Vector3d(1.0, 1.0, 1.0);
  seeds[1].p2 = Eigen::Vector3d(1.0, 1.0, 1.4);
  seeds[1].box = BaseRegionBox();
  RegionBuilder builder{RegionOptions{}};
  std::vector<Region> regions;
  builder.BuildAll(tree, seeds, &regions);  // warm-up: the storage of the regions
  const std::vector<Region> first = regions;
  g_allocations = 0;
  g_counting = true;
  builder.BuildAll(tree, seeds, &regions);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  ASSERT_EQ(regions.size(), 2u);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    ASSERT_TRUE(regions[i].usable()) << regions[i].message;
    EXPECT_EQ(regions[i].A.rows(), 6);  // the box path, not the hull
    EXPECT_EQ(regions[i].A, first[i].A);
    EXPECT_EQ(regions[i].b, first[i].b);
    EXPECT_EQ(regions[i].vertices, first[i].vertices);
    EXPECT_EQ(regions[i].faces, first[i].faces);
  }
}

// A region that fails after a usable one is emptied (Region: A empty unless usable()).
TEST(StepAllocations, ReusedRegionIsEmptiedWhenNotUsable) {
  RegionBuilder builder{RegionOptions{}};
  LinkSeed seed;
  seed.p1 = Eigen::Vector3d(0.0, 0.0, 0.5);
  seed.p2 = Eigen::Vector3d(0.3, 0.0, 0.5);
  std::vector<Region> regions;
  builder.BuildAll(KdTreeCloud(PointCloud(3, 0)), {seed}, &regions);
  ASSERT_TRUE(regions[0].usable());
  PointCloud on_seed(3, 1);
  on_seed << 0.15, 0.0, 0.5;  // on the segment
  builder.BuildAll(KdTreeCloud(on_seed), {seed}, &regions);
  EXPECT_EQ(regions[0].status, RegionStatus::kObstacleOnSeed);
  EXPECT_EQ(regions[0].A.rows(), 0);
  EXPECT_EQ(regions[0].b.size(), 0);
  EXPECT_EQ(regions[0].vertices.cols(), 0);
  EXPECT_TRUE(regions[0].faces.empty());
}

TEST(StepAllocations, BoxPolytopeIntoAnEarlierBoxAllocatesNothing) {
  Polytope p;
  BoxPolytope(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), -Eigen::Vector3d::Ones(),
              Eigen::Vector3d::Ones(), &p);
  g_allocations = 0;
  g_counting = true;
  BoxPolytope(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Matrix3d::Identity(),
              -Eigen::Vector3d::Constant(0.5), Eigen::Vector3d::Ones(), &p);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  const Polytope q = BoxPolytope(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Matrix3d::Identity(),
                                 -Eigen::Vector3d::Constant(0.5), Eigen::Vector3d::Ones());
  EXPECT_EQ(p.A, q.A);
  EXPECT_EQ(p.b, q.b);
  EXPECT_EQ(p.rows, q.rows);
  EXPECT_EQ(p.vertices, q.vertices);
  EXPECT_EQ(p.faces, q.faces);
  EXPECT_EQ(p.volume, q.volume);
  EXPECT_EQ(p.center, q.center);
}

}  // namespace
}  // namespace spatialchain
