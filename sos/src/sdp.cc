#include "spatialchain/sos/sdp.h"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "sdp_backends.h"

namespace spatialchain {
namespace sdp_internal {

std::mutex& LibraryMutex() {
  static std::mutex m;
  return m;
}

int TotalSize(const SdpProblem& problem) {
  int n = 0;
  for (const auto& b : problem.blocks) n += b.size;
  return n;
}

}  // namespace sdp_internal

const char* SdpStatusName(SdpStatus s) {
  switch (s) {
    case SdpStatus::kOptimal:
      return "optimal";
    case SdpStatus::kReducedAccuracy:
      return "reduced_accuracy";
    case SdpStatus::kPrimalInfeasible:
      return "primal_infeasible";
    case SdpStatus::kDualInfeasible:
      return "dual_infeasible";
    case SdpStatus::kIterationLimit:
      return "iteration_limit";
    case SdpStatus::kNumericalFailure:
      return "numerical_failure";
    case SdpStatus::kInvalidProblem:
      return "invalid_problem";
  }
  return "?";
}

namespace {
bool CheckEntries(const SdpProblem& p, const std::vector<SdpEntry>& entries,
                  const std::string& what, std::string* why) {
  std::set<std::tuple<int, int, int>> seen;
  for (const auto& e : entries) {
    std::ostringstream os;
    if (e.block < 0 || e.block >= static_cast<int>(p.blocks.size())) {
      os << what << ": expected block index in [0, " << p.blocks.size() << "), got " << e.block;
    } else {
      const SdpBlock& b = p.blocks[e.block];
      if (e.row < 0 || e.col < e.row || e.col >= b.size) {
        os << what << ": expected 0 <= row <= col < " << b.size << " in block " << e.block
           << ", got (" << e.row << ", " << e.col << ")";
      } else if (b.kind == SdpBlock::Kind::kNonnegative && e.row != e.col) {
        os << what << ": expected a diagonal entry in LP block " << e.block << ", got (" << e.row
           << ", " << e.col << ")";
      } else if (!std::isfinite(e.value)) {
        os << what << ": expected finite values, got " << e.value;
      } else if (!seen.insert({e.block, e.row, e.col}).second) {
        os << what << ": duplicate entry (" << e.block << ", " << e.row << ", " << e.col << ")";
      }
    }
    if (!os.str().empty()) {
      if (why) *why = os.str();
      return false;
    }
  }
  return true;
}
}  // namespace

bool SdpProblem::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (blocks.empty()) return fail("SDP: expected at least one block, got 0");
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (blocks[k].size < 1) {
      return fail("SDP: expected block sizes >= 1, got " + std::to_string(blocks[k].size) +
                  " for block " + std::to_string(k));
    }
  }
  if (constraints.empty()) return fail("SDP: expected at least one constraint, got 0");
  if (rhs.size() != static_cast<Eigen::Index>(constraints.size())) {
    return fail("SDP: expected rhs of size " + std::to_string(constraints.size()) + ", got " +
                std::to_string(rhs.size()));
  }
  if (!rhs.allFinite()) return fail("SDP: expected a finite rhs");
  if (!CheckEntries(*this, objective, "SDP objective", why)) return false;
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    if (constraints[i].empty()) {
      return fail("SDP: expected every constraint to have an entry, constraint " +
                  std::to_string(i) + " is empty");
    }
    if (!CheckEntries(*this, constraints[i], "SDP constraint " + std::to_string(i), why)) {
      return false;
    }
  }
  return true;
}

bool SdpOptions::IsValid(std::string* why) const {
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    if (why)
      *why = "SdpOptions.tolerance: expected a value in (0, 1), got " + std::to_string(tolerance);
    return false;
  }
  if (max_iterations < 1) {
    if (why) {
      *why = "SdpOptions.max_iterations: expected >= 1, got " + std::to_string(max_iterations);
    }
    return false;
  }
  return true;
}

std::vector<std::string> SdpSolverIds() { return {"csdp", "dsdp"}; }

std::unique_ptr<SdpSolver> MakeSdpSolver(const std::string& id, const SdpOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (id == "csdp") return sdp_internal::MakeCsdpSolver(options);
  if (id == "dsdp") return sdp_internal::MakeDsdpSolver(options);
  throw std::invalid_argument("SDP backend: expected \"csdp\" or \"dsdp\", got \"" + id + "\"");
}

}  // namespace spatialchain
