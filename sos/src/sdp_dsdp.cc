// DSDP backend. DSDP's (P)/(D) pair is exactly our standard form:
//   (P) min ⟨C, X⟩ s.t. ⟨A_i, X⟩ = b_i, X ⪰ 0;   (D) max bᵀy s.t. C − Σ y_i A_i ⪰ 0.
// PSD blocks go into one SDPCone (packed lower-triangular storage), LP blocks into one LPCone.
// DSDP keeps pointers to the data arrays, so they live until DSDPDestroy.
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

extern "C" {
#include <dsdp5.h>
}

#include "sdp_backends.h"

namespace spatialchain::sdp_internal {
namespace {

// Relative primal-dual gap accepted as "reduced accuracy" when DSDP stops early.
constexpr double kReducedGap = 1e-5;

struct DsdpHandle {
  DSDP dsdp = nullptr;
  ~DsdpHandle() {
    if (dsdp) DSDPDestroy(dsdp);
  }
};

struct SparseVec {  // one data matrix of one PSD block, packed lower-triangular
  std::vector<int> index;
  std::vector<double> value;
};

class DsdpSolver final : public SdpSolver {
 public:
  explicit DsdpSolver(const SdpOptions& o) : options_(o) {}
  std::string id() const override { return "dsdp"; }

  SdpResult Solve(const SdpProblem& pr) const override {
    std::string why;
    if (!pr.IsValid(&why)) {
      SdpResult result;
      result.status = SdpStatus::kInvalidProblem;
      result.message = why;
      return result;
    }
    SdpResult first = SolveOnce(pr);
    if (first.status == SdpStatus::kOptimal || first.status == SdpStatus::kPrimalInfeasible ||
        first.status == SdpStatus::kDualInfeasible) {
      return first;
    }
    // DSDP stops on a numerical error in about 1% of our small LPs; the same problem with
    // rescaled rows and objective (an equivalent problem, another iterate path) converges.
    static constexpr double kObjectiveScale[2] = {2.0, 0.5};
    static constexpr double kRowSlope[2] = {0.3, 0.7};
    for (int attempt = 0; attempt < 2; ++attempt) {
      const double s = kObjectiveScale[attempt];
      SdpProblem q = pr;
      for (auto& e : q.objective) e.value *= s;
      std::vector<double> f(pr.constraints.size());
      for (std::size_t i = 0; i < f.size(); ++i) {
        f[i] = 1.0 + kRowSlope[attempt] * static_cast<double>(i);
        for (auto& e : q.constraints[i]) e.value *= f[i];
        q.rhs[i] *= f[i];
      }
      SdpResult r = SolveOnce(q);
      // Undo: same X; objectives / s; y_i = y'_i f_i / s.
      r.primal_objective /= s;
      r.dual_objective /= s;
      r.objective /= s;
      for (std::size_t i = 0; i < f.size(); ++i) r.dual[i] *= f[i] / s;
      r.message += " (after rescaled retry " + std::to_string(attempt + 1) +
                   "; first: " + first.message + ")";
      if (r.status == SdpStatus::kOptimal) return r;
      if (SdpSucceeded(r.status) && !SdpSucceeded(first.status)) first = r;
    }
    return first;
  }

 private:
  SdpResult SolveOnce(const SdpProblem& pr) const {
    SdpResult result;
    const int m = pr.num_constraints();
    const int nb = static_cast<int>(pr.blocks.size());

    // Map our blocks to SDPCone blocks and LP-cone rows.
    std::vector<int> cone_block(nb, -1), lp_offset(nb, -1);
    int n_psd = 0, n_lp = 0;
    for (int b = 0; b < nb; ++b) {
      if (pr.blocks[b].kind == SdpBlock::Kind::kPsd) {
        cone_block[b] = n_psd++;
      } else {
        lp_offset[b] = n_lp;
        n_lp += pr.blocks[b].size;
      }
    }
    // Data: matrix 0 is C, matrix i is A_i.
    std::vector<std::vector<SparseVec>> psd(n_psd, std::vector<SparseVec>(m + 1));
    std::vector<std::vector<std::pair<int, double>>> lp_cols(m + 1);
    auto add = [&](int var, const SdpEntry& e) {
      if (pr.blocks[e.block].kind == SdpBlock::Kind::kPsd) {
        SparseVec& v = psd[cone_block[e.block]][var];
        // Packed lower triangle, row-major: (r, c) with r >= c at r(r+1)/2 + c.
        v.index.push_back(e.col * (e.col + 1) / 2 + e.row);
        v.value.push_back(e.value);
      } else {
        lp_cols[var].push_back({lp_offset[e.block] + e.row, e.value});
      }
    };
    for (const auto& e : pr.objective) add(0, e);
    for (int i = 0; i < m; ++i)
      for (const auto& e : pr.constraints[i]) add(i + 1, e);
    std::vector<int> lp_ik, lp_rows;
    std::vector<double> lp_vals;
    if (n_lp > 0) {
      lp_ik.push_back(0);
      for (int var = 0; var <= m; ++var) {
        auto& col = lp_cols[var];
        std::sort(col.begin(), col.end());
        for (const auto& [row, val] : col) {
          lp_rows.push_back(row);
          lp_vals.push_back(val);
        }
        lp_ik.push_back(static_cast<int>(lp_rows.size()));
      }
    }

    std::lock_guard<std::mutex> lock(LibraryMutex());
    DsdpHandle h;
    int info = DSDPCreate(m, &h.dsdp);
    for (int i = 0; i < m && info == 0; ++i) info = DSDPSetDualObjective(h.dsdp, i + 1, pr.rhs[i]);
    SDPCone sdpcone = nullptr;
    LPCone lpcone = nullptr;
    if (info == 0 && n_psd > 0) {
      info = DSDPCreateSDPCone(h.dsdp, n_psd, &sdpcone);
      for (int b = 0; b < nb && info == 0; ++b) {
        if (cone_block[b] < 0) continue;
        const int cb = cone_block[b];
        const int size = pr.blocks[b].size;
        info = SDPConeSetBlockSize(sdpcone, cb, size);
        for (int var = 0; var <= m && info == 0; ++var) {
          SparseVec& v = psd[cb][var];
          if (v.index.empty()) continue;
          info = SDPConeSetASparseVecMat(sdpcone, cb, var, size, 1.0, 0, v.index.data(),
                                         v.value.data(), static_cast<int>(v.index.size()));
        }
      }
    }
    if (info == 0 && n_lp > 0) {
      info = DSDPCreateLPCone(h.dsdp, &lpcone);
      if (info == 0)
        info = LPConeSetData(lpcone, n_lp, lp_ik.data(), lp_rows.data(), lp_vals.data());
    }
    if (info == 0) info = DSDPSetGapTolerance(h.dsdp, options_.tolerance);
    if (info == 0) info = DSDPSetPTolerance(h.dsdp, options_.tolerance);
    if (info == 0) info = DSDPSetMaxIts(h.dsdp, options_.max_iterations);
    if (info == 0) info = DSDPSetStandardMonitor(h.dsdp, 0);
    if (info == 0) info = DSDPSetup(h.dsdp);
    if (info != 0) {
      result.status = SdpStatus::kNumericalFailure;
      result.message = "dsdp setup failed with code " + std::to_string(info);
      return result;
    }
    info = DSDPSolve(h.dsdp);
    if (info == 0) info = DSDPComputeX(h.dsdp);
    DSDPTerminationReason reason = CONTINUE_ITERATING;
    DSDPSolutionType type = DSDP_PDUNKNOWN;
    DSDPStopReason(h.dsdp, &reason);
    DSDPGetSolutionType(h.dsdp, &type);
    int its = -1;
    DSDPGetIts(h.dsdp, &its);
    result.iterations = its;
    result.message = "dsdp info " + std::to_string(info) + ", stop reason " +
                     std::to_string(static_cast<int>(reason)) + ", solution type " +
                     std::to_string(static_cast<int>(type));
    double pobj = 0.0, dobj = 0.0;
    DSDPGetPObjective(h.dsdp, &pobj);
    DSDPGetDObjective(h.dsdp, &dobj);
    const double rel_gap = std::abs(pobj - dobj) / (1.0 + std::abs(dobj));
    if (info != 0) {
      result.status = SdpStatus::kNumericalFailure;
    } else if (type == DSDP_UNBOUNDED) {
      result.status = SdpStatus::kPrimalInfeasible;
    } else if (type == DSDP_INFEASIBLE) {
      result.status = SdpStatus::kDualInfeasible;
    } else if (reason == DSDP_CONVERGED && type == DSDP_PDFEASIBLE) {
      result.status = SdpStatus::kOptimal;
    } else if (reason == DSDP_MAX_IT) {
      result.status = SdpStatus::kIterationLimit;
    } else if ((reason == DSDP_SMALL_STEPS || reason == DSDP_NUMERICAL_ERROR) &&
               type == DSDP_PDFEASIBLE && rel_gap <= kReducedGap) {
      // DSDP often stops this way just short of a tight gap tolerance.
      result.status = SdpStatus::kReducedAccuracy;
    } else {
      result.status = SdpStatus::kNumericalFailure;
    }
    result.primal_objective = pobj;
    result.dual_objective = dobj;
    // DSDP is a dual method: bᵀy is its accurate value, X is recovered afterwards.
    result.objective = dobj;
    result.dual.resize(m);
    DSDPGetY(h.dsdp, result.dual.data(), m);
    result.primal.resize(nb);
    for (int b = 0; b < nb; ++b) {
      const int size = pr.blocks[b].size;
      if (cone_block[b] >= 0) {
        double* x = nullptr;
        int nn = 0;
        result.primal[b] = Eigen::MatrixXd::Zero(size, size);
        if (SDPConeGetXArray(sdpcone, cone_block[b], &x, &nn) == 0 && x &&
            nn >= size * (size + 1) / 2) {
          for (int r = 0; r < size; ++r)
            for (int c = 0; c <= r; ++c) {
              result.primal[b](r, c) = result.primal[b](c, r) = x[r * (r + 1) / 2 + c];
            }
        }
      } else {
        double* x = nullptr;
        int nn = 0;
        result.primal[b] = Eigen::MatrixXd::Zero(size, 1);
        if (LPConeGetXArray(lpcone, &x, &nn) == 0 && x && nn >= lp_offset[b] + size) {
          for (int r = 0; r < size; ++r) result.primal[b](r, 0) = x[lp_offset[b] + r];
        }
      }
    }
    return result;
  }

  SdpOptions options_;
};

}  // namespace

std::unique_ptr<SdpSolver> MakeDsdpSolver(const SdpOptions& options) {
  return std::make_unique<DsdpSolver>(options);
}

}  // namespace spatialchain::sdp_internal
