// GoogleTest printers for solver types (readable failure messages in the backend tests).
#pragma once

#include <ostream>

#include "spatialchain/solvers/solver.h"

namespace spatialchain {

inline void PrintTo(SolveStatus s, std::ostream* os) { *os << ToString(s); }

}  // namespace spatialchain
