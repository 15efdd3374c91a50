// Forest episodes (SetForestEpisode) and the new controller keys of the scenario schema.
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";

using testing_util::ErrorOf;

bool SameBoxes(const std::vector<WorldBox>& a, const std::vector<WorldBox>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].center != b[i].center || a[i].half_extents != b[i].half_extents) return false;
  }
  return true;
}

long ForestCount(double density, const ForestGenerator& g) {
  return std::lround(density * g.size.x() * g.size.y());
}

TEST(ForestEpisode, DensityAndPairsReplaceTheForestAndTheTask) {
  Scenario sc = LoadScenario(kScenarios + "forest_d04.yaml");
  ASSERT_TRUE(sc.forest.has_value());
  ASSERT_DOUBLE_EQ(sc.forest->size.x() * sc.forest->size.y(), 200.0);
  const long before_cubes = ForestCount(sc.forest->density, *sc.forest);  // 0.4 · 200 = 80
  ASSERT_EQ(before_cubes, 80);
  ASSERT_GE(static_cast<long>(sc.obstacles.size()), before_cubes);
  const long explicit_count = static_cast<long>(sc.obstacles.size()) - before_cubes;

  const auto pairs = ForestStartGoalPairs();
  ASSERT_EQ(pairs.size(), 3u);
  for (int pair = 0; pair < 3; ++pair) {
    SCOPED_TRACE("pair " + std::to_string(pair));
    Scenario s = sc;
    SetForestEpisode(&s, 0.7, pair);
    EXPECT_DOUBLE_EQ(s.forest->density, 0.7);
    EXPECT_EQ(static_cast<long>(s.obstacles.size()), explicit_count + std::lround(0.7 * 20 * 10));
    EXPECT_EQ(static_cast<long>(s.obstacles.size()), explicit_count + 140);
    const auto& [start, goal] = pairs[static_cast<std::size_t>(pair)];
    EXPECT_DOUBLE_EQ(s.task.start_base.x(), start.x());
    EXPECT_DOUBLE_EQ(s.task.start_base.y(), start.y());
    EXPECT_NEAR(s.task.start_base.z(), std::atan2(goal.y() - start.y(), goal.x() - start.x()),
                1e-12);
    EXPECT_TRUE(s.task.goal.isApprox(goal));
    ASSERT_EQ(s.task.reference.size(), 2u);
    EXPECT_TRUE(s.task.reference[0].head<2>().isApprox(start));
    EXPECT_TRUE(s.task.reference[1].head<2>().isApprox(goal));
    // The cubes are the forest for the new pair (keep-out discs about its start and goal).
    const std::vector<WorldBox> cubes(s.obstacles.begin() + explicit_count, s.obstacles.end());
    EXPECT_TRUE(SameBoxes(cubes, GenerateForest(*s.forest, start, goal)));
    for (const WorldBox& b : cubes) {
      EXPECT_GE((b.center.head<2>() - start).norm(), s.forest->keep_out - 1e-12);
      EXPECT_GE((b.center.head<2>() - goal).norm(), s.forest->keep_out - 1e-12);
    }
    // Density 0 keeps the density; pair −1 keeps the task; both again give the same boxes.
    Scenario again = s;
    SetForestEpisode(&again, 0.0, -1);
    EXPECT_TRUE(SameBoxes(again.obstacles, s.obstacles));
    EXPECT_EQ(again.task.start_base, s.task.start_base);
    EXPECT_EQ(again.task.goal, s.task.goal);
  }
  // Pair 1's yaw points up the diagonal (8 m up over 19 m).
  Scenario diag = sc;
  SetForestEpisode(&diag, 0.0, 1);
  EXPECT_NEAR(diag.task.start_base.z(), std::atan2(8.0, 19.0), 1e-12);
  EXPECT_EQ(static_cast<long>(diag.obstacles.size()), explicit_count + before_cubes);

  // Pair −1: only the density changes, the task stays.
  Scenario keep = sc;
  SetForestEpisode(&keep, 0.7, -1);
  EXPECT_EQ(static_cast<long>(keep.obstacles.size()), explicit_count + 140);
  EXPECT_EQ(keep.task.start_base, sc.task.start_base);
  EXPECT_EQ(keep.task.goal, sc.task.goal);
  ASSERT_EQ(keep.task.reference.size(), sc.task.reference.size());
  // And back to 0.4: exactly the original forest.
  SetForestEpisode(&keep, 0.4, -1);
  EXPECT_TRUE(SameBoxes(keep.obstacles, sc.obstacles));
}

TEST(ForestEpisode, ExplicitObstaclesStay) {
  Scenario sc = ParseScenario(R"(
world:
  obstacles: [{center: [10, 5, 1.5], size: [0.5, 0.5, 3], label: pillar},
              {center: [12, 3, 0.1], size: [0.2, 0.2, 0.2], label: cube}]
  forest: {density: 0.4, seed: 3}
task: {start: {base: [0.5, 5, 0]}, goal: [19.5, 5]}
)",
                              "explicit.yaml");
  ASSERT_EQ(sc.obstacles.size(), 82u);
  SetForestEpisode(&sc, 0.7, 2);
  ASSERT_EQ(sc.obstacles.size(), 142u);
  EXPECT_EQ(sc.obstacles[0].label, "pillar");
  EXPECT_EQ(sc.obstacles[1].center, Eigen::Vector3d(12, 3, 0.1));
  SetForestEpisode(&sc, 0.25, 0);
  EXPECT_EQ(sc.obstacles.size(), 52u);
  EXPECT_EQ(sc.obstacles[0].label, "pillar");
}

TEST(ForestEpisode, BadPairsAndScenariosWithoutAForestThrow) {
  const Scenario sc = LoadScenario(kScenarios + "forest_d04.yaml");
  for (int pair : {3, -2, 100}) {
    Scenario s = sc;
    const std::string e = ErrorOf([&] { SetForestEpisode(&s, 0.7, pair); });
    EXPECT_FALSE(e.empty()) << "pair " << pair << " accepted";
    EXPECT_NE(e.find(std::to_string(pair)), std::string::npos) << e;
    // Refused before anything changed.
    EXPECT_TRUE(SameBoxes(s.obstacles, sc.obstacles)) << "pair " << pair;
    EXPECT_EQ(s.task.start_base, sc.task.start_base);
  }
  Scenario demo = LoadScenario(kScenarios + "demo_forest.yaml");
  ASSERT_FALSE(demo.forest.has_value());
  const std::size_t n = demo.obstacles.size();
  for (int pair : {-1, 0, 1}) {
    const std::string e = ErrorOf([&] { SetForestEpisode(&demo, 0.7, pair); });
    EXPECT_NE(e.find("forest"), std::string::npos) << "pair " << pair << ": '" << e << "'";
  }
  EXPECT_EQ(demo.obstacles.size(), n);
  EXPECT_THROW(SetForestEpisode(nullptr, 0.7, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// New controller keys.

std::string ParseError(const std::string& yaml) {
  return ErrorOf([&] { ParseScenario(yaml, "case.yaml"); });
}

TEST(ScenarioControllerKeys, NewKeysAreReadAndValidated) {
  const std::string goal = "task: {goal: [1, 0]}\n";
  // Defaults.
  const Scenario d = ParseScenario(goal, "case.yaml");
  const ControllerSettings defaults;
  EXPECT_EQ(d.controller.collision_form, defaults.collision_form);
  EXPECT_EQ(d.controller.keep_link_inside, defaults.keep_link_inside);
  EXPECT_EQ(d.controller.guide_distance, defaults.guide_distance);
  EXPECT_EQ(d.controller.guide_resolution, defaults.guide_resolution);
  EXPECT_EQ(d.controller.guide_memory, defaults.guide_memory);

  // Accepted values.
  for (const std::string form : {"vertices", "faces", "alpha"}) {
    const Scenario s = ParseScenario(goal + "controller: {collision_form: " + form + "}\n", "c.yaml");
    EXPECT_EQ(s.controller.collision_form, ParseCollisionForm(form));
  }
  Scenario s = ParseScenario(goal +
                                 "controller: {keep_link_inside: false, guide_distance: 0,"
                                 " guide_resolution: 0.05, guide_margin: 0.05,"
                                 " guide_arm_half_width: 0.3, guide_memory: 0}\n",
                             "c.yaml");
  EXPECT_FALSE(s.controller.keep_link_inside);
  EXPECT_EQ(s.controller.guide_distance, 0.0);
  EXPECT_DOUBLE_EQ(s.controller.guide_resolution, 0.05);
  EXPECT_DOUBLE_EQ(s.controller.guide_margin, 0.05);
  EXPECT_DOUBLE_EQ(s.controller.guide_arm_half_width, 0.3);
  EXPECT_EQ(s.controller.guide_memory, 0.0);
  s = ParseScenario(goal + "controller: {keep_link_inside: true, guide_distance: 3.5}\n", "c.yaml");
  EXPECT_TRUE(s.controller.keep_link_inside);
  EXPECT_DOUBLE_EQ(s.controller.guide_distance, 3.5);

  // Refused values name the field.
  struct Case {
    std::string yaml, key;
  };
  const std::vector<Case> cases = {
      {"controller: {keep_link_inside: maybe}\n", "controller.keep_link_inside"},
      {"controller: {keep_link_inside: 2}\n", "controller.keep_link_inside"},
      {"controller: {guide_distance: -1}\n", "controller.guide_distance"},
      {"controller: {guide_distance: .nan}\n", "controller.guide_distance"},
      {"controller: {guide_resolution: 0}\n", "controller.guide_resolution"},
      {"controller: {guide_margin: -0.1}\n", "controller.guide_margin"},
      {"controller: {guide_arm_half_width: -0.1}\n", "controller.guide_arm_half_width"},
      {"controller: {guide_memory: -1}\n", "controller.guide_memory"},
      // The reactive detour keys were replaced by the local guide: refused as unknown keys.
      {"controller: {detour_check_length: 1.5}\n", "detour_check_length"},
      {"controller: {detour_max_steps: 13}\n", "detour_max_steps"},
      {"controller: {collision_form: spheres}\n", "controller.collision_form"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.yaml);
    const std::string e = ParseError(goal + c.yaml);
    ASSERT_FALSE(e.empty()) << "accepted";
    EXPECT_EQ(e.rfind("case.yaml", 0), 0u) << e;
    EXPECT_NE(e.find(c.key), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace spatialchain
