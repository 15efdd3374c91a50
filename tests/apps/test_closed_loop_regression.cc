// Closed-loop regressions: problems snapped from a run, the reactive carrot detour around a cube
// on the reference, and a forest episode that used to stall in front of a cube.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spatialchain/compare/closed_loop_problems.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";

TEST(ClosedLoopProblems, SnapsConstrainedProblemsThatAlddpSolves) {
  const Scenario sc = LoadScenario(kScenarios + "demo_forest.yaml");
  SnapOptions o;
  o.every = 5;
  o.max_problems = 4;
  ASSERT_TRUE(o.IsValid(nullptr));
  const std::vector<NamedProblem> problems = SnapClosedLoopProblems(sc, o);
  ASSERT_GE(problems.size(), 1u);
  ASSERT_LE(problems.size(), 4u);
  const auto solver = MakeSolver("alddp");
  ASSERT_NE(solver, nullptr);
  for (const NamedProblem& p : problems) {
    SCOPED_TRACE(p.name);
    EXPECT_EQ(p.name.rfind("t=", 0), 0u) << p.name;
    ASSERT_NE(p.problem, nullptr);
    EXPECT_GT(p.problem->nc_total(), 0);  // the collision constraints came along
    ASSERT_EQ(p.initial_guess.size(), p.problem->nu_total());
    EXPECT_TRUE(p.initial_guess.allFinite());
    std::string why;
    ASSERT_TRUE(solver->Supports(*p.problem, &why)) << why;
    const SolveResult r = solver->Solve(*p.problem, p.initial_guess, SolverOptions{});
    EXPECT_TRUE(r.solved() || r.max_violation <= 1e-4)
        << ToString(r.status) << " " << r.message << " violation " << r.max_violation;
    EXPECT_LE(r.max_violation, 1e-4) << ToString(r.status);
  }
  // Names are distinct ticks.
  for (std::size_t i = 1; i < problems.size(); ++i) {
    EXPECT_NE(problems[i].name, problems[i - 1].name);
  }
}

// The first multifaceted ticks: the tool target is out of reach in one tick, no collision row
// is near, and the residual's curvature that Gauss-Newton lacks made iLQR crawl (77, 86, 91
// iterations at t = 0, 0.2, 0.3 s, 263 for the four, before alddp set μ from the curvature
// missed along the full step). Snapped from an nlopt run: the problems do not depend on alddp.
TEST(ClosedLoopProblems, MultifacetedStartNeedsFewAlddpIterations) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml");
  SnapOptions o;
  o.every = 2;
  o.max_problems = 4;
  o.backend = "nlopt";
  const std::vector<NamedProblem> problems = SnapClosedLoopProblems(sc, o);
  ASSERT_EQ(problems.size(), 4u);
  const auto solver = MakeSolver("alddp");
  SolverOptions so;
  so.max_iterations = 100;
  int total = 0;
  for (const NamedProblem& p : problems) {
    SCOPED_TRACE(p.name);
    const SolveResult r = solver->Solve(*p.problem, p.initial_guess, so);
    ASSERT_TRUE(r.solved()) << r.BriefReport();
    EXPECT_LE(r.iterations, 50);
    total += r.iterations;
  }
  EXPECT_LE(total, 120);
}

TEST(ClosedLoopProblems, BadOptionsThrow) {
  const Scenario sc = LoadScenario(kScenarios + "demo_forest.yaml");
  for (const auto& edit : std::vector<void (*)(SnapOptions*)>{
           [](SnapOptions* o) { o->every = 0; }, [](SnapOptions* o) { o->every = -3; },
           [](SnapOptions* o) { o->max_problems = 0; }, [](SnapOptions* o) { o->first = -1; }}) {
    SnapOptions o;
    edit(&o);
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    EXPECT_THROW(SnapClosedLoopProblems(sc, o), std::invalid_argument);
  }
}

TEST(ClosedLoopRegression, DemoForestDetoursAroundTheFloorCube) {
  const Scenario sc = LoadScenario(kScenarios + "demo_forest.yaml");
  // The floor cube lies on the straight reference (y = 2) between start and goal.
  bool on_reference = false;
  for (const WorldBox& b : sc.obstacles) {
    on_reference |= b.center.z() - b.half_extents.z() < 0.05 &&
                    std::abs(b.center.y() - sc.task.start_base.y()) < b.half_extents.y() + 0.1 &&
                    b.center.x() > sc.task.start_base.x() && b.center.x() < sc.task.goal.x();
  }
  ASSERT_TRUE(on_reference) << "the scenario changed: no floor cube on the reference";
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination;
  EXPECT_GT(r.min_clearance, 0.0);
  // The carrot detoured at least once (the cube blocks the straight corridor).
  double max_detour = 0.0;
  for (const StepRecord& s : r.log) max_detour = std::max(max_detour, std::abs(s.detour_deg));
  EXPECT_GT(max_detour, 0.0);
}

TEST(ClosedLoopRegression, ForestPair1Seed1003DoesNotStall) {
  Scenario sc = LoadScenario(kScenarios + "forest_d04.yaml", 1003u);
  SetForestEpisode(&sc, 0.0, 1);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
}

// Pair 1, seed 11019 of the 0.7 forest: the base sat on the ridge between two routes of the
// local guide and turned back and forth for good (dwell time now); with the dwell but planes
// held at the link (BandPolicy::kHoldAtLink) the bracelet link crept through the shift band and
// touched a cube between its samples.
TEST(ClosedLoopRegression, ForestD07Pair1Seed11019NeitherOscillatesNorTouches) {
  Scenario sc = LoadScenario(kScenarios + "forest_d07.yaml", 11019u);
  SetForestEpisode(&sc, 0.0, 1);
  ASSERT_EQ(sc.controller.region_band_policy, BandPolicy::kKeepShift);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
  EXPECT_GT(r.min_clearance, 0.01);
}

// Seed 2 of the multifaceted task used to stall for good on the top → middle layer move: the
// straight reference crosses the 0.80 m board (the tool pressed on it), and once alddp ran into
// its iteration limit every tick restarted the same unfinished solve from standing still. The
// tool guide leads the carrot out of the layer and around the board; cut-short solves return
// their best feasible iterate and the next tick resumes from the last one.
TEST(ClosedLoopRegression, MultifacetedSeed2ReachesTheMiddleLayer) {
  const Scenario sc = LoadScenario(kScenarios + "multifaceted.yaml", 2u);
  ASSERT_TRUE(sc.controller.tool_guide);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s, stages "
                         << r.stages_reached;
  EXPECT_EQ(r.stages_reached, 3);
  // The guide detoured the tool carrot (the straight segment runs through the board).
  double max_detour = 0.0;
  for (const StepRecord& s : r.log) max_detour = std::max(max_detour, std::abs(s.detour_deg));
  EXPECT_GT(max_detour, 20.0);
}

// The shipped columns forest (walls for base and arm alike) on its own seed.
TEST(ClosedLoopRegression, ShippedColumnsForestReachesTheGoal) {
  const Scenario sc = LoadScenario(kScenarios + "forest_columns.yaml");
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_body << " " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
}

// A columns episode (pair 1, seed 1002) where the guide detours ~110° from the reference into
// a gap the base cannot pass: the pocket used to be placed along the reference, off the guided
// route, so after each back-off the guide led the base into the same gap (22 stuck events, the
// time limit). With the pocket where the base was heading it leaves after one event.
TEST(ClosedLoopRegression, PocketBlocksTheGuidedRouteNotTheReference) {
  Scenario sc = LoadScenario(kScenarios + "forest_columns.yaml", 1002u);
  SetForestEpisode(&sc, 0.0, 1);
  const EpisodeResult r = RunEpisode(sc);
  EXPECT_FALSE(r.contact) << r.contact_body << " with " << r.contact_obstacle;
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
  EXPECT_GE(r.stuck_events, 1);  // the gap still stops it once: the case is exercised
  EXPECT_LE(r.stuck_events, 3);
}

// The default lidar (±44°, 1 cm noise) loses a cube from its cloud as the cube's elevation from
// the scanner passes 45° (the upright arm rises above it): forest 0.7, pair 0, seed 10003 drove
// `bicep_link` into a cube it no longer saw. With perception.memory the regions keep what was
// seen in the last 15 s and the episode ends at the goal.
TEST(ClosedLoopRegression, LidarBlindConeIsCoveredByTheCloudMemory) {
  for (const char* memory : {"0", "15"}) {
    SCOPED_TRACE(std::string("memory ") + memory);
    Scenario sc = LoadScenario(
        kScenarios + "forest_d07.yaml", 10003u,
        {{"perception.sensor", "{kind: lidar, range_noise: 0.01}"}, {"perception.memory", memory}});
    SetForestEpisode(&sc, 0.7, 0);
    const EpisodeResult r = RunEpisode(sc);
    if (std::string(memory) == "0") {
      EXPECT_TRUE(r.contact) << "the blind-cone contact is gone: the case no longer tests memory";
    } else {
      EXPECT_FALSE(r.contact) << r.contact_body << " with " << r.contact_obstacle;
      EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
    }
  }
}

}  // namespace
}  // namespace spatialchain
