// The Python-side problem: one stage-wise problem (shared, immutable), its default initial
// guess and the evaluation buffers the Python methods reuse.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "spatialchain/formulation/robot_model.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain::python {

struct ProblemHandle {
  ProblemHandle(std::shared_ptr<const StagewiseProblem> p, std::string n, std::string d,
                Eigen::VectorXd guess, bool feasible)
      : problem(std::move(p)),
        name(std::move(n)),
        description(std::move(d)),
        initial_guess(guess.size() ? std::move(guess) : Eigen::VectorXd::Zero(problem->nu_total())),
        expect_feasible(feasible),
        data(CreateProblemData(*problem)) {}

  std::shared_ptr<const StagewiseProblem> problem;
  std::string name, description;
  Eigen::VectorXd initial_guess;
  bool expect_feasible = true;
  ProblemData data;  // buffers of the evaluation methods (calls hold the GIL)
};

}  // namespace spatialchain::python
