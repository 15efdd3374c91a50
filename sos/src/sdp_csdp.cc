// CSDP backend. easy_sdp() would call initparams(), which reads ./param.csdp and takes the print
// level from it; we set up CSDP's work storage ourselves and call sdp() with our own parameters
// and print level 0, so the working directory and stdout are never touched.
#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <vector>

extern "C" {
#include <csdp/declarations.h>
}

#include "sdp_backends.h"

namespace spatialchain::sdp_internal {
namespace {

template <typename T>
T* Alloc(std::size_t n) {
  // CSDP frees these with free(): allocate with calloc.
  void* p = std::calloc(n == 0 ? 1 : n, sizeof(T));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

std::size_t Col(int i, int j, int n) {  // zero-based (i, j) in a column-major n x n block
  return static_cast<std::size_t>(j) * n + i;
}

// Work storage of sdp(), released in the destructor.
struct Workspace {
  int n = 0, k = 0;
  blockmatrix work1{}, work2{}, work3{}, bestx{}, bestz{}, cholxinv{}, cholzinv{}, Zi{}, dZ{}, dX{};
  std::vector<double> besty, wv[8], diagO, rhs, dy, dy1, Fp, O;
  std::vector<sparseblock*> byblocks;
  constraintmatrix fill{nullptr};
  bool allocated = false;

  Workspace(int n_, int k_, const blockmatrix& C) : n(n_), k(k_) {
    alloc_mat(C, &work1);
    alloc_mat(C, &work2);
    alloc_mat(C, &work3);
    alloc_mat_packed(C, &bestx);
    alloc_mat_packed(C, &bestz);
    alloc_mat_packed(C, &cholxinv);
    alloc_mat_packed(C, &cholzinv);
    alloc_mat(C, &Zi);
    alloc_mat(C, &dZ);
    alloc_mat(C, &dX);
    allocated = true;
    const std::size_t nk = static_cast<std::size_t>(std::max(n, k)) + 1;
    besty.assign(k + 1, 0.0);
    for (auto& v : wv) v.assign(nk, 0.0);
    diagO.assign(nk, 0.0);
    rhs.assign(k + 1, 0.0);
    dy.assign(k + 1, 0.0);
    dy1.assign(k + 1, 0.0);
    Fp.assign(k + 1, 0.0);
    const int ldam = (k % 2 == 0) ? k + 1 : k;  // CSDP's cache-friendly leading dimension
    O.assign(static_cast<std::size_t>(ldam) * ldam, 0.0);
    byblocks.assign(C.nblocks + 1, nullptr);
  }
  ~Workspace() {
    if (allocated) {
      free_mat(work1);
      free_mat(work2);
      free_mat(work3);
      free_mat_packed(bestx);
      free_mat_packed(bestz);
      free_mat_packed(cholxinv);
      free_mat_packed(cholzinv);
      free_mat(Zi);
      free_mat(dZ);
      free_mat(dX);
    }
    sparseblock* p = fill.blocks;
    while (p) {
      std::free(p->entries);
      std::free(p->iindices);
      std::free(p->jindices);
      sparseblock* next = p->next;
      std::free(p);
      p = next;
    }
  }
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;
};

// The CSDP problem (C, a, constraints) and solution (X, y, Z); free_prob releases all of it.
struct CsdpProblem {
  int n = 0, k = 0;
  blockmatrix C{0, nullptr};
  double* a = nullptr;
  constraintmatrix* constraints = nullptr;
  blockmatrix X{0, nullptr}, Z{0, nullptr};
  double* y = nullptr;
  bool has_solution = false;

  ~CsdpProblem() {
    if (has_solution) {
      free_prob(n, k, C, a, constraints, X, y, Z);
      return;
    }
    // Built but never solved: release what free_prob would.
    if (constraints) {
      for (int i = 1; i <= k; ++i) {
        sparseblock* p = constraints[i].blocks;
        while (p) {
          std::free(p->entries);
          std::free(p->iindices);
          std::free(p->jindices);
          sparseblock* next = p->next;
          std::free(p);
          p = next;
        }
      }
      std::free(constraints);
    }
    std::free(a);
    if (C.blocks) free_mat(C);
  }
};

class CsdpSolver final : public SdpSolver {
 public:
  explicit CsdpSolver(const SdpOptions& o) : options_(o) {}
  std::string id() const override { return "csdp"; }

  SdpResult Solve(const SdpProblem& problem) const override {
    SdpResult result;
    std::string why;
    if (!problem.IsValid(&why)) {
      result.status = SdpStatus::kInvalidProblem;
      result.message = why;
      return result;
    }
    std::lock_guard<std::mutex> lock(LibraryMutex());
    CsdpProblem P;
    Build(problem, &P);

    paramstruc params;
    params.axtol = options_.tolerance;
    params.atytol = options_.tolerance;
    params.objtol = options_.tolerance;
    params.pinftol = 1e8;
    params.dinftol = 1e8;
    params.maxiter = options_.max_iterations;
    params.minstepfrac = 0.90;
    params.maxstepfrac = 0.97;
    params.minstepp = 1e-8;
    params.minstepd = 1e-8;
    params.usexzgap = 1;
    params.tweakgap = 0;
    params.affine = 0;
    params.perturbobj = 1.0;
    params.fastmode = 0;

    initsoln(P.n, P.k, P.C, P.a, P.constraints, &P.X, &P.y, &P.Z);
    P.has_solution = true;

    double pobj = 0.0, dobj = 0.0;
    int ret = 0;
    {
      Workspace w(P.n, P.k, P.C);
      PrepareConstraints(&P, &w);
      ret = sdp(P.n, P.k, P.C, P.a, 0.0, P.constraints, w.byblocks.data(), w.fill, P.X, P.y, P.Z,
                w.cholxinv, w.cholzinv, &pobj, &dobj, w.work1, w.work2, w.work3, w.wv[0].data(),
                w.wv[1].data(), w.wv[2].data(), w.wv[3].data(), w.wv[4].data(), w.wv[5].data(),
                w.wv[6].data(), w.wv[7].data(), w.diagO.data(), w.bestx, w.besty.data(), w.bestz,
                w.Zi, w.O.data(), w.rhs.data(), w.dZ, w.dX, w.dy.data(), w.dy1.data(), w.Fp.data(),
                /*printlevel=*/0, params);
    }
    result.message = "csdp return code " + std::to_string(ret);
    switch (ret) {
      case 0:
        result.status = SdpStatus::kOptimal;
        break;
      case 1:
        result.status = SdpStatus::kPrimalInfeasible;
        break;
      case 2:
        result.status = SdpStatus::kDualInfeasible;
        break;
      case 3:
        result.status = SdpStatus::kReducedAccuracy;
        break;
      case 4:
        result.status = SdpStatus::kIterationLimit;
        break;
      default:
        result.status = SdpStatus::kNumericalFailure;
        break;
    }
    // CSDP maximises tr(C' X) with C' = -C; its dual variable is -y of our form.
    result.primal_objective = -pobj;
    result.dual_objective = -dobj;
    result.objective = result.primal_objective;
    result.dual.resize(P.k);
    for (int i = 0; i < P.k; ++i) result.dual[i] = -P.y[i + 1];
    result.primal.resize(problem.blocks.size());
    for (std::size_t b = 0; b < problem.blocks.size(); ++b) {
      const int nb = problem.blocks[b].size;
      const blockrec& blk = P.X.blocks[b + 1];
      if (problem.blocks[b].kind == SdpBlock::Kind::kPsd) {
        result.primal[b].resize(nb, nb);
        for (int j = 0; j < nb; ++j)
          for (int i = 0; i < nb; ++i) result.primal[b](i, j) = blk.data.mat[Col(i, j, nb)];
      } else {
        result.primal[b].resize(nb, 1);
        for (int i = 0; i < nb; ++i) result.primal[b](i, 0) = blk.data.vec[i + 1];
      }
    }
    return result;
  }

 private:
  static void Build(const SdpProblem& pr, CsdpProblem* P) {
    const int nb = static_cast<int>(pr.blocks.size());
    P->n = TotalSize(pr);
    P->k = pr.num_constraints();
    P->C.nblocks = nb;
    P->C.blocks = Alloc<blockrec>(nb + 1);
    for (int b = 0; b < nb; ++b) {
      blockrec& r = P->C.blocks[b + 1];
      const int s = pr.blocks[b].size;
      r.blocksize = s;
      if (pr.blocks[b].kind == SdpBlock::Kind::kPsd) {
        r.blockcategory = MATRIX;
        r.data.mat = Alloc<double>(static_cast<std::size_t>(s) * s);
      } else {
        r.blockcategory = DIAG;
        r.data.vec = Alloc<double>(s + 1);
      }
    }
    for (const auto& e : pr.objective) {
      blockrec& r = P->C.blocks[e.block + 1];
      if (r.blockcategory == MATRIX) {
        r.data.mat[Col(e.row, e.col, r.blocksize)] = -e.value;
        r.data.mat[Col(e.col, e.row, r.blocksize)] = -e.value;
      } else {
        r.data.vec[e.row + 1] = -e.value;
      }
    }
    P->a = Alloc<double>(P->k + 1);
    for (int i = 0; i < P->k; ++i) P->a[i + 1] = pr.rhs[i];
    P->constraints = Alloc<constraintmatrix>(P->k + 1);
    for (int i = 0; i < P->k; ++i) {
      std::map<int, std::vector<const SdpEntry*>> by_block;
      for (const auto& e : pr.constraints[i]) by_block[e.block].push_back(&e);
      sparseblock* tail = nullptr;
      for (auto& [block, entries] : by_block) {
        // CSDP wants entries of a block ordered; upper triangle, 1-based.
        std::sort(entries.begin(), entries.end(), [](const SdpEntry* x, const SdpEntry* y) {
          return x->row != y->row ? x->row < y->row : x->col < y->col;
        });
        auto* sb = Alloc<sparseblock>(1);
        const int cnt = static_cast<int>(entries.size());
        sb->entries = Alloc<double>(cnt + 1);
        sb->iindices = Alloc<int>(cnt + 1);
        sb->jindices = Alloc<int>(cnt + 1);
        for (int t = 0; t < cnt; ++t) {
          sb->entries[t + 1] = entries[t]->value;
          sb->iindices[t + 1] = entries[t]->row + 1;
          sb->jindices[t + 1] = entries[t]->col + 1;
        }
        sb->numentries = cnt;
        sb->blocknum = block + 1;
        sb->blocksize = pr.blocks[block].size;
        sb->constraintnum = i + 1;
        sb->next = nullptr;
        sb->nextbyblock = nullptr;
        if (tail)
          tail->next = sb;
        else
          P->constraints[i + 1].blocks = sb;
        tail = sb;
      }
    }
  }

  // What easy_sdp does before sdp(): sparsity flags, per-block cross links, fill, sorting.
  static void PrepareConstraints(CsdpProblem* P, Workspace* w) {
    std::vector<sparseblock*> last(P->C.nblocks + 1, nullptr);
    for (int i = 1; i <= P->k; ++i) {
      for (sparseblock* p = P->constraints[i].blocks; p; p = p->next) {
        const bool dense = p->numentries > 0.25 * p->blocksize && p->numentries > 15;
        p->issparse = (dense && P->C.blocks[p->blocknum].blockcategory != DIAG) ? 0 : 1;
        p->nextbyblock = nullptr;
        if (last[p->blocknum])
          last[p->blocknum]->nextbyblock = p;
        else
          w->byblocks[p->blocknum] = p;
        last[p->blocknum] = p;
      }
    }
    makefill(P->k, P->C, P->constraints, &w->fill, w->work1, 0);
    sort_entries(P->k, P->C, P->constraints);
  }

  SdpOptions options_;
};

}  // namespace

std::unique_ptr<SdpSolver> MakeCsdpSolver(const SdpOptions& options) {
  return std::make_unique<CsdpSolver>(options);
}

}  // namespace spatialchain::sdp_internal
