// Factories of the backends (private to solvers/; users go through MakeSolver).
#pragma once

#include <memory>

#include "spatialchain/solvers/solver.h"

namespace spatialchain::internal {

std::unique_ptr<Solver> MakeAlddpSolver();
std::unique_ptr<Solver> MakeIpoptSolver(bool single_shooting);
std::unique_ptr<Solver> MakeCeresSolver();
std::unique_ptr<Solver> MakeNloptSolver();

}  // namespace spatialchain::internal
