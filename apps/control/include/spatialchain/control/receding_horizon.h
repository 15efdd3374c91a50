// The solve-and-apply loop shared by the MPC baselines (BASELINES §0, §2, §3): each tick one
// solve of the time-domain problem from the last solution shifted by `shift_s`, the first
// control applied; a failed or non-finite solve stops the robot for the tick and drops the
// warm start.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/control/controller.h"
#include "spatialchain/ocp/problem.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain {

struct RecedingHorizonOptions {
  int first_iterations = 50;  // the first solve after Reset (cold)
  int iterations = 4;         // every later solve (warm)
  double shift_s = 0.05;      // warm-start shift [s] (one control period)
  double time_limit_s = 0.0;  // per solve (0: none)
  // Backend options "<id>.<name>" (SolverOptions::backend); keys of other backends are ignored
  // by the one in use, unknown keys refused at construction.
  std::map<std::string, std::string> backend_options;

  bool IsValid(std::string* why) const;
};

class RecedingHorizon {
 public:
  // Throws std::invalid_argument for an unknown or unavailable backend or bad options.
  RecedingHorizon(const std::string& backend, const RecedingHorizonOptions& options);

  const std::string& backend() const { return backend_; }
  const RecedingHorizonOptions& options() const { return options_; }
  // Forget the last solution: the next solve is a first one, from zero controls.
  void Reset();

  // Solves `problem` (stages of `dts`) and fills cmd: u = the robot part (first `robot_nu`
  // entries) of the first stage's controls, status, iterations, cost, violation, solver id,
  // timing.solve_us. A status other than solved / iteration or time limit, or non-finite
  // controls, is a stop (MakeStop with the reason).
  void Solve(const StagewiseProblem& problem, const std::vector<double>& dts, int robot_nu,
             ControlCommand* cmd);

  const SolveResult& last_result() const { return result_; }
  // The initial guess of the last solve (the shifted previous solution, or zeros).
  const Eigen::VectorXd& last_guess() const { return guess_; }
  bool last_warm_started() const { return warm_started_; }

 private:
  std::string backend_;
  RecedingHorizonOptions options_;
  std::unique_ptr<Solver> solver_;
  SolverOptions solver_options_;
  WarmStart warm_;
  Eigen::VectorXd guess_;
  SolveResult result_;
  bool first_ = true;
  bool warm_started_ = false;
};

}  // namespace spatialchain
