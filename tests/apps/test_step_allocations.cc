// Heap allocations of the spatial-chain controller's Step once warmed up (issue #16), counted
// per phase on shipped scenarios: the simulator builds each observation outside the counted
// region (a wrapping controller counts only the inner Step). Prints the figures per phase and
// the ticks that built their problem afresh (a region beyond its constraint's face slots).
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
#include "spatialchain/sos/collision_constraint.h"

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
int g_builds = 0;  // problems built afresh in the tick (the rest are updated in place)
std::vector<int>* g_tick_builds = nullptr;
void OnProblemBuilt() { ++g_builds; }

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
    g_builds = 0;
    g_allocations = 0;
    internal::spatial_chain_test_hooks.phase = &OnPhase;
    internal::spatial_chain_test_hooks.problem_built = &OnProblemBuilt;
    g_counting = true;
    inner_.Step(obs, &cmd_);
    g_counting = false;
    internal::spatial_chain_test_hooks.phase = nullptr;
    internal::spatial_chain_test_hooks.problem_built = nullptr;
    g_tick[g_phase] += g_allocations.exchange(0);  // Step's own checks after the last phase
    if (g_counts != nullptr) g_counts->push_back(g_tick);
    if (g_tick_builds != nullptr) g_tick_builds->push_back(g_builds);
    if (g_live_check != nullptr) g_live_check(inner_);
    return cmd_;
  }

 public:
  static inline void (*g_live_check)(const SpatialChainController&) = nullptr;

 private:
  SpatialChainController inner_;
  ControlCommand cmd_;
};

struct Counts {
  std::vector<PhaseCounts> per_tick;  // after the warm-up
  std::vector<int> builds;            // per tick after the warm-up: problems built afresh
  int warmup_builds = 0;
  long first_tick = 0;  // allocations of the first tick (the counter sees the step)
  std::string termination;
  EpisodeResult episode;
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
  std::vector<int> builds;
  g_counts = &all;
  g_tick_builds = &builds;
  const EpisodeResult r = RunEpisode(sc, o);
  g_counts = nullptr;
  g_tick_builds = nullptr;
  Counts c;
  c.termination = r.termination;
  c.episode = r;
  if (static_cast<int>(all.size()) > warmup) {
    c.per_tick.assign(all.begin() + warmup, all.end());
    c.builds.assign(builds.begin() + warmup, builds.end());
  }
  if (!all.empty()) c.first_tick = std::accumulate(all[0].begin(), all[0].end(), 0L);
  c.warmup_builds = std::accumulate(
      builds.begin(), builds.begin() + std::min<std::size_t>(warmup, builds.size()), 0);
  // The figures of the issue: allocations per phase over the counted ticks.
  std::printf("%s, %zu ticks after %d:", scenario.c_str(), c.per_tick.size(), warmup);
  for (int p = 0; p < kNumStepPhases; ++p) {
    std::printf(" %s %ld", internal::ToString(static_cast<StepPhase>(p)),
                c.Phase(static_cast<StepPhase>(p)));
  }
  std::printf("; problems built %d in the warm-up, %d after; most in a tick:", c.warmup_builds,
              std::accumulate(c.builds.begin(), c.builds.end(), 0));
  for (int p = 0; p < kNumStepPhases; ++p) {
    long most = 0;
    for (const PhaseCounts& t : c.per_tick) most = std::max(most, t[p]);
    std::printf(" %ld", most);
  }
  std::printf("\n");
  return c;
}

// Once warm, the command, problem, solve and safety phases of a tick allocate nothing, unless
// the tick built its problem afresh (a region with more faces than its constraint has slots
// for: correct, it only allocates); those ticks are few. Perception, regions and the guide
// still allocate (what is left of issue #16): the k-d tree's index is rebuilt for a cloud of
// another size each tick (nanoflann's node pool, the copy of the cloud), the region builder
// works in vectors sized per region (the hull of the half-spaces, the cropped points, the
// polytope's faces), and the guide's map of seen cells grows as the robot moves; they are held
// to per-tick bounds.
struct PhaseBounds {
  long perception, regions, guide;
};

void ExpectStepAllocatesNothing(const Counts& c, int warmup, int max_builds, PhaseBounds bound) {
  int builds = 0;
  for (int i = 0; i < static_cast<int>(c.per_tick.size()); ++i) {
    const PhaseCounts& t = c.per_tick[i];
    const int tick = warmup + i;
    builds += c.builds[i];
    EXPECT_LE(t[static_cast<int>(StepPhase::kPerception)], bound.perception) << "tick " << tick;
    EXPECT_LE(t[static_cast<int>(StepPhase::kRegions)], bound.regions) << "tick " << tick;
    EXPECT_LE(t[static_cast<int>(StepPhase::kGuide)], bound.guide) << "tick " << tick;
    if (c.builds[i] > 0) continue;
    for (StepPhase p :
         {StepPhase::kCommand, StepPhase::kProblem, StepPhase::kSolve, StepPhase::kSafety}) {
      EXPECT_EQ(t[static_cast<int>(p)], 0) << "tick " << tick << " phase " << internal::ToString(p);
    }
  }
  EXPECT_LE(builds, max_builds);
  EXPECT_GE(c.warmup_builds, 1);  // the first tick builds it
  EXPECT_GT(c.first_tick, 0);     // and the counter sees it
}

// Bounds: what these scenarios allocate at most in a tick (seed 1), a little above.
TEST(StepAllocations, ForestStepAllocatesNothing) {
  for (const char* scenario : {"forest_d07.yaml", "forest_d04.yaml"}) {
    const Counts c = CountSteps(scenario, 100, 60);
    ASSERT_EQ(c.per_tick.size(), 60u) << c.termination;
    ExpectStepAllocatesNothing(c, 100, 3, {12, 150, 6});
  }
}

TEST(StepAllocations, MultifacetedStepAllocatesNothing) {
  const Counts c = CountSteps("multifaceted.yaml", 100, 60);
  ASSERT_EQ(c.per_tick.size(), 60u) << c.termination;
  ExpectStepAllocatesNothing(c, 100, 3, {12, 120, 4});
}

// A whole episode builds its problem once: the regions fit their constraints' face slots.
// With no slack the capacity overflows on many ticks, each then building its problem afresh
// (new constraints, a new structure for the backend); the episode is the same tick for tick.
TEST(StepAllocations, CapacityOverflowBuildsAfreshWithTheSameEpisode) {
  std::vector<EpisodeResult> runs;
  std::vector<int> builds;
  for (int slack : {-1, 0}) {
    internal::spatial_chain_test_hooks.face_slack = slack;
    Counts c = CountSteps("forest_d07.yaml", 0, 2000);
    internal::spatial_chain_test_hooks.face_slack = -1;
    builds.push_back(std::accumulate(c.builds.begin(), c.builds.end(), 0));
    runs.push_back(std::move(c.episode));
  }
  EXPECT_EQ(builds[0], 1);
  EXPECT_GT(builds[1], 10);
  EXPECT_EQ(runs[0].termination, "goal reached");
  EXPECT_EQ(runs[1].termination, runs[0].termination);
  EXPECT_EQ(runs[1].steps, runs[0].steps);
  EXPECT_EQ(runs[1].path_length, runs[0].path_length);
  EXPECT_EQ(runs[1].min_clearance, runs[0].min_clearance);
  EXPECT_EQ(runs[1].final_config.x, runs[0].final_config.x);
  EXPECT_EQ(runs[1].final_config.y, runs[0].final_config.y);
  EXPECT_EQ(runs[1].final_config.q, runs[0].final_config.q);
}

// The live problem, updated in place tick after tick, against its snapshot (a fresh build with
// rows for the regions' faces only): the same cost, and the same constraint values and
// derivatives on its active rows (the others neutral), at the tick's guess.
void ExpectLiveEqualsSnapshot(const SpatialChainController& c) {
  static int tick = 0;
  if (++tick % 10 != 0 || c.last_problem() == nullptr) return;
  const StagewiseProblem& live = *c.last_problem();
  const std::shared_ptr<const StagewiseProblem> snap = c.SnapshotProblem();
  ASSERT_TRUE(snap);
  ProblemData ld = CreateProblemData(live), sd = CreateProblemData(*snap);
  const Eigen::VectorXd& us = c.last_guess();
  ASSERT_EQ(us.size(), live.nu_total());
  EXPECT_EQ(Evaluate(live, us, &ld, true, true), Evaluate(*snap, us, &sd, true, true));
  EXPECT_EQ(ld.gradient, sd.gradient);
  EXPECT_EQ(ld.hessian_gn, sd.hessian_gn);
  int j = 0;
  for (int i = 0; i < live.nc_total(); ++i) {
    if (ld.constraints[i] == CollisionConstraint::kNeutralRow &&
        ld.constraint_jacobian.row(i).norm() == 0.0) {
      continue;  // a neutral row (an active row of exactly -1 with no gradient is not met)
    }
    ASSERT_LT(j, snap->nc_total());
    EXPECT_EQ(ld.constraints[i], sd.constraints[j]) << "row " << i;
    EXPECT_EQ(ld.constraint_jacobian.row(i), sd.constraint_jacobian.row(j)) << "row " << i;
    ++j;
  }
  EXPECT_EQ(j, snap->nc_total());
}

TEST(StepAllocations, LiveProblemEqualsItsSnapshot) {
  CountingController::g_live_check = &ExpectLiveEqualsSnapshot;
  const Counts c = CountSteps("multifaceted.yaml", 0, 60);
  CountingController::g_live_check = nullptr;
  EXPECT_EQ(c.per_tick.size(), 60u) << c.termination;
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
