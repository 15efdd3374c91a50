#include "common/example_problems.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "spatialchain/ocp/so3.h"

namespace spatialchain::examples {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

Eigen::Quaterniond Quat(const ConstVectorRef& x) {
  return Eigen::Quaterniond(x[6], x[3], x[4], x[5]);
}

void SetPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, VectorRef out) {
  out.head<3>() = p;
  out[3] = q.x();
  out[4] = q.y();
  out[5] = q.z();
  out[6] = q.w();
}

std::shared_ptr<const StateSpace> Euclid(int n) { return std::make_shared<EuclideanSpace>(n); }

// URDF origin: translation, then R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d Origin(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

Eigen::Isometry3d RotZ(double a) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<int>(v.size()));
  int i = 0;
  for (double d : v) out[i++] = d;
  return out;
}

// Knots of a chain of dynamics models from x0 under stacked controls us.
std::vector<Eigen::VectorXd> RolloutModels(
    const std::vector<std::shared_ptr<const DynamicsModel>>& dyn, const Eigen::VectorXd& x0,
    const Eigen::VectorXd& us) {
  std::vector<Eigen::VectorXd> xs{x0};
  int off = 0;
  for (const auto& f : dyn) {
    auto d = f->CreateData();
    f->Calc(d.get(), xs.back(), us.segment(off, f->nu()));
    off += f->nu();
    xs.push_back(d->xnext);
  }
  return xs;
}

CostTerm Effort(const std::shared_ptr<const StateSpace>& space, int nu, double w) {
  return {"effort", std::make_shared<ControlResidual>(space, Eigen::VectorXd::Zero(nu)),
          Eigen::VectorXd::Constant(nu, w)};
}

CostTerm PoseTarget(const Eigen::VectorXd& target, double w_pos, double w_rot, int nu,
                    const std::string& name) {
  Eigen::VectorXd w(6);
  w << w_pos, w_pos, w_pos, w_rot, w_rot, w_rot;
  return {name, std::make_shared<StateResidual>(PoseSpaceInstance(), target, nu), w};
}

// ----------------------------------------------------------------------------- 9-stage chain
// Holonomic base (x, y, yaw body-frame steps) + a Kinova-Gen3-like 6-joint arm at a fixed,
// non-singular configuration: the same structure as the spatial chain (one scalar control per
// stage), built from the generic PoseStepDynamics only.
constexpr double kChainDt = 0.4;

struct ChainModels {
  std::vector<std::shared_ptr<const DynamicsModel>> dyn;
  Eigen::VectorXd x0, lo, hi;
};

ChainModels MakeChainModels() {
  ChainModels m;
  const double dt = kChainDt;
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  m.dyn.push_back(PoseStepDynamics::Prismatic(id, Eigen::Vector3d::UnitX(), dt));
  m.dyn.push_back(PoseStepDynamics::Prismatic(id, Eigen::Vector3d::UnitY(), dt));
  m.dyn.push_back(PoseStepDynamics::Revolute(id, Eigen::Vector3d::UnitZ(), dt));
  const Eigen::Isometry3d mount = Origin(0.2625, 0, 0.2745, 0, 0, 0);
  const Eigen::Isometry3d joints[6] = {Origin(0, 0, 0.15643, -kPi, 0, 0),
                                       Origin(0, 0.005375, -0.12838, kPi / 2, 0, 0),
                                       Origin(0, -0.41, 0, kPi, 0, 0),
                                       Origin(0, 0.20843, -0.006375, kPi / 2, 0, 0),
                                       Origin(0, -0.000175, -0.10593, -kPi / 2, 0, 0),
                                       Origin(0, 0.10593, -0.000175, kPi / 2, 0, 0)};
  const double theta[6] = {0.3,  0.6, 2.0,
                           -0.4, 1.1, 0.2};  // measured angles, away from singularity
  for (int i = 0; i < 6; ++i) {
    const Eigen::Isometry3d t = (i == 0 ? mount * joints[0] : joints[i]) * RotZ(theta[i]);
    m.dyn.push_back(PoseStepDynamics::Revolute(t, Eigen::Vector3d::UnitZ(), dt));
  }
  m.x0 = PoseVector(id);
  m.lo = -Vec({0.5, 0.5, 1.0, 1.3963, 1.3963, 1.3963, 1.2218, 1.2218, 1.2218});
  m.hi = -m.lo;
  return m;
}

// Controls from which the reach targets are generated (inside the speed limits).
Eigen::VectorXd ChainReachControls() {
  return Vec({0.3, -0.2, 0.4, 0.5, -0.6, 0.7, 0.4, -0.8, 0.6});
}

struct ChainSpec {
  Eigen::VectorXd target;
  double w_pos = 100.0, w_rot = 10.0, w_effort = 0.05;
  Eigen::VectorXd lo, hi;
  // Stage constraints per knot k (constraint on x_k, stage k) and terminal constraints.
  std::vector<std::pair<int, std::shared_ptr<const ConstraintModel>>> stage_constraints;
  std::vector<std::shared_ptr<const ConstraintModel>> terminal_constraints;
};

std::shared_ptr<const StagewiseProblem> MakeChainProblem(const ChainModels& m,
                                                         const ChainSpec& spec) {
  std::vector<StageModel> stages;
  const int n = static_cast<int>(m.dyn.size());
  const auto pose = PoseSpaceInstance();
  for (int k = 0; k < n; ++k) {
    StageModel s;
    s.name = k < 3 ? "base" + std::to_string(k) : "joint" + std::to_string(k - 2);
    s.dynamics = m.dyn[k];
    s.costs.push_back(Effort(pose, 1, spec.w_effort));
    if (k == 3) {
      // Keep the base near where it is (a stage-wise manifold cost in the middle of the chain).
      s.costs.push_back(PoseTarget(m.x0, 1.0, 0.0, 1, "base_hold"));
    }
    for (const auto& [knot, c] : spec.stage_constraints) {
      if (knot == k) s.constraints.push_back(c);
    }
    s.u_lower = spec.lo.segment(k, 1);
    s.u_upper = spec.hi.segment(k, 1);
    stages.push_back(std::move(s));
  }
  TerminalModel term;
  term.costs.push_back(PoseTarget(spec.target, spec.w_pos, spec.w_rot, 0, "ee_target"));
  term.constraints = spec.terminal_constraints;
  return std::make_shared<StagewiseProblem>(m.x0, std::move(stages), std::move(term));
}

// Half-space at knot k letting it move only `fraction` of the way from p(u=0) towards p(u*).
std::shared_ptr<const ConstraintModel> BlockingPlane(const std::vector<Eigen::VectorXd>& xs0,
                                                     const std::vector<Eigen::VectorXd>& xs1, int k,
                                                     double fraction, int nu,
                                                     const std::string& name) {
  const Eigen::Vector3d d = xs1[k].head<3>() - xs0[k].head<3>();
  const Eigen::Vector3d nrm = d.normalized();
  Eigen::MatrixX3d a(1, 3);
  a.row(0) = nrm.transpose();
  const double b = nrm.dot(xs0[k].head<3>()) + fraction * d.norm();
  return std::make_shared<PositionHalfSpaceConstraint>(a, Vec({b}), nu, name);
}

ExampleProblem ChainReach() {
  const ChainModels m = MakeChainModels();
  ChainSpec spec;
  spec.target = RolloutModels(m.dyn, m.x0, ChainReachControls()).back();
  spec.lo = m.lo;
  spec.hi = m.hi;
  return {"chain9_reach", MakeChainProblem(m, spec), Eigen::VectorXd::Zero(9), true,
          "9-stage pose chain (3 base + 6 revolute), reachable end pose, no active constraint"};
}

ExampleProblem ChainBounds() {
  const ChainModels m = MakeChainModels();
  ChainSpec spec;
  spec.target = RolloutModels(m.dyn, m.x0, ChainReachControls()).back();
  spec.lo = Eigen::VectorXd::Constant(9, -0.35);
  spec.hi = Eigen::VectorXd::Constant(9, 0.35);
  spec.hi[0] = 0.2;  // asymmetric box
  return {"chain9_bounds", MakeChainProblem(m, spec), Eigen::VectorXd::Zero(9), true,
          "9-stage pose chain, tight control boxes: several bounds active at the optimum"};
}

ChainSpec HalfSpaceSpec(const ChainModels& m) {
  ChainSpec spec;
  const Eigen::VectorXd u_star = ChainReachControls();
  const auto xs0 = RolloutModels(m.dyn, m.x0, Eigen::VectorXd::Zero(9));
  const auto xs1 = RolloutModels(m.dyn, m.x0, u_star);
  spec.target = xs1.back();
  spec.lo = m.lo;
  spec.hi = m.hi;
  spec.stage_constraints.emplace_back(5, BlockingPlane(xs0, xs1, 5, 0.4, 1, "plane_link2"));
  {
    // Two rows on one knot: a blocking plane and a floor far below (inactive).
    const Eigen::Vector3d d = xs1[7].head<3>() - xs0[7].head<3>();
    Eigen::MatrixX3d a(2, 3);
    a.row(0) = d.normalized().transpose();
    a.row(1) = Eigen::RowVector3d(0, 0, -1);
    const Eigen::VectorXd b = Vec({a.row(0).dot(xs0[7].head<3>()) + 0.3 * d.norm(), 2.0});
    spec.stage_constraints.emplace_back(
        7, std::make_shared<PositionHalfSpaceConstraint>(a, b, 1, "planes_link4"));
  }
  spec.terminal_constraints.push_back(BlockingPlane(xs0, xs1, 9, 0.5, 0, "plane_ee"));
  return spec;
}

ExampleProblem ChainHalfSpaces() {
  const ChainModels m = MakeChainModels();
  return {"chain9_halfspaces", MakeChainProblem(m, HalfSpaceSpec(m)), Eigen::VectorXd::Zero(9),
          true,
          "9-stage pose chain, half-spaces on the positions of knots 5, 7 and the terminal "
          "knot that block the way to the target (active at the optimum); feasible start"};
}

ExampleProblem ChainInfeasibleStart() {
  const ChainModels m = MakeChainModels();
  // Starting at the controls that generate the target drives every blocked knot through its
  // plane: the initial guess violates the constraints.
  return {"chain9_infeasible_start", MakeChainProblem(m, HalfSpaceSpec(m)), ChainReachControls(),
          true, "the half-space problem started from an initial guess that violates it"};
}

ExampleProblem ChainOutOfReach() {
  const ChainModels m = MakeChainModels();
  ChainSpec spec;
  const auto xs0 = RolloutModels(m.dyn, m.x0, Eigen::VectorXd::Zero(9));
  spec.target = xs0.back();
  spec.target.head<3>() += Eigen::Vector3d(1.2, 0.6, 0.18);
  spec.w_pos = 10.0;
  spec.w_rot = 0.0;  // position only: far targets with orientation invite local minima
  spec.w_effort = 0.5;
  spec.lo = m.lo;
  spec.hi = m.hi;
  return {"chain9_out_of_reach", MakeChainProblem(m, spec), Eigen::VectorXd::Zero(9), true,
          "9-stage pose chain, end-effector target 1.35 m away (out of reach in one step): "
          "speed bounds active at the optimum, non-zero final cost"};
}

// ------------------------------------------------------------------------ double integrator
constexpr int kDiHorizon = 20;
constexpr double kDiDt = 0.1;

struct DiSpec {
  bool infeasible = false;
};

std::shared_ptr<const StagewiseProblem> MakeDoubleIntegrator(bool infeasible) {
  const double dt = kDiDt;
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(4, 4);
  a(0, 2) = a(1, 3) = dt;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(4, 2);
  b(0, 0) = b(1, 1) = 0.5 * dt * dt;
  b(2, 0) = b(3, 1) = dt;
  auto dyn = std::make_shared<LinearDynamics>(a, b, Eigen::VectorXd::Zero(4));
  const auto space = dyn->state_ptr();
  const Eigen::VectorXd goal = Vec({1.0, 0.5, 0.0, 0.0});

  // Speed limit vx ≤ 0.6 and a mixed state/control row ax + ay + 0.5 vy ≤ 1.2.
  Eigen::MatrixXd cx = Eigen::MatrixXd::Zero(2, 4), cu = Eigen::MatrixXd::Zero(2, 2);
  cx(0, 2) = 1.0;
  cx(1, 3) = 0.5;
  cu(1, 0) = cu(1, 1) = 1.0;
  auto con = std::make_shared<LinearConstraint>(cx, cu, Vec({0.6, 1.2}), "speed_and_mixed");

  std::vector<StageModel> stages;
  for (int k = 0; k < kDiHorizon; ++k) {
    StageModel s;
    s.name = "step" + std::to_string(k);
    s.dynamics = dyn;
    s.costs.push_back({"effort", std::make_shared<ControlResidual>(space, Eigen::VectorXd::Zero(2)),
                       Eigen::VectorXd::Constant(2, 0.1)});
    s.costs.push_back(
        {"track", std::make_shared<StateResidual>(space, goal, 2), Vec({1.0, 1.0, 0.0, 0.0})});
    if (k > 0) s.constraints.push_back(con);
    s.u_lower = Vec({-1.0, -1.0});
    s.u_upper = Vec({1.0, 1.0});
    stages.push_back(std::move(s));
  }
  TerminalModel term;
  term.costs.push_back({"goal", std::make_shared<StateResidual>(space, goal, 0),
                        Eigen::VectorXd::Constant(4, 100.0)});
  {
    Eigen::MatrixXd tcx = Eigen::MatrixXd::Zero(1, 4);
    tcx(0, 2) = 1.0;
    Eigen::MatrixXd tcu(1, 0);
    term.constraints.push_back(std::make_shared<LinearConstraint>(tcx, tcu, Vec({0.6}), "speed_N"));
  }
  if (infeasible) {
    // px(T) ≥ 5 m is beyond what |a| ≤ 1 can do in 2 s.
    Eigen::MatrixXd tcx = Eigen::MatrixXd::Zero(1, 4);
    tcx(0, 0) = -1.0;
    Eigen::MatrixXd tcu(1, 0);
    term.constraints.push_back(
        std::make_shared<LinearConstraint>(tcx, tcu, Vec({-5.0}), "reach_far"));
  }
  return std::make_shared<StagewiseProblem>(Eigen::VectorXd::Zero(4), std::move(stages),
                                            std::move(term));
}

ExampleProblem DoubleIntegrator() {
  return {"double_integrator", MakeDoubleIntegrator(false), Eigen::VectorXd::Zero(2 * kDiHorizon),
          true,
          "planar double integrator on R^4, nu = 2, 20 steps: acceleration bounds, a speed "
          "limit and a mixed state/control constraint active"};
}

ExampleProblem DoubleIntegratorInfeasible() {
  return {"double_integrator_infeasible", MakeDoubleIntegrator(true),
          Eigen::VectorXd::Zero(2 * kDiHorizon), false,
          "the double integrator with a terminal position it cannot reach: no feasible point"};
}

// ------------------------------------------------------------------------------ mixed spaces
// R^2 (nu 2) -> lift to a pose (nu 3) -> planar base step (nu 3) -> revolute (nu 1) ->
// prismatic (nu 1) -> ball joint (nu 3) -> fixed tool transform (nu 0) -> universal (nu 2).
ExampleProblem MixedSpaces() {
  const double dt = 0.5;
  std::vector<std::shared_ptr<const DynamicsModel>> dyn;
  Eigen::MatrixXd a2 = Eigen::MatrixXd::Identity(2, 2), b2 = dt * Eigen::MatrixXd::Identity(2, 2);
  dyn.push_back(std::make_shared<LinearDynamics>(a2, b2, Eigen::VectorXd::Zero(2)));
  dyn.push_back(std::make_shared<PlanarLiftDynamics>(0.3, dt));
  {
    Eigen::Matrix3Xd bt = Eigen::Matrix3Xd::Zero(3, 3), br = Eigen::Matrix3Xd::Zero(3, 3);
    bt(0, 0) = bt(1, 1) = 1.0;
    br(2, 2) = 1.0;
    dyn.push_back(std::make_shared<PoseStepDynamics>(Origin(0.1, 0, 0.2, 0, 0, 0), bt, br, dt));
  }
  dyn.push_back(
      PoseStepDynamics::Revolute(Origin(0, 0, 0.3, 0.3, 0, 0), Eigen::Vector3d::UnitY(), dt));
  dyn.push_back(
      PoseStepDynamics::Prismatic(Origin(0.3, 0, 0, 0, 0.2, 0), Eigen::Vector3d::UnitZ(), dt));
  dyn.push_back(std::make_shared<PoseStepDynamics>(Origin(0, 0, 0.25, 0, 0, 0.4),
                                                   Eigen::Matrix3Xd::Zero(3, 3),
                                                   Eigen::Matrix3Xd::Identity(3, 3), dt));
  dyn.push_back(std::make_shared<PoseStepDynamics>(
      Origin(0.12, 0, 0, 0, 0, 0), Eigen::Matrix3Xd::Zero(3, 0), Eigen::Matrix3Xd::Zero(3, 0), dt));
  {
    Eigen::Matrix3Xd br = Eigen::Matrix3Xd::Zero(3, 2);
    br(0, 0) = br(1, 1) = 1.0;
    dyn.push_back(std::make_shared<PoseStepDynamics>(Origin(0, 0, 0.1, 0, 0, 0),
                                                     Eigen::Matrix3Xd::Zero(3, 2), br, dt));
  }
  const Eigen::VectorXd x0 = Vec({0.0, 0.0});
  int nu_total = 0;
  for (const auto& f : dyn) nu_total += f->nu();
  // One value per control: the universal joint's two were missing (a release build does not
  // check a comma initializer's length) and read uninitialised memory, in practice the zeros of
  // a fresh process, which they now are.
  const Eigen::VectorXd u_star =
      Vec({0.4, -0.2, 0.5, 0.2, 0.1, -0.4, 0.6, 0.3, 0.2, -0.3, 0.4, 0.5, -0.2, 0.0, 0.0});
  if (u_star.size() != nu_total) {
    throw std::logic_error("MixedSpaces: expected " + std::to_string(nu_total) +
                           " target controls, got " + std::to_string(u_star.size()));
  }
  const auto xs0 = RolloutModels(dyn, x0, Eigen::VectorXd::Zero(nu_total));
  const auto xs1 = RolloutModels(dyn, x0, u_star);

  std::vector<StageModel> stages;
  const int n = static_cast<int>(dyn.size());
  for (int k = 0; k < n; ++k) {
    StageModel s;
    s.name = "mixed" + std::to_string(k);
    s.dynamics = dyn[k];
    const int nu = dyn[k]->nu();
    if (nu > 0) s.costs.push_back(Effort(dyn[k]->state_ptr(), nu, 0.05));
    s.u_lower = Eigen::VectorXd::Constant(nu, -1.0);
    s.u_upper = Eigen::VectorXd::Constant(nu, 1.0);
    if (k == 1) {
      // Mixed row on the R^2 knot and the lift control: x_0 + 0.5 u_2 ≤ 0.25 (active).
      Eigen::MatrixXd cx = Eigen::MatrixXd::Zero(1, 2), cu = Eigen::MatrixXd::Zero(1, 3);
      cx(0, 0) = 1.0;
      cu(0, 2) = 0.5;
      s.constraints.push_back(std::make_shared<LinearConstraint>(cx, cu, Vec({0.25}), "mixed_r2"));
    }
    if (k == 4) {
      // Ball around the knot's unconstrained-target position, smaller than the way there.
      const Eigen::Vector3d c = xs0[4].head<3>();
      const double r = 0.6 * (xs1[4].head<3>() - c).norm();
      s.constraints.push_back(std::make_shared<PositionBallConstraint>(c, r, 1, "ball_knot4"));
    }
    stages.push_back(std::move(s));
  }
  TerminalModel term;
  term.costs.push_back(PoseTarget(xs1.back(), 50.0, 5.0, 0, "tool_target"));
  term.constraints.push_back(BlockingPlane(xs0, xs1, n, 0.7, 0, "plane_tool"));
  auto problem = std::make_shared<StagewiseProblem>(x0, std::move(stages), std::move(term));
  return {"mixed_spaces", problem, Eigen::VectorXd::Zero(nu_total), true,
          "R^2 knots then pose knots, control sizes 2,3,3,1,1,3,0,2 (a zero-control fixed "
          "stage), mixed, ball and terminal constraints"};
}

}  // namespace

// ------------------------------------------------------------------------------ models
PoseStepDynamics::PoseStepDynamics(const Eigen::Isometry3d& t_fixed, Eigen::Matrix3Xd b_translation,
                                   Eigen::Matrix3Xd b_rotation, double dt)
    : DynamicsModel(PoseSpaceInstance(), PoseSpaceInstance(),
                    static_cast<int>(b_translation.cols())),
      t_f_(t_fixed.translation()),
      q_f_(Eigen::Quaterniond(t_fixed.linear()).normalized()),
      r_f_(q_f_.toRotationMatrix()),
      bt_(std::move(b_translation)),
      br_(std::move(b_rotation)),
      dt_(dt) {
  if (bt_.cols() != br_.cols()) {
    throw std::invalid_argument("PoseStepDynamics: expected generators with equal columns, got " +
                                std::to_string(bt_.cols()) + " and " + std::to_string(br_.cols()));
  }
}

std::shared_ptr<PoseStepDynamics> PoseStepDynamics::Revolute(const Eigen::Isometry3d& t_fixed,
                                                             const Eigen::Vector3d& axis,
                                                             double dt) {
  return std::make_shared<PoseStepDynamics>(t_fixed, Eigen::Matrix3Xd::Zero(3, 1),
                                            Eigen::Matrix3Xd(axis.normalized()), dt);
}

std::shared_ptr<PoseStepDynamics> PoseStepDynamics::Prismatic(const Eigen::Isometry3d& t_fixed,
                                                              const Eigen::Vector3d& axis,
                                                              double dt) {
  return std::make_shared<PoseStepDynamics>(t_fixed, Eigen::Matrix3Xd(axis.normalized()),
                                            Eigen::Matrix3Xd::Zero(3, 1), dt);
}

void PoseStepDynamics::Calc(DynamicsData* data, const ConstVectorRef& x,
                            const ConstVectorRef& u) const {
  const Eigen::Vector3d d = dt_ * (bt_ * u);
  const Eigen::Vector3d phi = dt_ * (br_ * u);
  const Eigen::Quaterniond q = Quat(x);
  const Eigen::Vector3d p = x.head<3>() + q * (t_f_ + q_f_ * d);
  SetPose(p, (q * q_f_ * so3::ExpQuat(phi)).normalized(), data->xnext);
}

void PoseStepDynamics::CalcDiff(DynamicsData* data, const ConstVectorRef& x,
                                const ConstVectorRef& u) const {
  const Eigen::Vector3d d = dt_ * (bt_ * u);
  const Eigen::Vector3d phi = dt_ * (br_ * u);
  const Eigen::Matrix3d r = Quat(x).normalized().toRotationMatrix();
  const Eigen::Matrix3d& rf = r_f_;
  const Eigen::Matrix3d m = so3::ExpQuat(phi).toRotationMatrix();
  const Eigen::Vector3d a = t_f_ + rf * d;
  auto& fx = data->Fx;
  auto& fu = data->Fu;
  fx.setZero();
  fx.topLeftCorner<3, 3>().setIdentity();
  // p' = p + R a:  δp' = δp − R [a]× δθ;  R' = R Exp(δθ) Rf M  ⇒  δθ' = (Rf M)ᵀ δθ.
  fx.topRightCorner<3, 3>() = -r * so3::Skew(a);
  fx.bottomRightCorner<3, 3>() = (rf * m).transpose();
  if (nu() > 0) {
    // Fixed 3x3 left factors: no dynamic temporaries (CalcDiff must not allocate).
    const Eigen::Matrix3d at = dt_ * (r * rf);
    const Eigen::Matrix3d ar = dt_ * so3::RightJacobian(phi);
    fu.topRows<3>().noalias() = at * bt_;
    fu.bottomRows<3>().noalias() = ar * br_;
  }
}

LinearDynamics::LinearDynamics(Eigen::MatrixXd a, Eigen::MatrixXd b, Eigen::VectorXd d)
    : DynamicsModel(Euclid(static_cast<int>(a.cols())), Euclid(static_cast<int>(a.rows())),
                    static_cast<int>(b.cols())),
      a_(std::move(a)),
      b_(std::move(b)),
      d_(std::move(d)) {
  if (b_.rows() != a_.rows() || d_.size() != a_.rows()) {
    throw std::invalid_argument("LinearDynamics: expected B and d with " +
                                std::to_string(a_.rows()) + " rows, got " +
                                std::to_string(b_.rows()) + " and " + std::to_string(d_.size()));
  }
}

void LinearDynamics::Calc(DynamicsData* data, const ConstVectorRef& x,
                          const ConstVectorRef& u) const {
  data->xnext.noalias() = a_ * x;
  data->xnext.noalias() += b_ * u;
  data->xnext += d_;
}

void LinearDynamics::CalcDiff(DynamicsData* data, const ConstVectorRef&,
                              const ConstVectorRef&) const {
  data->Fx = a_;
  data->Fu = b_;
}

PlanarLiftDynamics::PlanarLiftDynamics(double height, double dt)
    : DynamicsModel(Euclid(2), PoseSpaceInstance(), 3), height_(height), dt_(dt) {}

void PlanarLiftDynamics::Calc(DynamicsData* data, const ConstVectorRef& x,
                              const ConstVectorRef& u) const {
  const Eigen::Vector3d p(x[0] + dt_ * u[0], x[1] + dt_ * u[1], height_);
  SetPose(p, Eigen::Quaterniond(Eigen::AngleAxisd(dt_ * u[2], Eigen::Vector3d::UnitZ())),
          data->xnext);
}

void PlanarLiftDynamics::CalcDiff(DynamicsData* data, const ConstVectorRef&,
                                  const ConstVectorRef&) const {
  data->Fx.setZero();
  data->Fx(0, 0) = data->Fx(1, 1) = 1.0;
  data->Fu.setZero();
  data->Fu(0, 0) = data->Fu(1, 1) = dt_;
  data->Fu(5, 2) = dt_;  // rotation about a fixed axis: Jr(φ) e_z = e_z
}

PositionHalfSpaceConstraint::PositionHalfSpaceConstraint(Eigen::MatrixX3d a, Eigen::VectorXd b,
                                                         int nu, std::string name)
    : ConstraintModel(PoseSpaceInstance(), static_cast<int>(a.rows()), nu),
      a_(std::move(a)),
      b_(std::move(b)),
      name_(std::move(name)) {
  if (b_.size() != a_.rows()) {
    throw std::invalid_argument("PositionHalfSpaceConstraint: expected " +
                                std::to_string(a_.rows()) + " offsets, got " +
                                std::to_string(b_.size()));
  }
}

void PositionHalfSpaceConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                                       const ConstVectorRef&) const {
  data->c.noalias() = a_ * x.head<3>();
  data->c -= b_;
}

void PositionHalfSpaceConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef&,
                                           const ConstVectorRef&) const {
  data->Cx.setZero();
  data->Cx.leftCols<3>() = a_;
  data->Cu.setZero();
}

LinearConstraint::LinearConstraint(Eigen::MatrixXd cx, Eigen::MatrixXd cu, Eigen::VectorXd b,
                                   std::string name)
    : ConstraintModel(Euclid(static_cast<int>(cx.cols())), static_cast<int>(cx.rows()),
                      static_cast<int>(cu.cols())),
      cx_(std::move(cx)),
      cu_(std::move(cu)),
      b_(std::move(b)),
      name_(std::move(name)) {
  if (cu_.rows() != cx_.rows() || b_.size() != cx_.rows()) {
    throw std::invalid_argument("LinearConstraint: expected Cu and b with " +
                                std::to_string(cx_.rows()) + " rows, got " +
                                std::to_string(cu_.rows()) + " and " + std::to_string(b_.size()));
  }
}

void LinearConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                            const ConstVectorRef& u) const {
  data->c.noalias() = cx_ * x;
  if (cu_.cols() > 0) data->c.noalias() += cu_ * u;
  data->c -= b_;
}

void LinearConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef&,
                                const ConstVectorRef&) const {
  data->Cx = cx_;
  data->Cu = cu_;
}

PositionBallConstraint::PositionBallConstraint(Eigen::Vector3d centre, double radius, int nu,
                                               std::string name)
    : ConstraintModel(PoseSpaceInstance(), 1, nu),
      centre_(std::move(centre)),
      r2_(radius * radius),
      name_(std::move(name)) {}

void PositionBallConstraint::Calc(ConstraintData* data, const ConstVectorRef& x,
                                  const ConstVectorRef&) const {
  data->c[0] = (x.head<3>() - centre_).squaredNorm() - r2_;
}

void PositionBallConstraint::CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                                      const ConstVectorRef&) const {
  data->Cx.setZero();
  data->Cx.leftCols<3>() = 2.0 * (x.head<3>() - centre_).transpose();
  data->Cu.setZero();
}

Eigen::VectorXd PoseVector(const Eigen::Isometry3d& t) {
  Eigen::VectorXd x(7);
  SetPose(t.translation(), Eigen::Quaterniond(t.linear()).normalized(), x);
  return x;
}

// ------------------------------------------------------------------------------ lists
std::vector<ExampleProblem> GenericExampleProblems() {
  return {ChainReach(),
          ChainBounds(),
          ChainHalfSpaces(),
          ChainInfeasibleStart(),
          ChainOutOfReach(),
          DoubleIntegrator(),
          DoubleIntegratorInfeasible(),
          MixedSpaces()};
}

ExampleProblem GenericExampleProblem(const std::string& name) {
  std::string known;
  for (auto& p : GenericExampleProblems()) {
    if (p.name == name) return p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw std::invalid_argument("unknown example problem '" + name + "' (known: " + known + ")");
}

}  // namespace spatialchain::examples
