// Reading a backend's "<id>.<name>" options (SolverOptions::backend), shared by the backends
// so that their checks and error messages agree.
#pragma once

#include <cstddef>
#include <string>

#include "spatialchain/solvers/solver.h"

namespace spatialchain::internal {

// Throws std::invalid_argument on a key "<id>.<name>" whose name is not one of `known`:
// "unknown option '<key>' for backend '<id>' (known: <id>.<known[0]>, ...)". Keys of other
// backends are not ours to judge.
void RejectUnknownOptions(const SolverOptions& options, const std::string& id,
                          const char* const* known, std::size_t count);

template <std::size_t N>
void RejectUnknownOptions(const SolverOptions& options, const std::string& id,
                          const char* const (&known)[N]) {
  RejectUnknownOptions(options, id, known, N);
}

// Option "<id>.<name>" (`fallback` when absent) as a finite number > `min`, or >= `min` when
// `inclusive`; else std::invalid_argument "option '<id>.<name>': expected a finite number > min,
// got <value>".
double FiniteNumberOption(const SolverOptions& options, const std::string& id, const char* name,
                          double fallback, double min, bool inclusive);

}  // namespace spatialchain::internal
