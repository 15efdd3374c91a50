// The continuous URDF-shape ground truth and `audit` (issue 10): contacts between samples,
// floor and self-collision, allowed pairs, URDF shapes rather than sidecar shapes, the motion
// bound, the steps.csv reader, and agreement of an episode with the audit of its log.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "common/error_of.h"
#include "common/finite_differences.h"
#include "spatialchain/formulation/kinematics.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/sim/audit.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/ground_truth.h"
#include "spatialchain/sim/scenario.h"

namespace spatialchain {
namespace {

using testing_util::ErrorOf;

const double truth_tolerance = GroundTruthOptions().contact_tolerance;

// A 0.4 m base box on the floor, a 0.3 m post (link_1) and a 0.4 m box arm (link_2), both
// pitching about y; a small "mast" fixed to the base sits inside the post at rest.
const char* kUrdf = R"(<robot name="folder">
  <link name="base_link"><collision><origin xyz="0 0 0.1"/>
    <geometry><box size="0.4 0.4 0.2"/></geometry></collision></link>
  <joint name="mast_mount" type="fixed"><parent link="base_link"/><child link="mast"/>
    <origin xyz="0 0 0.35"/></joint>
  <link name="mast"><collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.25"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" velocity="2" effort="1"/></joint>
  <link name="link_1"><collision><origin xyz="0 0 0.15"/>
    <geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="3.1" velocity="2" effort="1"/></joint>
  <link name="link_2"><collision><origin xyz="0 0 0.2"/>
    <geometry><box size="0.06 0.06 0.4"/></geometry></collision></link>
</robot>)";

RobotModel Folder(const std::string& sidecar = "") {
  return ParseRobotModel(kUrdf, "folder.urdf", "link_2", sidecar, "folder.sidecar.yaml");
}

GroundTruthOptions Options(int min_samples = 1) {
  GroundTruthOptions o;
  o.urdf_xml = kUrdf;
  o.min_samples = min_samples;
  return o;
}

ChainConfiguration Config(double x, double q1, double q2) {
  ChainConfiguration c;
  c.x = x;
  c.q = Eigen::Vector2d(q1, q2);
  return c;
}

WorldBox Box(const Eigen::Vector3d& center, const Eigen::Vector3d& half, const std::string& label) {
  WorldBox b;
  b.center = center;
  b.half_extents = half;
  b.label = label;
  return b;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sc_ground_truth_" + name)).string();
}

bool HasContact(const std::vector<Contact>& contacts, const std::string& kind,
                const std::string& link, const std::string& other) {
  for (const Contact& c : contacts) {
    if (c.kind == kind && c.link == link && c.other == other) return true;
  }
  return false;
}

TEST(GroundTruth, ThinBoardCrossedInOnePeriodIsFoundBetweenRows) {
  const RobotModel robot = Folder();
  const GroundTruth truth(robot, Options());
  // The base (x ± 0.2) moves 4 m in 0.1 s; the 1 cm board at x = 1.2 lies between the five
  // discrete sub-steps' footprints [0.6, 1.0] and [1.4, 1.8].
  const std::vector<WorldBox> board = {Box({1.2, 0.0, 1.0}, {0.005, 1.0, 1.0}, "board")};
  const ChainConfiguration a = Config(0.0, 0.0, 0.0), b = Config(4.0, 0.0, 0.0);
  for (int s = 0; s <= 5; ++s) {
    ChainConfiguration c = a;
    c.x = 4.0 * s / 5.0;
    EXPECT_FALSE(truth.Check(c, board, 0.02 * s).contact) << "sub-step " << s;
  }
  const std::string csv = TempPath("board.csv");
  {
    std::ofstream out(csv);
    out << "t,x,y,yaw,q1,q2\n0.0,0,0,0,0,0\n0.1,4,0,0,0,0\n";
  }
  const AuditResult r = AuditTrajectory(robot, board, ReadStepsCsv(csv, 2), Options(5));
  ASSERT_FALSE(r.contacts.empty());
  const Contact& c = r.contacts.front();
  EXPECT_EQ(c.kind, "obstacle");
  EXPECT_EQ(c.link, "base_link");
  EXPECT_EQ(c.other, "board");
  // The base's front face (x + 0.2) meets the board's near face (1.195) at x = 0.995.
  EXPECT_NEAR(c.time, 0.1 * 0.995 / 4.0, 1e-4);
  EXPECT_GT(r.checked_intervals, 6);
  EXPECT_EQ(r.rows, 2);
  // The same crossing 0.3 m beside the board (which ends at y = ±1): nothing.
  const std::vector<WorldBox> beside = {Box({1.2, 1.55, 1.0}, {0.005, 1.0, 1.0}, "board")};
  EXPECT_TRUE(truth.CheckMotion(LinearMotion(a, 0.0, b, 0.1), beside).contacts.empty());
}

TEST(GroundTruth, ArmLinkOnTheFloorIsAContactTheBaseIsNot) {
  const RobotModel robot = Folder();
  const GroundTruth truth(robot, Options());
  // At rest the base box stands on z = 0: allowed.
  EXPECT_FALSE(truth.Check(Config(0, 0, 0), {}, 0.0).contact);
  // Post forward, arm straight down at x = 0.3 (clear of the base): link_2 reaches z = -0.15.
  const ClearanceReport r = truth.Check(Config(0, M_PI / 2, M_PI / 2), {}, 0.0);
  ASSERT_TRUE(r.contact);
  EXPECT_EQ(r.kind, "floor");
  EXPECT_EQ(r.link, "link_2");
  EXPECT_EQ(r.contacts.size(), 1u);
  // Lowering the arm continuously: the contact is found when link_2's tip reaches the floor.
  const Motion m = LinearMotion(Config(0, M_PI / 2, 0), 0.0, Config(0, M_PI / 2, M_PI / 2), 1.0);
  const ClearanceReport swept = truth.CheckMotion(m, {});
  ASSERT_TRUE(swept.contact);
  EXPECT_EQ(swept.kind, "floor");
  // Tip corner (0.4 along, 0.03 aside) below the joint at z = 0.25: 0.4 sin θ + 0.03 cos θ = 0.25.
  double theta = 0.0;
  while (0.4 * std::sin(theta) + 0.03 * std::cos(theta) < 0.25) theta += 1e-5;
  EXPECT_NEAR(swept.time, theta / (M_PI / 2), 2e-3);
}

TEST(GroundTruth, FoldedArmCollidesWithTheBaseAdjacentLinksAreAllowed) {
  const RobotModel robot = Folder();
  const GroundTruth truth(robot, Options());
  // Adjacent through a joint, and mast–post (in contact at the neutral posture).
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"base_link", "link_1"}, {"base_link", "mast"}, {"link_1", "link_2"}, {"link_1", "mast"}};
  EXPECT_EQ(truth.allowed_pairs(), expected);
  // At rest link_1 touches link_2 at j2 and the mast: no contact reported.
  EXPECT_FALSE(truth.Check(Config(0, 0, 0), {}, 0.0).contact);
  // Fold link_2 back down into the base box.
  const ClearanceReport r = truth.Check(Config(0, 0, 3.0), {}, 0.0);
  ASSERT_TRUE(r.contact);
  EXPECT_TRUE(HasContact(r.contacts, "self", "link_2", "base_link"));
  for (const Contact& c : r.contacts) EXPECT_NE(c.link + c.other, "link_2link_1");
  // Folding over one second: the contact comes during the motion, not at its start.
  const ClearanceReport swept =
      truth.CheckMotion(LinearMotion(Config(0, 0, 0), 0.0, Config(0, 0, 3.0), 1.0), {});
  ASSERT_TRUE(swept.contact);
  EXPECT_EQ(swept.kind, "self");
  EXPECT_GT(swept.time, 0.5);
  EXPECT_LT(swept.time, 1.0);
  // The sidecar allows link_2 on the base and the mast: the fold is no contact any more.
  const RobotModel allowed = Folder("allowed_collisions: [[base_link, link_2], [link_2, mast]]\n");
  EXPECT_FALSE(GroundTruth(allowed, Options()).Check(Config(0, 0, 3.0), {}, 0.0).contact);
}

TEST(GroundTruth, SidecarAllowedCollisionsAreValidated) {
  EXPECT_NE(ErrorOf([] {
              Folder("allowed_collisions: [[base_link, gripper]]\n");
            }).find("allowed_collisions[0]: the URDF has no link named 'gripper'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Folder("allowed_collisions: [[link_2, link_2]]\n");
            }).find("cannot be paired with itself"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Folder("allowed_collisions: [base_link, link_2]\n");
            }).find("allowed_collisions[0]: expected a list of [linkA, linkB] pairs"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Folder("allowed_collisions: {a: b}\n"); }).find("folder.sidecar.yaml"),
            std::string::npos);
}

TEST(GroundTruth, UsesTheUrdfShapesNotTheSidecarShapes) {
  // The controller plans link_2 as a 3 cm sphere at the joint; the URDF box reaches z = 0.95.
  const RobotModel robot = Folder(
      "links:\n  link_2:\n    replace_urdf_shapes: true\n"
      "    shapes: [{type: sphere, radius: 0.03}]\n");
  ASSERT_EQ(robot.bodies[2].shapes.size(), 1u);
  ASSERT_EQ(robot.bodies[2].shapes[0].shape.kind(), ShapeKind::kSphere);
  const std::vector<WorldBox> lid = {Box({0.0, 0.0, 1.0}, {0.1, 0.1, 0.1}, "lid")};
  const ClearanceReport r = GroundTruth(robot, Options()).Check(Config(0, 0, 0), lid, 0.0);
  ASSERT_TRUE(r.contact);
  EXPECT_EQ(r.link, "link_2");
  EXPECT_EQ(r.obstacle, "lid");
  // 5 cm lower the lid still misses the sphere (at z = 0.55) by far: the URDF box decided.
  std::vector<Eigen::Isometry3d> bodies;
  ForwardKinematics(robot, Config(0, 0, 0), &bodies, nullptr);
  EXPECT_GT((bodies[2].translation() - lid[0].center).norm() - 0.03 - 0.1 * std::sqrt(3.0), 0.1);
}

// Random motions of the folder among random boxes: every contact that a dense uniform sampling
// sees is found by conservative advancement, never later; its contacts are real. (The dense
// sampling uses a tolerance below half the advancement's, which certifies distances > tol / 2.)
TEST(GroundTruth, ConservativeAdvancementMissesNothingDenseSamplingFinds) {
  const RobotModel robot = Folder();
  const GroundTruth truth(robot, Options());
  GroundTruthOptions fine = Options();
  fine.contact_tolerance = 0.2 * truth_tolerance;
  const GroundTruth dense_truth(robot, fine);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int dense_contacts = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<WorldBox> boxes;
    for (int k = 0; k < 4; ++k) {
      boxes.push_back(Box({0.8 * u(rng), 0.8 * u(rng), 0.6 + 0.5 * u(rng)},
                          Eigen::Vector3d::Constant(0.03 + 0.02 * u(rng)),
                          "box" + std::to_string(k)));
    }
    ChainConfiguration a = Config(0.3 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
    a.y = 0.3 * u(rng);
    a.yaw = u(rng);
    ChainConfiguration b = Config(a.x + 0.5 * u(rng), a.q[0] + u(rng), a.q[1] + u(rng));
    b.y = a.y + 0.5 * u(rng);
    b.yaw = a.yaw + u(rng);
    const ClearanceReport ca = truth.CheckMotion(LinearMotion(a, 0.0, b, 1.0), boxes);
    const int n = 400;
    for (int s = 0; s <= n; ++s) {
      ChainConfiguration c;
      LinearMotion(a, 0.0, b, 1.0).at(s / double(n), &c);
      const ClearanceReport d = dense_truth.Check(c, boxes, s / double(n));
      for (const Contact& k : d.contacts) {
        ++dense_contacts;
        bool found = false;
        for (const Contact& f : ca.contacts) {
          found |= f.kind == k.kind && f.link == k.link && f.other == k.other &&
                   f.time <= k.time + 1e-12;
        }
        EXPECT_TRUE(found) << "trial " << trial << ": " << k.kind << " " << k.link << " / "
                           << k.other << " at " << k.time;
      }
    }
    for (const Contact& f : ca.contacts) {
      ChainConfiguration c;
      LinearMotion(a, 0.0, b, 1.0).at(f.time, &c);
      EXPECT_TRUE(HasContact(truth.Check(c, boxes, f.time).contacts, f.kind, f.link, f.other));
    }
  }
  EXPECT_GT(dense_contacts, 20);  // the trials do touch
}

// The motion bound holds: finite-difference speeds of the corners of link_2 stay below it.
TEST(GroundTruth, SpeedBoundBoundsEveryPointOfTheLink) {
  const RobotModel robot = Folder();
  const GroundTruth truth(robot, Options());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    ChainConfiguration a = Config(u(rng), 3 * u(rng), 3 * u(rng));
    a.yaw = 3 * u(rng);
    ChainConfiguration b = Config(a.x + u(rng), a.q[0] + 2 * u(rng), a.q[1] + 2 * u(rng));
    b.y = u(rng);
    b.yaw = a.yaw + 2 * u(rng);
    const Motion m = LinearMotion(a, 0.0, b, 1.0);
    const double bound = truth.SpeedBound("link_2", m);
    const double t = 0.5 + 0.4 * u(rng);
    // The eight corners of link_2 at time t, stacked; their velocities by the checker.
    const auto corners = [&](const Eigen::VectorXd& time) {
      ChainConfiguration c;
      m.at(time[0], &c);
      std::vector<Eigen::Isometry3d> poses;
      ForwardKinematics(robot, c, &poses, nullptr);
      Eigen::VectorXd points(24);
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d local((corner & 1 ? 0.03 : -0.03), (corner & 2 ? 0.03 : -0.03),
                                    (corner & 4 ? 0.4 : 0.0));
        points.segment<3>(3 * corner) = poses[2] * local;
      }
      return points;
    };
    const Eigen::MatrixXd velocity =
        testing_util::EuclideanDifferences(corners, Eigen::VectorXd::Constant(1, t)).Central();
    for (int corner = 0; corner < 8; ++corner) {
      EXPECT_LE(velocity.col(0).segment(3 * corner, 3).norm(), bound * (1 + 1e-6))
          << "trial " << trial;
    }
  }
}

TEST(Audit, BadStepsCsvNamesFileLineAndColumn) {
  auto write = [](const std::string& name, const std::string& text) {
    const std::string path = TempPath(name);
    std::ofstream(path) << text;
    return path;
  };
  const std::string missing = write("missing.csv", "t,x,y,yaw,q1\n0,0,0,0,0\n");
  EXPECT_NE(ErrorOf([&] { ReadStepsCsv(missing, 2); }).find(missing + ":1: missing column 'q2'"),
            std::string::npos);
  const std::string extra = write("extra.csv", "t,x,y,yaw,q1,q2,q3\n0,0,0,0,0,0,0\n");
  EXPECT_NE(ErrorOf([&] { ReadStepsCsv(extra, 2); }).find(extra + ":1:17: column 'q3'"),
            std::string::npos);
  const std::string nan = write("nan.csv", "t,x,y,yaw,q1,q2\n0,0,0,0,0,0\n0.1,0,abc,0,0,0\n");
  EXPECT_NE(ErrorOf([&] {
              ReadStepsCsv(nan, 2);
            }).find(nan + ":3:7: column y: 'abc' is not a finite number"),
            std::string::npos);
  const std::string back = write("back.csv", "t,x,y,yaw,q1,q2\n0.2,0,0,0,0,0\n0.1,0,0,0,0,0\n");
  EXPECT_NE(ErrorOf([&] { ReadStepsCsv(back, 2); }).find(back + ":3:1: t = 0.1 does not increase"),
            std::string::npos);
  const std::string shorter = write("short.csv", "t,x,y,yaw,q1,q2\n0,0,0,0,0\n");
  EXPECT_NE(ErrorOf([&] { ReadStepsCsv(shorter, 2); }).find(shorter + ":2: expected at least 6"),
            std::string::npos);
  const std::string ok = write("ok.csv", "t,x,y,yaw,q1,q2,u0\n0,1,2,3,4,5,9\n0.1,1,2,3,4,6,9\n");
  const LoggedTrajectory log = ReadStepsCsv(ok, 2);
  ASSERT_EQ(log.t.size(), 2u);
  EXPECT_EQ(log.configs[1].q[1], 6.0);
  EXPECT_EQ(log.configs[0].yaw, 3.0);
}

// dynamic.yaml ends in a contact today: the episode's contact and the audit of its steps.csv
// (replayed linearly between rows) agree.
TEST(Audit, AgreesWithTheEpisodeOnDynamicScenario) {
  const Scenario sc = LoadScenario(std::string(SC_SOURCE_DIR) + "/data/scenarios/dynamic.yaml");
  EpisodeOptions options;
  options.max_steps = 400;
  const EpisodeResult r = RunEpisode(sc, options);
  const std::string csv = TempPath("dynamic_steps.csv");
  WriteEpisodeStepsCsv(r, csv);
  const AuditResult audit = AuditScenarioLog(sc, csv);
  EXPECT_EQ(audit.rows, r.steps + 1);
  EXPECT_GT(audit.checked_intervals, r.steps);
  ASSERT_EQ(r.contact, !audit.contacts.empty()) << r.termination;
  if (r.contact) {
    const Contact& first = audit.contacts.front();
    EXPECT_EQ(first.kind, r.contact_kind);
    EXPECT_EQ(first.link, r.contact_link);
    EXPECT_EQ(first.other, r.contact_obstacle);
    EXPECT_NEAR(first.time, r.contact_time, 1e-3);
  }
  std::cout << "dynamic: " << r.termination << ", " << r.steps << " steps, " << r.checked_intervals
            << " intervals, " << r.ground_truth_ms / std::max(1, r.steps)
            << " ms ground truth per period\n";
}

}  // namespace
}  // namespace spatialchain
