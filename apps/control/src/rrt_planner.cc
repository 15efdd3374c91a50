#include "spatialchain/control/rrt_planner.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

namespace spatialchain {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kPi = 3.14159265358979323846;

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Uniform samples from our own seeded generator (OMPL's default samplers draw from a
// process-wide seed); the near/Gaussian samples RRTConnect does not use are the default ones.
class SeededUniformSampler final : public ob::StateSampler {
 public:
  SeededUniformSampler(const ob::StateSpace* space, unsigned seed)
      : ob::StateSampler(space), inner_(space->allocDefaultStateSampler()) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    const auto* compound = space_->as<ob::CompoundStateSpace>();
    auto* cs = state->as<ob::CompoundState>();
    const auto& base_bounds = compound->getSubspace(0)->as<ob::SE2StateSpace>()->getBounds();
    auto* se2 = cs->as<ob::SE2StateSpace::StateType>(0);
    se2->setXY(rng_.uniformReal(base_bounds.low[0], base_bounds.high[0]),
               rng_.uniformReal(base_bounds.low[1], base_bounds.high[1]));
    se2->setYaw(rng_.uniformReal(-kPi, kPi));
    const auto& jb = compound->getSubspace(1)->as<ob::RealVectorStateSpace>()->getBounds();
    auto* q = cs->as<ob::RealVectorStateSpace::StateType>(1);
    for (std::size_t i = 0; i < jb.low.size(); ++i)
      q->values[i] = rng_.uniformReal(jb.low[i], jb.high[i]);
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double distance) override {
    inner_->sampleUniformNear(s, near, distance);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double std_dev) override {
    inner_->sampleGaussian(s, mean, std_dev);
  }

 private:
  ob::StateSamplerPtr inner_;
};

}  // namespace

bool RrtPlannerOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_clearance >= 0.0)) return fail("rrt.min_clearance must be >= 0");
  if (!(longest_segment > 0.0)) return fail("rrt.longest_segment must be > 0");
  if (!(range > 0.0)) return fail("rrt.range must be > 0, got " + std::to_string(range));
  if (!(time_budget > 0.0)) return fail("rrt.time_budget must be > 0");
  if (attempts < 1) return fail("rrt.attempts must be >= 1, got " + std::to_string(attempts));
  if (!(simplify_time >= 0.0)) return fail("rrt.simplify_time must be >= 0");
  if (!(bounds_margin >= 0.0)) return fail("rrt.bounds_margin must be >= 0");
  return true;
}

struct RrtPlanner::Impl {
  const RobotModel* robot = nullptr;
  RrtPlannerOptions options;
  MapClearance clearance;
  std::shared_ptr<ob::CompoundStateSpace> space;
  ob::SpaceInformationPtr si;
  mutable ChainConfiguration scratch;
  unsigned sampler_count = 0;

  Impl(const RobotModel& r, const PriorMap& map) : robot(&r), clearance(r, map) {}

  void ToConfig(const ob::State* s, ChainConfiguration* c) const {
    const auto* cs = s->as<ob::CompoundState>();
    const auto* se2 = cs->as<ob::SE2StateSpace::StateType>(0);
    const auto* q = cs->as<ob::RealVectorStateSpace::StateType>(1);
    c->x = se2->getX();
    c->y = se2->getY();
    c->yaw = se2->getYaw();
    for (int i = 0; i < robot->num_joints(); ++i) c->q[i] = q->values[i];
  }
  void ToState(const ChainConfiguration& c, ob::State* s) const {
    auto* cs = s->as<ob::CompoundState>();
    auto* se2 = cs->as<ob::SE2StateSpace::StateType>(0);
    se2->setXY(c.x, c.y);
    se2->setYaw(std::remainder(c.yaw, 2.0 * kPi));
    auto* q = cs->as<ob::RealVectorStateSpace::StateType>(1);
    for (int i = 0; i < robot->num_joints(); ++i) q->values[i] = c.q[i];
  }
  bool Valid(const ob::State* s) const {
    if (!si->satisfiesBounds(s)) return false;
    ToConfig(s, &scratch);
    return clearance.Clear(scratch, options.min_clearance);
  }
  // The solution's vertices with the yaw unwrapped along the path.
  std::vector<ChainConfiguration> Vertices(const og::PathGeometric& path) const {
    std::vector<ChainConfiguration> out;
    ChainConfiguration c = scratch;
    for (std::size_t i = 0; i < path.getStateCount(); ++i) {
      const double previous = c.yaw;
      ToConfig(path.getState(i), &c);
      if (i > 0) c.yaw = previous + std::remainder(c.yaw - previous, 2.0 * kPi);
      out.push_back(c);
    }
    return out;
  }
};

RrtPlanner::RrtPlanner(const RobotModel& robot, const PriorMap& map,
                       const Eigen::Vector2d& base_lower, const Eigen::Vector2d& base_upper,
                       const Eigen::VectorXd& joint_centre, const RrtPlannerOptions& options)
    : impl_(std::make_unique<Impl>(robot, map)) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RrtPlanner: " + why);
  if (joint_centre.size() != robot.num_joints()) {
    throw std::invalid_argument("RrtPlanner: joint_centre: expected " +
                                std::to_string(robot.num_joints()) + " values, got " +
                                std::to_string(joint_centre.size()));
  }
  if (!(base_lower.array() < base_upper.array()).all()) {
    throw std::invalid_argument("RrtPlanner: base bounds: expected lower < upper");
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  impl_->options = options;
  impl_->scratch = ChainConfiguration::Neutral(robot);
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bb(2);
  for (int k = 0; k < 2; ++k) {
    bb.setLow(k, base_lower[k]);
    bb.setHigh(k, base_upper[k]);
  }
  se2->setBounds(bb);
  const int n = robot.num_joints();
  auto joints = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds jb(static_cast<unsigned>(n));
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = robot.joints[static_cast<std::size_t>(i)];
    const bool bounded = std::isfinite(j.lower) && std::isfinite(j.upper);
    jb.setLow(i, bounded ? j.lower : joint_centre[i] - kPi);
    jb.setHigh(i, bounded ? j.upper : joint_centre[i] + kPi);
  }
  joints->setBounds(jb);
  impl_->space = std::make_shared<ob::CompoundStateSpace>();
  impl_->space->addSubspace(se2, 1.0);
  impl_->space->addSubspace(joints, 1.0);
  Impl* impl = impl_.get();
  impl_->space->setStateSamplerAllocator([impl](const ob::StateSpace* s) {
    return std::make_shared<SeededUniformSampler>(s, impl->options.seed + impl->sampler_count++);
  });
  impl_->si = std::make_shared<ob::SpaceInformation>(impl_->space);
  impl_->si->setStateValidityChecker([impl](const ob::State* s) { return impl->Valid(s); });
  impl_->si->setStateValidityCheckingResolution(options.longest_segment /
                                                impl_->space->getMaximumExtent());
  impl_->si->setup();
}

RrtPlanner::~RrtPlanner() = default;

const MapClearance& RrtPlanner::clearance() const { return impl_->clearance; }

bool RrtPlanner::IsValid(const ChainConfiguration& config) const {
  config.Validate(*impl_->robot);
  ob::ScopedState<> s(impl_->space);
  impl_->ToState(config, s.get());
  return impl_->Valid(s.get());
}

PlanResult RrtPlanner::Plan(const ChainConfiguration& start,
                            const std::vector<ChainConfiguration>& goals) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  Impl& m = *impl_;
  ob::ScopedState<> s0(m.space);
  m.ToState(start, s0.get());
  if (!m.Valid(s0.get())) {
    result.reason = "start invalid (out of bounds or clearance < " +
                    std::to_string(m.options.min_clearance) + " m)";
    return result;
  }
  auto goal = std::make_shared<ob::GoalStates>(m.si);
  std::vector<int> goal_ids;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    ob::ScopedState<> sg(m.space);
    m.ToState(goals[g], sg.get());
    if (!m.Valid(sg.get())) continue;
    goal->addState(sg);
    goal_ids.push_back(static_cast<int>(g));
  }
  if (goal_ids.empty()) {
    result.reason = "no valid goal (" + std::to_string(goals.size()) + " given)";
    return result;
  }
  std::shared_ptr<og::PathGeometric> path;
  for (int a = 0; a < m.options.attempts && !path; ++a) {
    result.attempts = a + 1;
    auto pdef = std::make_shared<ob::ProblemDefinition>(m.si);
    pdef->addStartState(s0);
    pdef->setGoal(goal);
    og::RRTConnect planner(m.si);
    planner.setRange(m.options.range);
    planner.setProblemDefinition(pdef);
    planner.setup();
    const ob::PlannerStatus status =
        planner.solve(ob::timedPlannerTerminationCondition(m.options.time_budget));
    if (status == ob::PlannerStatus::EXACT_SOLUTION) {
      path = std::make_shared<og::PathGeometric>(*pdef->getSolutionPath()->as<og::PathGeometric>());
    }
  }
  result.plan_ms = MsSince(t0);
  if (!path) {
    result.reason = "no path within " + std::to_string(result.attempts) + " × " +
                    std::to_string(m.options.time_budget) + " s";
    return result;
  }
  const auto t1 = std::chrono::steady_clock::now();
  og::PathGeometric simplified(*path);
  og::PathSimplifier simplifier(m.si);
  if (m.options.simplify_time > 0.0) simplifier.simplify(simplified, m.options.simplify_time);
  // Keep the simplified path only when every segment still checks (it should).
  const bool ok = simplified.check();
  result.simplify_ms = MsSince(t1);
  result.path = m.Vertices(ok ? simplified : *path);
  // The path ends at one of the goal states exactly; find which.
  double best = std::numeric_limits<double>::infinity();
  const ob::State* end = (ok ? simplified : *path).getStates().back();
  for (std::size_t k = 0; k < goal->getStateCount(); ++k) {
    const double d = m.si->distance(end, goal->getState(static_cast<unsigned>(k)));
    if (d < best) {
      best = d;
      result.goal_index = goal_ids[k];
    }
  }
  result.success = true;
  return result;
}

}  // namespace spatialchain
