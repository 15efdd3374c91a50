// The second robot in the closed loop: forest_panda.yaml (the 0.7 forest with the 7-DOF Panda
// arm on the same base) runs one seed to the goal with no ground-truth contact, and
// SetScenarioRobot (experiment --robot) puts another robot into a scenario.
#include <string>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

const std::string kScenarios = std::string(SC_SOURCE_DIR) + "/data/scenarios/";
const std::string kPanda = std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf";

using testing_util::ErrorOf;

TEST(PandaScenario, ForestPandaNamesTheTenStageRobot) {
  const Scenario sc = LoadScenario(kScenarios + "forest_panda.yaml");
  EXPECT_NE(sc.robot_urdf.find("panda_mobile.urdf"), std::string::npos) << sc.robot_urdf;
  EXPECT_EQ(sc.task.start_joints.size(), 0);  // the robot's home posture
  EXPECT_EQ(LoadRobotModel(sc.robot_urdf).num_stages(), 10);
  ASSERT_TRUE(sc.forest.has_value());
  EXPECT_DOUBLE_EQ(sc.forest->density, 0.7);
}

TEST(PandaScenario, SetScenarioRobotReplacesRobotAndStartPosture) {
  Scenario sc = LoadScenario(kScenarios + "forest_d07.yaml", 5u);
  const Scenario before = sc;
  ASSERT_EQ(sc.task.start_joints.size(), 6);
  SetScenarioRobot(&sc, kPanda);
  EXPECT_EQ(sc.robot_urdf, kPanda);
  EXPECT_EQ(sc.task.start_joints.size(), 0);
  EXPECT_EQ(sc.task.goal, before.task.goal);
  EXPECT_EQ(sc.obstacles.size(), before.obstacles.size());
  const std::string e = ErrorOf([&] { SetScenarioRobot(&sc, "no_such_robot.urdf"); });
  EXPECT_NE(e.find("no_such_robot.urdf"), std::string::npos) << e;
  EXPECT_EQ(sc.robot_urdf, kPanda);  // unchanged after the failed call
}

// One seed of the forest with the Panda, closed loop, ideal sensor: goal reached, no contact.
TEST(PandaScenario, ForestSeedReachesGoalWithoutContact) {
  const Scenario sc = LoadScenario(kScenarios + "forest_panda.yaml", 3u);
  EpisodeOptions o;
  o.record_steps = false;
  const EpisodeResult r = RunEpisode(sc, o);
  EXPECT_FALSE(r.contact) << r.termination << " " << r.contact_kind << " " << r.contact_body << " "
                          << r.contact_obstacle << " at " << r.contact_time << " s";
  EXPECT_TRUE(r.success) << r.termination << " after " << r.time << " s";
}

}  // namespace
}  // namespace spatialchain
