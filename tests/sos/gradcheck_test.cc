// `spatialchain gradcheck` through its library (sos/gradcheck.h): the shipped robot and a
// sidecar-less URDF pass for every problem set, collision form and α method; a wrong
// derivative injected into one model is found and named; samples replay.
#include "spatialchain/sos/gradcheck.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/formulation/robot_loader.h"
#include "spatialchain/formulation/spatial_chain.h"

namespace spatialchain {
namespace {

const std::string kGen3 = std::string(SC_SOURCE_DIR) + "/data/robots/gen3_mobile.urdf";
const std::string kTestArm = std::string(SC_SOURCE_DIR) + "/tests/data/test_arm.urdf";
const std::string kPanda = std::string(SC_SOURCE_DIR) + "/data/robots/panda_mobile.urdf";

std::vector<CheckableModel> AllModels(const RobotModel& robot, const GradcheckOptions& o) {
  std::vector<CheckableModel> models;
  for (const auto& set : ProblemSetNames()) {
    for (const NamedProblem& p : MakeProblemSet(robot, set)) {
      for (auto& m : ProblemModels(p.name, p.problem, o)) models.push_back(std::move(m));
    }
  }
  return models;
}

std::string Failures(const GradcheckReport& r) {
  std::string out;
  for (const auto& m : r.models) {
    if (!m.pass) {
      out += m.problem + "/" + m.name + " stage " + std::to_string(m.stage) + " " + m.worst_entry +
             " " + std::to_string(m.max_rel_error) + "\n";
    }
  }
  return out;
}

std::set<std::string> Names(const GradcheckReport& r) {
  std::set<std::string> names;
  for (const auto& m : r.models) names.insert(m.name);
  return names;
}

TEST(Gradcheck, ShippedRobotPassesEveryProblemSetFormAndMethod) {
  GradcheckOptions o;
  o.samples = 8;
  o.sos_samples = 1;  // degree-4 SDPs of the superellipsoid: the slow part
  const GradcheckReport r = RunGradcheck(AllModels(LoadRobotModel(kGen3), o), o);
  EXPECT_TRUE(r.pass) << Failures(r);
  EXPECT_EQ(r.ExitCode(), 0);
  const std::set<std::string> names = Names(r);
  for (const char* n :
       {"propagation", "residual/control", "residual/tool", "constraint/tool_below_plane",
        "constraint/collision_alpha", "constraint/collision_faces", "constraint/collision_vertices",
        "constraint/collision_alpha[sos-csdp]", "constraint/collision_faces[sos-dsdp]",
        "constraint/collision_vertices[sos-csdp]", "gradient", "gauss_newton_hessian",
        "constraint_jacobian"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
  for (const auto& m : r.models) {
    EXPECT_EQ(m.samples, m.name.find("[sos-") != std::string::npos ? 1 : 8) << m.name;
  }
}

TEST(Gradcheck, SidecarLessUrdfPassesWithSosForEveryShape) {
  RobotLoadOptions lo;
  lo.sidecar = "none";
  const RobotModel robot = LoadRobotModel(kTestArm, lo);
  GradcheckOptions o;
  o.samples = 8;
  o.sos_samples = 4;  // every kind of point, the boundary and w ≈ 0 included
  const GradcheckReport r = RunGradcheck(AllModels(robot, o), o);
  EXPECT_TRUE(r.pass) << Failures(r);
  // Boxes, cylinders and spheres all have polynomial descriptions: SOS variants of every form.
  const std::set<std::string> names = Names(r);
  EXPECT_TRUE(names.count("constraint/collision_alpha[sos-dsdp]"));
  EXPECT_TRUE(names.count("constraint/collision_vertices[sos-dsdp]"));
}

TEST(Gradcheck, PandaPassesEveryProblemSetAndForm) {
  GradcheckOptions o;
  o.samples = 4;
  o.sos_samples = 1;
  const RobotModel robot = LoadRobotModel(kPanda);
  ASSERT_EQ(robot.num_stages(), 10);
  const GradcheckReport r = RunGradcheck(AllModels(robot, o), o);
  EXPECT_TRUE(r.pass) << Failures(r);
  std::set<int> stages;
  for (const auto& m : r.models) stages.insert(m.stage);
  EXPECT_GE(*stages.rbegin(), 9);  // the checks reach the last of the 10 stages
}

// A constraint whose Jacobian has the wrong sign.
class SignFlipped final : public ConstraintModel {
 public:
  explicit SignFlipped(std::shared_ptr<const ConstraintModel> inner)
      : ConstraintModel(PoseSpaceInstance(), inner->nc(), inner->nu()), inner_(std::move(inner)) {}
  std::string name() const override { return "flipped_" + inner_->name(); }
  std::unique_ptr<ConstraintData> CreateData() const override { return inner_->CreateData(); }
  void Calc(ConstraintData* d, const ConstVectorRef& x, const ConstVectorRef& u) const override {
    inner_->Calc(d, x, u);
  }
  void CalcDiff(ConstraintData* d, const ConstVectorRef& x,
                const ConstVectorRef& u) const override {
    inner_->CalcDiff(d, x, u);
    d->Cx = -d->Cx;
  }

 private:
  std::shared_ptr<const ConstraintModel> inner_;
};

TEST(Gradcheck, SignFlipInOneModelIsFoundAndNamed) {
  const RobotModel robot = LoadRobotModel(kGen3);
  std::shared_ptr<const StagewiseProblem> halfspaces;
  for (const NamedProblem& p : MakeProblemSet(robot, "default")) {
    if (p.name == "halfspaces") halfspaces = p.problem;
  }
  ASSERT_TRUE(halfspaces);
  std::vector<StageModel> stages = halfspaces->stages();
  int flipped_stage = -1;
  for (int k = 0; k < static_cast<int>(stages.size()) && flipped_stage < 0; ++k) {
    for (auto& c : stages[k].constraints) {
      if (c->name() == "link_behind_plane") {
        c = std::make_shared<SignFlipped>(c);
        flipped_stage = k;
      }
    }
  }
  ASSERT_GE(flipped_stage, 0);
  auto broken =
      std::make_shared<const StagewiseProblem>(halfspaces->x0(), stages, halfspaces->terminal());
  GradcheckOptions o;
  o.samples = 6;
  const GradcheckReport r = RunGradcheck(ProblemModels("broken", broken, o), o);
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.ExitCode(), 1);
  std::set<std::string> failed;
  for (const auto& m : r.models) {
    if (m.pass) continue;
    failed.insert(m.name);
    if (m.name == "constraint/flipped_link_behind_plane") {
      EXPECT_EQ(m.stage, flipped_stage);
      EXPECT_EQ(m.worst_entry.rfind("Cx(", 0), 0u) << m.worst_entry;
      EXPECT_GT(m.max_rel_error, 0.1);
      EXPECT_EQ(m.worst_x.size(), 7);
    }
  }
  // The model itself, and the condensed constraint Jacobian built from it; nothing else.
  EXPECT_EQ(failed,
            (std::set<std::string>{"constraint/flipped_link_behind_plane", "constraint_jacobian"}));
}

TEST(Gradcheck, SamplesReplayFromTheSeed) {
  const RobotModel robot = LoadRobotModel(kGen3);
  GradcheckOptions o;
  o.samples = 8;
  o.sos = false;
  o.seed = 7;
  std::vector<CheckableModel> models;
  for (const NamedProblem& p : MakeProblemSet(robot, "collision")) {
    for (auto& m : ProblemModels(p.name, p.problem, o)) models.push_back(std::move(m));
  }
  const GradcheckReport all = RunGradcheck(models, o);
  ASSERT_TRUE(all.pass) << Failures(all);
  for (std::size_t i = 0; i < models.size(); i += 5) {
    const ModelReport& m = all.models[i];
    GradcheckOptions one = o;
    one.sample = m.worst_sample;
    const ModelReport again = RunGradcheck({models[i]}, one).models[0];
    EXPECT_EQ(again.samples, 1);
    EXPECT_EQ(again.max_rel_error, m.max_rel_error) << m.name;
    EXPECT_EQ(again.worst_x, m.worst_x);
    EXPECT_EQ(again.worst_u, m.worst_u);
  }
  GradcheckOptions other = o;
  other.seed = 8;
  const GradcheckReport moved = RunGradcheck({models[0]}, other);
  EXPECT_NE(moved.models[0].worst_u, all.models[0].worst_u);
}

TEST(Gradcheck, BoundarySamplesTouchTheConstraint) {
  auto plane = std::make_shared<const HalfSpaceConstraint>(Eigen::Vector3d(0.3, -0.2, 1.0), 0.4,
                                                           Eigen::Vector3d(0.1, 0.0, 0.05), 1);
  const CheckableModel m = ConstraintCheck(
      "p", "plane", 0, plane, [](std::mt19937& rng, int, Eigen::VectorXd* x, Eigen::VectorXd* u) {
        std::normal_distribution<double> n(0.0, 0.3);  // the plane within reach (4 units)
        *x = Eigen::VectorXd(7);
        *x << n(rng), n(rng), n(rng), 0.0, 0.0, 0.0, 1.0;
        *u = Eigen::VectorXd::Zero(1);
      });
  auto data = plane->CreateData();
  int touched = 0;
  for (int i = 2; i < 40; i += 4) {
    std::mt19937 rng = SampleRng(1, m, i);
    Eigen::VectorXd x, u;
    EXPECT_TRUE(m.check(rng, i, NumDiffOptions{}, &x, &u).pass);
    plane->Calc(data.get(), x, u);
    if (std::abs(data->c[0]) < 1e-9) ++touched;
  }
  EXPECT_EQ(touched, 10);
}

TEST(Gradcheck, RejectsBadOptions) {
  GradcheckOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.samples = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("samples"), std::string::npos);
  EXPECT_THROW(RunGradcheck({}, o), std::invalid_argument);
  o.samples = 3;
  o.sample = 3;
  EXPECT_FALSE(o.IsValid(&why));
  o.sample = -1;
  o.numdiff.tolerance = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
}

}  // namespace
}  // namespace spatialchain
