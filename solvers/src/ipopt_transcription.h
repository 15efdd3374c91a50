// NLP transcriptions of the stage-wise problem for the `ipopt` and `ipopt-ss` backends.
//
// Pure Eigen (no Ipopt types), so that every derivative can be tested against finite
// differences without the solver. Each transcription is the NLP
//
//   minimise f(z)  s.t.  g_lower ≤ g(z) ≤ g_upper,  z_lower ≤ z ≤ z_upper
//
// with a sparse constraint Jacobian and a sparse lower-triangle Hessian in triplet form whose
// structure is fixed at construction from the stage sizes.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/problem.h"

namespace spatialchain::internal {

// What a stage evaluation computes of its residual and scalar costs: values only, also the
// gradient (all the finite-difference Hessian reads), or also the Gauss-Newton blocks.
enum class CostLevel { kValues, kGradient, kGaussNewton };

// How the Lagrangian Hessian is provided to the NLP solver.
enum class HessianMode {
  kGaussNewton,    // σ ∇²J with Gauss-Newton residual curvature; constraint curvature ignored
  kLimitedMemory,  // none here: the solver builds a quasi-Newton approximation
  kFiniteDifference,  // ∇²(σ J + λᵀ g) by central differences of the analytic Lagrangian gradient
};
// "gauss-newton", "limited-memory", "finite-difference".
const char* ToString(HessianMode mode);

class NlpTranscription {
 public:
  virtual ~NlpTranscription() = default;

  int n() const { return static_cast<int>(z_lower_.size()); }
  int m() const { return static_cast<int>(g_lower_.size()); }
  const Eigen::VectorXd& z_lower() const { return z_lower_; }
  const Eigen::VectorXd& z_upper() const { return z_upper_; }
  const Eigen::VectorXd& g_lower() const { return g_lower_; }
  const Eigen::VectorXd& g_upper() const { return g_upper_; }
  HessianMode hessian_mode() const { return mode_; }

  // Triplet structure (0-based). Hessian entries are in the lower triangle (row ≥ col).
  const std::vector<int>& jacobian_rows() const { return jac_rows_; }
  const std::vector<int>& jacobian_cols() const { return jac_cols_; }
  const std::vector<int>& hessian_rows() const { return hess_rows_; }
  const std::vector<int>& hessian_cols() const { return hess_cols_; }

  // Evaluations at z (n values). Repeated calls at the same z reuse the cached evaluation.
  // They return false when the problem's models produce non-finite numbers.
  virtual bool Objective(const double* z, double* f) = 0;
  virtual bool Gradient(const double* z, double* grad) = 0;
  virtual bool Constraints(const double* z, double* g) = 0;
  virtual bool JacobianValues(const double* z, double* values) = 0;
  // Lower-triangle values of the Lagrangian Hessian for the mode given at construction
  // (not callable in kLimitedMemory): sigma scales the cost, lambda has m() entries.
  virtual bool HessianValues(const double* z, double sigma, const double* lambda,
                             double* values) = 0;

  // Stacked controls and knots represented by z.
  // Controls() also gathers the control entries of any n()-vector (e.g. bound multipliers);
  // ScatterControls() writes per-control values into the control entries of an n()-vector.
  virtual void Controls(const double* z, Eigen::VectorXd* us) const = 0;
  virtual void ScatterControls(const Eigen::VectorXd& us, double* z) const = 0;
  virtual void Knots(const double* z, std::vector<Eigen::VectorXd>* xs) = 0;

  // Inequality-row multipliers (nc_total, problem order) and propagation-row multipliers
  // (empty for single shooting) from the NLP's m() multipliers, and back.
  virtual void SplitMultipliers(const Eigen::VectorXd& lambda, Eigen::VectorXd* constraint,
                                Eigen::VectorXd* dynamics) const = 0;
  virtual bool JoinMultipliers(const Eigen::VectorXd& constraint, const Eigen::VectorXd& dynamics,
                               Eigen::VectorXd* lambda) const = 0;

 protected:
  explicit NlpTranscription(HessianMode mode) : mode_(mode) {}
  // Registers the lower-triangle entries of a dense square block starting at (first, first)
  // and returns, in entry order (row-major, j ≤ i), the index of each entry; entries shared
  // with earlier blocks are merged.
  std::vector<int> AddHessianBlock(int first, int size);

  HessianMode mode_;
  Eigen::VectorXd z_lower_, z_upper_, g_lower_, g_upper_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  std::map<std::pair<int, int>, int> hess_index_;
};

// Multiple shooting with tangent-space knot variables.
//
// Variables z = [u_0, δ_1, u_1, δ_2, …, u_{N-1}, δ_N], knots x_k = x̄_k ⊕ δ_k around a fixed
// reference x̄ (x_0 = problem.x0() is not a variable). Working in the tangent space keeps every
// iterate on the manifold (no quaternion normalisation constraint, no redundant coordinate)
// and gives each knot exactly ndx_k variables, so the KKT matrix has no null directions.
// Rows: per stage k, the defect d_k = f_k(x_k, u_k) ⊖ x_{k+1} (ndx_{k+1} rows, = 0), then the
// stage's inequality rows (≤ 0); the terminal inequality rows last.
class MultipleShootingNlp final : public NlpTranscription {
 public:
  // `reference` has N+1 valid knots (reference[0] is ignored: x_0 is the problem's).
  MultipleShootingNlp(const StagewiseProblem& problem, std::vector<Eigen::VectorXd> reference,
                      HessianMode mode, double fd_step);

  int control_offset(int k) const { return u_off_[k]; }
  int knot_offset(int k) const { return dx_off_[k]; }  // k ≥ 1
  int defect_row(int k) const { return d_row_[k]; }
  int constraint_row(int k) const { return c_row_[k]; }  // k ∈ [0, N]

  // z from controls and knots (δ_k = x_k ⊖ x̄_k).
  Eigen::VectorXd Pack(const Eigen::VectorXd& us, const std::vector<Eigen::VectorXd>& xs) const;

  bool Objective(const double* z, double* f) override;
  bool Gradient(const double* z, double* grad) override;
  bool Constraints(const double* z, double* g) override;
  bool JacobianValues(const double* z, double* values) override;
  bool HessianValues(const double* z, double sigma, const double* lambda, double* values) override;
  void Controls(const double* z, Eigen::VectorXd* us) const override;
  void ScatterControls(const Eigen::VectorXd& us, double* z) const override;
  void Knots(const double* z, std::vector<Eigen::VectorXd>* xs) override;
  void SplitMultipliers(const Eigen::VectorXd& lambda, Eigen::VectorXd* constraint,
                        Eigen::VectorXd* dynamics) const override;
  bool JoinMultipliers(const Eigen::VectorXd& constraint, const Eigen::VectorXd& dynamics,
                       Eigen::VectorXd* lambda) const override;

  // Buffers of one stage's local evaluation (knot k, its control, and knot k+1).
  struct StageEval {
    StageData sd;                     // residual/constraint/dynamics data, Lx … Cu
    Eigen::VectorXd x, x_next;        // knots k and k+1 (coordinates)
    Eigen::MatrixXd jint, jint_next;  // d(x̄ ⊕ δ)/dδ at knots k and k+1
    Eigen::MatrixXd jx_scratch, jx_scratch_next;
    Eigen::VectorXd defect;      // f(x_k, u_k) ⊖ x_{k+1}
    Eigen::MatrixXd jd0, jd1;    // Jacobians of Difference(x_{k+1}, f)
    Eigen::MatrixXd a, b, c;     // d defect / d(δ_k, u_k, δ_{k+1})
    Eigen::MatrixXd tmp;         // ndx_{k+1} x ndx_k
    Eigen::MatrixXd cd;          // d c_k / dδ_k
    Eigen::VectorXd gd;          // d J_k / dδ_k
    Eigen::MatrixXd hdd, hud;    // Gauss-Newton blocks in (δ_k, u_k)
    Eigen::MatrixXd lj;          // scratch Lxx · jint
    Eigen::VectorXd w, wn, wn2;  // scratch for Lagrangian gradients
    Eigen::VectorXd wx, wu;      // σ Lx + Cxᵀ λ_c, σ Lu + Cuᵀ λ_c
  };

 private:
  // Values (and derivatives, Gauss-Newton blocks, Jacobian blocks) of stage k at z; only δ_k,
  // u_k, δ_{k+1} are read.
  bool EvalStage(int k, const double* z, bool derivatives, StageEval* e) const;
  // Knot x_k, the stage's costs, constraints and propagation f(x_k, u_k) (with their first
  // derivatives and jint unless level is kValues): everything that does not read δ_{k+1}.
  // Without update_knot, e's x_k and jint are taken as z's. Checks values only (cost, c).
  bool EvalKnotAndModels(int k, const double* z, CostLevel level, bool update_knot,
                         StageEval* e) const;
  // Knot x_{k+1} and the defect f_next ⊖ x_{k+1} (with jint_next, jd0, jd1 on derivatives);
  // without update_next, e's x_{k+1} and jint_next are taken as z's. Checks the defect only.
  bool EvalDefect(int k, const double* z, const Eigen::VectorXd& f_next, bool derivatives,
                  bool update_next, StageEval* e) const;
  // The gradient of σ J_k + λ_dᵀ d_k + λ_cᵀ c_k with respect to stage k's local variables is
  // [jintᵀ (wx + Fxᵀ wn); wu + Fuᵀ wn; jint_nextᵀ jd0ᵀ λ_d], wn = jd1ᵀ λ_d, where
  // wx = σ Lx + Cxᵀ λ_c and wu = σ Lu + Cuᵀ λ_c do not involve the defect.
  void CostConstraintGradient(int k, const StageData& sd, double sigma, const double* lambda,
                              Eigen::VectorXd* wx, Eigen::VectorXd* wu) const;
  // The whole gradient into out from wx, wu, the propagation Jacobians and jint in `base` and
  // the defect's Jacobians in `e` (whose scratch vectors it uses; e may be &base).
  void AddDefectGradient(int k, const StageEval& base, const Eigen::VectorXd& wx,
                         const Eigen::VectorXd& wu, StageEval* e, const double* lambda,
                         Eigen::VectorXd* out) const;
  // Which of stage k's variables a finite-difference point perturbs.
  enum class Perturbed { kKnot, kControl, kNextKnot };  // δ_k, u_k, δ_{k+1}
  // That gradient at z (main_'s point perturbed in one variable) from a lean evaluation into
  // fd_[k] that recomputes only what depends on the perturbed variable; false if not finite.
  bool PerturbedLagrangianGradient(int k, const double* z, Perturbed which, double sigma,
                                   const double* lambda, Eigen::VectorXd* out);
  // fd_[k]'s knots and their Jacobians back to main_[k]'s (the unperturbed point).
  void ResetPerturbation(int k);
  void GaussNewtonBlocks(double sigma, double* values);
  bool Update(const double* z, bool derivatives);
  int LocalFirst(int k) const;  // first variable of stage k's Hessian block
  int LocalSize(int k) const;

  const StagewiseProblem& problem_;
  std::vector<Eigen::VectorXd> ref_;
  double fd_step_;
  int num_stages_;
  std::vector<int> u_off_, dx_off_, d_row_, c_row_;

  struct JacBlock {
    int row, col, stage;
    char which;  // 'a', 'b', 'c' (defect) or 'x', 'u' (inequality rows)
  };
  std::vector<JacBlock> jac_blocks_;
  std::vector<std::vector<int>> hess_block_index_;  // per stage, see AddHessianBlock

  std::vector<StageEval> main_, fd_;
  Eigen::VectorXd z_cache_, z_fd_;
  bool have_values_ = false, have_derivatives_ = false, cache_ok_ = false, last_ok_ = false;
  std::vector<Eigen::VectorXd> g_plus_, g_minus_;
  std::vector<Eigen::MatrixXd> h_local_;
};

// Single shooting: variables are the stacked controls, knots are rolled out; cost, gradient,
// Gauss-Newton Hessian and constraint Jacobian are the problem's condensed derivatives.
// Rows are the problem's inequality rows in problem order; row block k only depends on
// u_0 … u_k (causality), which is the sparsity structure of the Jacobian.
class SingleShootingNlp final : public NlpTranscription {
 public:
  SingleShootingNlp(const StagewiseProblem& problem, HessianMode mode, double fd_step);

  bool Objective(const double* z, double* f) override;
  bool Gradient(const double* z, double* grad) override;
  bool Constraints(const double* z, double* g) override;
  bool JacobianValues(const double* z, double* values) override;
  bool HessianValues(const double* z, double sigma, const double* lambda, double* values) override;
  void Controls(const double* z, Eigen::VectorXd* us) const override;
  void ScatterControls(const Eigen::VectorXd& us, double* z) const override;
  void Knots(const double* z, std::vector<Eigen::VectorXd>* xs) override;
  void SplitMultipliers(const Eigen::VectorXd& lambda, Eigen::VectorXd* constraint,
                        Eigen::VectorXd* dynamics) const override;
  bool JoinMultipliers(const Eigen::VectorXd& constraint, const Eigen::VectorXd& dynamics,
                       Eigen::VectorXd* lambda) const override;

 private:
  bool Update(const double* z, bool derivatives);
  bool LagrangianGradient(const Eigen::VectorXd& u, double sigma, const Eigen::VectorXd& lambda,
                          Eigen::VectorXd* out);

  const StagewiseProblem& problem_;
  double fd_step_;
  std::vector<int> row_cols_;  // number of leading columns row i depends on
  ProblemData data_, fd_data_;
  Eigen::VectorXd u_cache_, u_fd_, g_plus_, g_minus_, lambda_;
  Eigen::MatrixXd h_;
  bool have_values_ = false, have_derivatives_ = false, cache_ok_ = false, last_ok_ = false;
};

}  // namespace spatialchain::internal
