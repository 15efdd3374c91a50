// Small dense box-constrained QP and Cholesky helpers of the AL-DDP backward pass.
//
// Private to solvers/. Everything works on preallocated buffers (the top-left / head part of
// n_max-sized storage) so that the backward pass never touches the heap.
#pragma once

#include <Eigen/Core>

namespace spatialchain::internal {

// In-place Cholesky of the top-left n x n block of `a` (lower triangle holds L on return; the
// strict upper triangle is not read). False when the block is not numerically positive definite.
bool CholeskyInPlace(Eigen::Ref<Eigen::MatrixXd> a, int n);
// Solves (L Lᵀ) y = b in place on the first n entries of b, L from CholeskyInPlace.
void CholeskySolveInPlace(const Eigen::Ref<const Eigen::MatrixXd>& l, int n,
                          Eigen::Ref<Eigen::VectorXd> b);

enum class BoxQpStatus {
  kConverged,         // projected gradient below tolerance on the free set
  kAllClamped,        // every variable at a bound with the gradient pointing out
  kSmallImprovement,  // relative improvement below tolerance
  kNoDescent,         // Newton direction is not a descent direction (numerical limit)
  kLineSearchFailed,  // projected line search did not find a decrease
  kMaxIterations,
  kNotPositiveDefinite  // free block of H is not positive definite
};

struct BoxQpWorkspace {
  explicit BoxQpWorkspace(int n_max);
  int n_max;
  Eigen::MatrixXd chol;  // Cholesky factor of H_ff (top-left num_free block)
  Eigen::VectorXd grad, search, xc, rhs;
  Eigen::VectorXi free_index;  // first num_free entries: indices of the free variables
  Eigen::VectorXi clamped, old_clamped;
  int num_free = 0;
  int iterations = 0;
};

// min ½ xᵀHx + gᵀx  s.t. lo ≤ x ≤ hi, by the projected Newton method of Tassa, Mansard & Todorov
// (2014, "Control-limited differential dynamic programming"). `x` holds the initial guess on
// entry (clamped into the box first) and the solution on exit. On return the workspace lists the
// free variables and the Cholesky factor of their block of H, from which the backward pass
// builds the feedback gains (clamped directions get zero gain). n = x.size() ≤ ws->n_max.
BoxQpStatus SolveBoxQp(const Eigen::Ref<const Eigen::MatrixXd>& h,
                       const Eigen::Ref<const Eigen::VectorXd>& g,
                       const Eigen::Ref<const Eigen::VectorXd>& lo,
                       const Eigen::Ref<const Eigen::VectorXd>& hi, Eigen::Ref<Eigen::VectorXd> x,
                       BoxQpWorkspace* ws, int max_iterations = 100);

inline bool BoxQpSucceeded(BoxQpStatus s) { return s != BoxQpStatus::kNotPositiveDefinite; }

}  // namespace spatialchain::internal
