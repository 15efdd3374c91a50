// Semidefinite programs in standard primal form and the SDP backends that solve them.
//
//   primal:  minimise ⟨C, X⟩  s.t.  ⟨A_i, X⟩ = b_i (i = 1..m),  X = blkdiag(X_1, …, X_K) ⪰ 0
//   dual:    maximise bᵀy     s.t.  Z = C − Σ_i y_i A_i ⪰ 0
//
// Blocks are dense PSD matrices or nonnegative vectors (an LP block, X_k diagonal). Backends
// ("csdp", "dsdp") translate to their own conventions; callers always see this form. The
// libraries keep global state, so every call into them is serialised by one process-wide mutex.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace spatialchain {

struct SdpBlock {
  enum class Kind { kPsd, kNonnegative };
  Kind kind = Kind::kPsd;
  int size = 0;
};

// One entry of a symmetric data matrix: value at (row, col) and, when row ≠ col, also at
// (col, row). Zero-based; stored with row ≤ col.
struct SdpEntry {
  int block = 0;
  int row = 0;
  int col = 0;
  double value = 0.0;
};

struct SdpProblem {
  std::vector<SdpBlock> blocks;
  std::vector<SdpEntry> objective;                 // C
  std::vector<std::vector<SdpEntry>> constraints;  // A_1 … A_m
  Eigen::VectorXd rhs;                             // b (m)

  int num_constraints() const { return static_cast<int>(constraints.size()); }
  // Block indices, triangle, sizes, finiteness, duplicate entries; an LP block takes diagonal
  // entries only.
  bool IsValid(std::string* why) const;
};

enum class SdpStatus {
  kOptimal,           // converged to the requested tolerances
  kReducedAccuracy,   // converged, but only to a looser accuracy (CSDP code 3 / DSDP short step)
  kPrimalInfeasible,  // no X ⪰ 0 satisfies the constraints (the dual is unbounded)
  kDualInfeasible,    // no y makes Z ⪰ 0 (the primal is unbounded)
  kIterationLimit,
  kNumericalFailure,
  kInvalidProblem,  // the problem failed IsValid (no solver was called)
};
const char* SdpStatusName(SdpStatus s);
inline bool SdpSucceeded(SdpStatus s) {
  return s == SdpStatus::kOptimal || s == SdpStatus::kReducedAccuracy;
}

struct SdpResult {
  SdpStatus status = SdpStatus::kNumericalFailure;
  // The optimal value as the backend knows it best: CSDP the primal ⟨C, X⟩, DSDP (a dual
  // method, X recovered afterwards) the dual bᵀy. Equal within the tolerance when optimal.
  double objective = 0.0;
  double primal_objective = 0.0;        // ⟨C, X⟩
  double dual_objective = 0.0;          // bᵀy
  std::vector<Eigen::MatrixXd> primal;  // X per block (LP blocks: size x 1 column)
  Eigen::VectorXd dual;                 // y (m)
  int iterations = -1;                  // when the backend reports it
  std::string message;                  // backend return code, for diagnostics
};

struct SdpOptions {
  double tolerance = 1e-8;  // relative gap / feasibility tolerance asked of the backend
  int max_iterations = 100;
  bool IsValid(std::string* why) const;
};

class SdpSolver {
 public:
  virtual ~SdpSolver() = default;
  virtual std::string id() const = 0;
  // Thread-safe: calls are serialised internally. Never prints, never reads files.
  virtual SdpResult Solve(const SdpProblem& problem) const = 0;
};

// Backend ids compiled in: "csdp", "dsdp".
std::vector<std::string> SdpSolverIds();
// Throws std::invalid_argument for an unknown id or invalid options.
std::unique_ptr<SdpSolver> MakeSdpSolver(const std::string& id, const SdpOptions& options = {});

}  // namespace spatialchain
