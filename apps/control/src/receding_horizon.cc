#include "spatialchain/control/receding_horizon.h"

#include <cmath>
#include <stdexcept>

#include "spatialchain/formulation/time_domain_problem.h"

namespace spatialchain {

bool RecedingHorizonOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (first_iterations < 1 || iterations < 1) {
    return fail("iterations must be >= 1, got first " + std::to_string(first_iterations) +
                ", then " + std::to_string(iterations));
  }
  if (!(shift_s >= 0.0) || !std::isfinite(shift_s)) {
    return fail("shift_s must be finite and >= 0, got " + std::to_string(shift_s));
  }
  if (!(time_limit_s >= 0.0) || !std::isfinite(time_limit_s)) {
    return fail("time_limit_s must be finite and >= 0, got " + std::to_string(time_limit_s));
  }
  return true;
}

RecedingHorizon::RecedingHorizon(const std::string& backend, const RecedingHorizonOptions& options)
    : backend_(backend), options_(options), solver_(MakeSolver(backend)) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("receding horizon: " + why);
  if (!solver_->available()) {
    throw std::invalid_argument("backend '" + backend + "' is not available in this build");
  }
  solver_options_.constraint_tolerance = 1e-5;
  solver_options_.stationarity_tolerance = 1e-5;
  solver_options_.time_limit_s = options.time_limit_s;
  solver_options_.backend = options.backend_options;
  CheckBackendOptions(solver_options_);
}

void RecedingHorizon::Reset() {
  warm_ = WarmStart();
  first_ = true;
}

void RecedingHorizon::Solve(const StagewiseProblem& problem, const std::vector<double>& dts,
                            int robot_nu, ControlCommand* cmd) {
  const int nu = problem.nu_total();
  warm_started_ = !first_ && warm_.us.size() == nu;
  if (!warm_started_) warm_ = WarmStart();
  guess_ = warm_started_ ? warm_.us : Eigen::VectorXd::Zero(nu);
  solver_options_.max_iterations = first_ ? options_.first_iterations : options_.iterations;
  result_ = solver_->Solve(problem, guess_, solver_options_, warm_started_ ? &warm_ : nullptr);
  cmd->solver_id = result_.solver_id.empty() ? backend_ : result_.solver_id;
  cmd->status = result_.status;
  cmd->iterations = result_.iterations;
  cmd->cost = result_.cost;
  cmd->max_violation = result_.max_violation;
  cmd->timing.solve_us = result_.solve_time_s * 1e6;
  const bool usable = result_.status == SolveStatus::kSolved ||
                      result_.status == SolveStatus::kIterationLimit ||
                      result_.status == SolveStatus::kTimeLimit;
  if (!usable || result_.us.size() != nu || !result_.us.allFinite() || problem.nu(0) < robot_nu) {
    MakeStop(cmd, std::string("solver: ") + ToString(result_.status) +
                      (result_.message.empty() ? "" : ": " + result_.message));
    Reset();
    return;
  }
  cmd->u = result_.us.head(robot_nu);
  warm_ = result_.warm_start;
  warm_.us = ShiftControls(problem, dts, result_.us, options_.shift_s);
  warm_.xs.clear();  // the knots of the shifted controls differ; backends roll out again
  first_ = false;
}

}  // namespace spatialchain
