// alddp: augmented-Lagrangian DDP (iLQR inner loop, ALTRO-style outer loop, Newton polish).
//
// Inner loop: iLQR in the tangent space of every knot. Gauss-Newton stage Hessians from the
// problem plus the AL terms, Levenberg-Marquardt regularisation μ on Quu, control bounds by the
// box-QP of Tassa et al. (2014) in the backward pass (clamped directions get zero feedback), a
// closed-loop forward pass on the manifold x̂_{k+1} = f(x̂_k, clamp(u_k + α k_k + K_k (x̂_k ⊖ x_k)))
// and a backtracking line search on the AL merit with an Armijo test on the expected decrease.
// Outer loop: per-row multipliers λ ≥ 0 and penalties ρ, ψ(c) = (max(0, λ + ρc)² − λ²) / (2ρ),
// λ ← max(0, λ + ρc), ρ ← φρ for rows whose KKT measure did not fall enough; done when
// max_i |max(c_i, −λ_i/ρ_i)| ≤ constraint_tolerance and the inner loop is stationary.
// Polish (ALTRO's projected-Newton phase, alddp_polish.h): once the AL loop has found the active
// set, Gauss-Newton SQP steps on it with a quasi-Newton curvature correction finish the solve;
// if they do not meet the tolerances, the AL loop continues from where it was.
//
// Everything the iterations touch lives in one Workspace, kept by the solver object for repeated
// solves of problems of the same structure; the loops do not allocate (tests/solvers/test_alddp.cc
// counts).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "alddp_backward.h"
#include "alddp_box_qp.h"
#include "alddp_polish.h"
#include "alddp_test_hooks.h"
#include "backends.h"
#include "eval_profile.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain::internal {

AlddpTestHooks alddp_test_hooks;

namespace {

constexpr char kId[] = "alddp";

// ------------------------------------------------------------------------------ options
// Options "alddp.<name>" (see KnownOptions()).
struct Params {
  double mu_init = 1e-6;          // initial regularisation of Quu
  double mu_min = 1e-9;           // floor after successful steps
  double mu_max = 1e9;            // above this the iteration is a numerical failure
  double mu_increase = 10.0;      // factor after a failed factorisation or line search
  double mu_decrease = 10.0;      // divisor after an accepted step
  double penalty_init = 100.0;    // initial ρ of every constraint row
  double penalty_scaling = 10.0;  // φ
  double penalty_max = 1e8;       // rows at this penalty that stay violated: infeasible
  int max_outer = 30;             // AL outer iterations
  double line_search_min_step = 1e-4;
  double line_search_factor = 0.5;
  double armijo = 1e-4;              // accepted if Δmerit ≤ armijo · expected decrease
  double violation_decrease = 0.25;  // ρ_i grows unless row i's KKT measure fell below this ratio
  double inner_tolerance = 1e-3;     // stationarity of intermediate inner solves
  bool polish = true;                // Newton polish once the active set is found
  double polish_threshold = 1e-1;    // ... when the KKT measure is below this
  int polish_iterations = 10;        // Newton steps per polish attempt
};

const char* const kOptionNames[] = {"mu_init",
                                    "mu_min",
                                    "mu_max",
                                    "mu_increase",
                                    "mu_decrease",
                                    "penalty_init",
                                    "penalty_scaling",
                                    "penalty_max",
                                    "max_outer",
                                    "line_search_min_step",
                                    "line_search_factor",
                                    "armijo",
                                    "violation_decrease",
                                    "inner_tolerance",
                                    "polish",
                                    "polish_threshold",
                                    "polish_iterations"};

std::string KnownOptions() {
  std::string s;
  for (const char* n : kOptionNames) s += (s.empty() ? "" : ", ") + std::string(kId) + "." + n;
  return s;
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// C strings: the checks run at every solve, and a std::string argument would be built each time.
void Require(bool ok, const char* name, const char* expected, double got) {
  if (!ok) {
    throw std::invalid_argument(std::string("option alddp.") + name + ": expected " + expected +
                                ", got " + Num(got));
  }
}

// The keys of SolveResult::details, made once: a key longer than the short-string buffer would
// allocate at every solve (and a static in the Finish template once per instantiation).
struct DetailKeys {
  const std::string outer = "outer_iterations", inner = "inner_iterations",
                    polish = "polish_iterations", penalty = "penalty_max", mu = "regularization",
                    merit = "merit", step = "last_step", best = "best_feasible_iterate",
                    created = "workspaces_created", refreshed = "workspaces_refreshed",
                    hits = "workspace_hits";
};
const DetailKeys& Keys() {
  static const DetailKeys keys;
  return keys;
}

Params ParseParams(const SolverOptions& o) {
  const std::string prefix = std::string(kId) + ".";
  for (const auto& [key, value] : o.backend) {
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = key.substr(prefix.size());
    bool known = false;
    for (const char* n : kOptionNames) known |= name == n;
    if (!known) {
      throw std::invalid_argument("unknown option '" + key + "' (known: " + KnownOptions() + ")");
    }
  }
  Params p;
  auto get = [&](const char* name, double fallback) {  // no key built without options
    return o.backend.empty() ? fallback : o.BackendOption(kId, name, fallback);
  };
  p.mu_init = get("mu_init", p.mu_init);
  p.mu_min = get("mu_min", p.mu_min);
  p.mu_max = get("mu_max", p.mu_max);
  p.mu_increase = get("mu_increase", p.mu_increase);
  p.mu_decrease = get("mu_decrease", p.mu_decrease);
  p.penalty_init = get("penalty_init", p.penalty_init);
  p.penalty_scaling = get("penalty_scaling", p.penalty_scaling);
  p.penalty_max = get("penalty_max", p.penalty_max);
  const double max_outer = get("max_outer", p.max_outer);
  p.line_search_min_step = get("line_search_min_step", p.line_search_min_step);
  p.line_search_factor = get("line_search_factor", p.line_search_factor);
  p.armijo = get("armijo", p.armijo);
  p.violation_decrease = get("violation_decrease", p.violation_decrease);
  p.inner_tolerance = get("inner_tolerance", p.inner_tolerance);

  Require(p.mu_min >= 0.0 && std::isfinite(p.mu_min), "mu_min", "a finite value >= 0", p.mu_min);
  Require(p.mu_max > p.mu_min && std::isfinite(p.mu_max), "mu_max", "a finite value > mu_min",
          p.mu_max);
  Require(p.mu_init >= p.mu_min && p.mu_init <= p.mu_max, "mu_init", "a value in [mu_min, mu_max]",
          p.mu_init);
  Require(p.mu_increase > 1.0 && std::isfinite(p.mu_increase), "mu_increase", "a value > 1",
          p.mu_increase);
  Require(p.mu_decrease > 1.0 && std::isfinite(p.mu_decrease), "mu_decrease", "a value > 1",
          p.mu_decrease);
  Require(p.penalty_init > 0.0 && std::isfinite(p.penalty_init), "penalty_init", "a value > 0",
          p.penalty_init);
  Require(p.penalty_scaling > 1.0 && std::isfinite(p.penalty_scaling), "penalty_scaling",
          "a value > 1", p.penalty_scaling);
  Require(p.penalty_max >= p.penalty_init && std::isfinite(p.penalty_max), "penalty_max",
          "a finite value >= penalty_init", p.penalty_max);
  Require(max_outer >= 1.0 && max_outer <= 1e6 && max_outer == std::floor(max_outer), "max_outer",
          "an integer >= 1", max_outer);
  p.max_outer = static_cast<int>(max_outer);
  Require(p.line_search_min_step > 0.0 && p.line_search_min_step <= 1.0, "line_search_min_step",
          "a value in (0, 1]", p.line_search_min_step);
  Require(p.line_search_factor > 0.0 && p.line_search_factor < 1.0, "line_search_factor",
          "a value in (0, 1)", p.line_search_factor);
  Require(p.armijo > 0.0 && p.armijo < 1.0, "armijo", "a value in (0, 1)", p.armijo);
  Require(p.violation_decrease > 0.0 && p.violation_decrease < 1.0, "violation_decrease",
          "a value in (0, 1)", p.violation_decrease);
  Require(p.inner_tolerance > 0.0 && std::isfinite(p.inner_tolerance), "inner_tolerance",
          "a value > 0", p.inner_tolerance);
  const double polish = get("polish", 1.0);
  Require(polish == 0.0 || polish == 1.0, "polish", "0 or 1", polish);
  p.polish = polish == 1.0;
  p.polish_threshold = get("polish_threshold", p.polish_threshold);
  Require(p.polish_threshold > 0.0, "polish_threshold", "a value > 0", p.polish_threshold);
  const double polish_iterations = get("polish_iterations", p.polish_iterations);
  Require(polish_iterations >= 1.0 && polish_iterations <= 1000.0 &&
              polish_iterations == std::floor(polish_iterations),
          "polish_iterations", "an integer in [1, 1000]", polish_iterations);
  p.polish_iterations = static_cast<int>(polish_iterations);
  return p;
}

// ------------------------------------------------------------------------------ workspace
struct StageWork : BackwardStageData {
  int ndx = 0, nu = 0;
  Eigen::VectorXd lo, hi;    // control bounds
  Eigen::VectorXd adjoint;   // exact adjoint of the merit (for the gradient)
  Eigen::VectorXd grad;      // d merit / d u_k
  Eigen::VectorXd dx;        // forward-pass deviation x̂ ⊖ x
  Eigen::VectorXd aLx, aLu;  // cost derivatives plus the AL terms
  Eigen::MatrixXd aLxx, aLuu, aLux;
};

struct Workspace {
  explicit Workspace(const StagewiseProblem& p)
      : a(CreateProblemData(p)),
        b(CreateProblemData(p)),
        c(CreateProblemData(p)),
        qp(std::max(1, MaxNu(p))),
        polish(p) {
    const int n = p.num_stages();
    stages.resize(n + 1);
    for (int k = 0; k <= n; ++k) {
      StageWork& s = stages[k];
      s.ndx = p.state_space(k).ndx();
      s.nu = k < n ? p.nu(k) : 0;
      const int ndx_next = k < n ? p.state_space(k + 1).ndx() : 0;
      s.lo = k < n ? p.stage(k).u_lower : Eigen::VectorXd();
      s.hi = k < n ? p.stage(k).u_upper : Eigen::VectorXd();
      s.kff = Eigen::VectorXd::Zero(s.nu);
      s.K = Eigen::MatrixXd::Zero(s.nu, s.ndx);
      s.Vx = Eigen::VectorXd::Zero(s.ndx);
      s.Vxx = Eigen::MatrixXd::Zero(s.ndx, s.ndx);
      s.adjoint = Eigen::VectorXd::Zero(s.ndx);
      s.grad = Eigen::VectorXd::Zero(s.nu);
      s.Qx = Eigen::VectorXd::Zero(s.ndx);
      s.Qu = Eigen::VectorXd::Zero(s.nu);
      s.Qxx = Eigen::MatrixXd::Zero(s.ndx, s.ndx);
      s.Quu = Eigen::MatrixXd::Zero(s.nu, s.nu);
      s.Qux = Eigen::MatrixXd::Zero(s.nu, s.ndx);
      s.Quu_reg = Eigen::MatrixXd::Zero(s.nu, s.nu);
      s.VxxFx = Eigen::MatrixXd::Zero(ndx_next, s.ndx);
      s.VxxFu = Eigen::MatrixXd::Zero(ndx_next, s.nu);
      s.QuuK = Eigen::MatrixXd::Zero(s.nu, s.ndx);
      s.tmp_u = Eigen::VectorXd::Zero(s.nu);
      s.dlo = Eigen::VectorXd::Zero(s.nu);
      s.dhi = Eigen::VectorXd::Zero(s.nu);
      s.dx = Eigen::VectorXd::Zero(s.ndx);
      s.aLx = Eigen::VectorXd::Zero(s.ndx);
      s.aLu = Eigen::VectorXd::Zero(s.nu);
      s.aLxx = Eigen::MatrixXd::Zero(s.ndx, s.ndx);
      s.aLuu = Eigen::MatrixXd::Zero(s.nu, s.nu);
      s.aLux = Eigen::MatrixXd::Zero(s.nu, s.ndx);
    }
    const int nc = p.nc_total();
    lambda = Eigen::VectorXd::Zero(nc);
    rho = Eigen::VectorXd::Zero(nc);
    prev_violation = Eigen::VectorXd::Zero(nc);
    best_us = Eigen::VectorXd::Zero(p.nu_total());
    us0 = lo_all = hi_all = Eigen::VectorXd::Zero(p.nu_total());
    col = Eigen::VectorXd::Zero(qp.n_max);
    nom = &a;
    trial = &b;
    spare = &c;
  }
  // Per-solve state back to a fresh start (bounds may change while the models stay).
  void Reset(const StagewiseProblem& p) {
    for (int k = 0; k < p.num_stages(); ++k) {
      stages[k].lo = p.stage(k).u_lower;
      stages[k].hi = p.stage(k).u_upper;
      stages[k].kff.setZero();
    }
    lambda.setZero();
    rho.setZero();
    merit = dv1 = dv2 = 0.0;
  }
  static int MaxNu(const StagewiseProblem& p) {
    int m = 0;
    for (int k = 0; k < p.num_stages(); ++k) m = std::max(m, p.nu(k));
    return m;
  }

  ProblemData a, b, c;
  ProblemData* nom;
  ProblemData* trial;
  ProblemData* spare;
  std::vector<StageWork> stages;
  BoxQpWorkspace qp;
  PolishWorkspace polish;
  Eigen::VectorXd col;  // one column of a gain solve
  Eigen::VectorXd lambda, rho, prev_violation;
  // The feasible iterate of least cost seen so far: what an iteration or time limit returns
  // when the last iterate is worse (an AL iterate may be infeasible until convergence).
  Eigen::VectorXd best_us;
  Eigen::VectorXd us0, lo_all, hi_all;  // the first iterate, the stacked bounds (DoSolve)
  double best_cost = 0.0;
  bool have_best = false;
  double merit = 0.0;
  double dv1 = 0.0, dv2 = 0.0;  // expected change α dv1 + α² dv2
};

// ------------------------------------------------------------------------------ algorithm
enum class Inner { kConverged, kIterationLimit, kTimeLimit, kFailure };

class Alddp {
 public:
  Alddp(const StagewiseProblem& p, const SolverOptions& o, const Params& params, Workspace* w)
      : p_(p), o_(o), par_(params), w_(*w), n_(p.num_stages()) {}

  double AlTerm(const Eigen::VectorXd& c) const {
    double s = 0.0;
    for (int i = 0; i < c.size(); ++i) {
      // max(0, NaN) would hide a NaN constraint from the line search.
      if (!std::isfinite(c[i])) return std::numeric_limits<double>::quiet_NaN();
      const double l = w_.lambda[i], r = w_.rho[i];
      const double t = std::max(0.0, l + r * c[i]);
      s += (t * t - l * l) / (2.0 * r);
    }
    return s;
  }

  double Merit(const ProblemData& d) const { return d.cost + AlTerm(d.constraints); }

  // The AL terms of the rows the trial activated (λ + ρc > 0 there, not at the nominal): a kink
  // the model knows nothing of, and no curvature that a regularisation could stand in for.
  double NewlyActiveAlTerm() const {
    double s = 0.0;
    const Eigen::VectorXd& cn = w_.nom->constraints;
    const Eigen::VectorXd& ct = w_.trial->constraints;
    for (int i = 0; i < ct.size(); ++i) {
      const double l = w_.lambda[i], r = w_.rho[i];
      const double t = l + r * ct[i];
      if (t > 0.0 && l + r * cn[i] <= 0.0) s += t * t / (2.0 * r);
    }
    return s;
  }

  // One problem evaluation: rollout of `us` and the costs and constraints along it.
  void RolloutAndValues(const ConstVectorRef& us, ProblemData* d) const {
    EvalScope scope(true, false);
    Rollout(p_, us, d);
    CalcCostsAndConstraints(p_, d->us, d);
  }

  // Stage derivatives at the nominal plus the AL terms (Gauss-Newton in c).
  // Stage derivatives at the nominal (left untouched in the ProblemData, so that the polish can
  // reuse them) and their AL-augmented copies in the stage work (Gauss-Newton in c).
  bool Derivatives() {
    ProblemData& d = *w_.nom;
    {
      EvalScope scope(false, true);
      CalcStageDerivatives(p_, d.us, &d);
    }
    nominal_derivatives_ = true;
    for (int k = 0; k <= n_; ++k) {
      const StageData& sd = d.stages[k];
      StageWork& s = w_.stages[k];
      s.aLx = sd.Lx;
      s.aLxx = sd.Lxx;
      if (k < n_) {
        s.aLu = sd.Lu;
        s.aLuu = sd.Luu;
        s.aLux = sd.Lux;
      }
      const int off = p_.constraint_offset(k);
      for (int i = 0; i < p_.nc(k); ++i) {
        const double r = w_.rho[off + i];
        const double t = w_.lambda[off + i] + r * sd.c[i];
        if (t <= 0.0) continue;
        s.aLx.noalias() += t * sd.Cx.row(i).transpose();
        s.aLxx.noalias() += r * sd.Cx.row(i).transpose() * sd.Cx.row(i);
        if (k < n_ && sd.Cu.cols() > 0) {
          s.aLu.noalias() += t * sd.Cu.row(i).transpose();
          s.aLuu.noalias() += r * sd.Cu.row(i).transpose() * sd.Cu.row(i);
          s.aLux.noalias() += r * sd.Cu.row(i).transpose() * sd.Cx.row(i);
        }
      }
    }
    // Exact gradient of the merit by the adjoint recursion.
    StageWork& t = w_.stages[n_];
    t.adjoint = t.aLx;
    for (int k = n_ - 1; k >= 0; --k) {
      StageWork& s = w_.stages[k];
      const DynamicsData& dd = *d.stages[k].dynamics;
      const Eigen::VectorXd& pn = w_.stages[k + 1].adjoint;
      s.grad = s.aLu;
      s.grad.noalias() += dd.Fu.transpose() * pn;
      s.adjoint = s.aLx;
      s.adjoint.noalias() += dd.Fx.transpose() * pn;
      if (!s.grad.allFinite()) return false;
    }
    return w_.stages[0].adjoint.allFinite();
  }

  // ‖u − clamp(u − g)‖∞ at the nominal.
  double ProjectedGradient() const {
    double m = 0.0;
    const Eigen::VectorXd& us = w_.nom->us;
    for (int k = 0; k < n_; ++k) {
      const StageWork& s = w_.stages[k];
      const int off = p_.control_offset(k);
      for (int i = 0; i < s.nu; ++i) {
        const double u = us[off + i];
        const double step = u - std::clamp(u - s.grad[i], s.lo[i], s.hi[i]);
        m = std::max(m, std::abs(step));
      }
    }
    return m;
  }

  // Backward pass with regularisation mu.
  BackwardStatus BackwardPass(double mu) {
    const ProblemData& d = *w_.nom;
    StageWork& t = w_.stages[n_];
    t.Vx = t.aLx;
    t.Vxx = t.aLxx;
    w_.dv1 = w_.dv2 = 0.0;
    for (int k = n_ - 1; k >= 0; --k) {
      StageWork& s = w_.stages[k];
      const StageWork& nx = w_.stages[k + 1];
      const StageData& sd = d.stages[k];
      const int off = p_.control_offset(k);
      for (int i = 0; i < s.nu; ++i) {
        s.dlo[i] = s.lo[i] - d.us[off + i];
        s.dhi[i] = s.hi[i] - d.us[off + i];
      }
      const BackwardStageInput in{&s.aLx,           &s.aLu,           &s.aLxx, &s.aLuu, &s.aLux,
                                  &sd.dynamics->Fx, &sd.dynamics->Fu, &nx.Vx,  &nx.Vxx, mu};
      const BackwardStatus st = BackwardStageDispatch(in, &s, &w_.qp, &w_.col, &w_.dv1, &w_.dv2);
      if (st != BackwardStatus::kOk) return st;
    }
    return w_.stages[0].Vxx.allFinite() ? BackwardStatus::kOk : BackwardStatus::kNonFinite;
  }

  // Closed-loop rollout with step α into the trial data; returns its merit (NaN on failure).
  // The whole pass counts as one problem evaluation (the dynamics are evaluated inside it).
  double ForwardPass(double alpha) {
    EvalScope scope(true, false);
    const ProblemData& nom = *w_.nom;
    ProblemData& tr = *w_.trial;
    tr.xs[0] = nom.xs[0];
    for (int k = 0; k < n_; ++k) {
      StageWork& s = w_.stages[k];
      const int off = p_.control_offset(k);
      if (s.nu > 0) {
        p_.state_space(k).Difference(nom.xs[k], tr.xs[k], s.dx);
        auto u = tr.us.segment(off, s.nu);
        u = nom.us.segment(off, s.nu);
        u.noalias() += alpha * s.kff;
        u.noalias() += s.K * s.dx;
        for (int i = 0; i < s.nu; ++i) u[i] = std::clamp(u[i], s.lo[i], s.hi[i]);
      }
      DynamicsData* dd = tr.stages[k].dynamics.get();
      p_.stage(k).dynamics->Calc(dd, tr.xs[k], tr.us.segment(off, s.nu));
      if (!dd->xnext.allFinite()) return std::numeric_limits<double>::quiet_NaN();
      tr.xs[k + 1] = dd->xnext;
    }
    CalcCostsAndConstraints(p_, tr.us, &tr);
    return Merit(tr);
  }

  // Inner iLQR loop at fixed multipliers and penalties.
  Inner InnerLoop(double tolerance, const char** why) {
    bool have_derivatives = false;
    for (;;) {
      if (!have_derivatives) {
        if (!Derivatives()) {
          *why = "non-finite derivatives at the current iterate";
          return Inner::kFailure;
        }
        have_derivatives = true;
        stationarity_ = ProjectedGradient();
      }
      if (stationarity_ <= tolerance) return Inner::kConverged;
      if (iterations_ >= o_.max_iterations) return Inner::kIterationLimit;
      if (TimeUp()) return Inner::kTimeLimit;
      ++iterations_;
      bool accepted = false;
      while (!accepted) {
        const BackwardStatus bp = BackwardPass(mu_);
        if (bp == BackwardStatus::kNonFinite) {
          *why = "non-finite values in the backward pass";
          return Inner::kFailure;
        }
        if (bp == BackwardStatus::kNotPositiveDefinite) {
          if (!IncreaseMu()) {
            *why = "Quu not positive definite up to the regularisation limit mu_max";
            return Inner::kFailure;
          }
          continue;
        }
        const double expected = w_.dv1 + w_.dv2;
        const double scale = std::abs(w_.merit) + 1e-12;
        if (-expected <= 1e-15 * scale) {
          // No predicted progress within round-off: the iterate is as stationary as the
          // problem's arithmetic allows.
          return Inner::kConverged;
        }
        // Along the full step: the merit's curvature m(1) − m(0) − dv1 and ‖ΔU‖².
        double full_curvature = 0.0, full_step2 = 0.0;
        for (double alpha = 1.0; alpha >= par_.line_search_min_step;
             alpha *= par_.line_search_factor) {
          double merit = ForwardPass(alpha);
          if (!std::isfinite(merit)) continue;
          const double predicted = alpha * w_.dv1 + alpha * alpha * w_.dv2;
          if (alpha == 1.0) {
            full_curvature = merit - NewlyActiveAlTerm() - w_.merit - w_.dv1;
            full_step2 = (w_.trial->us - w_.nom->us).squaredNorm();
          }
          if (merit - w_.merit <= par_.armijo * predicted) {
            // A full step that achieved much less than the model predicted overshoots (GN
            // misses curvature, e.g. of curved constraints); try the minimiser of the parabola
            // through m(0), m'(0) = dv1 and m(1) and keep the better of the two.
            const double curv = merit - w_.merit - alpha * w_.dv1;
            if (alpha == 1.0 && merit - w_.merit > 0.5 * predicted && curv > 0.0) {
              const double a_star = std::clamp(-w_.dv1 / (2.0 * curv), 0.1, 0.9);
              std::swap(w_.trial, w_.spare);
              const double m_star = ForwardPass(a_star);
              if (std::isfinite(m_star) && m_star < merit) {
                merit = m_star;
                alpha = a_star;
              } else {
                std::swap(w_.trial, w_.spare);
              }
            }
            const double change = w_.merit - merit;
            std::swap(w_.nom, w_.trial);
            nominal_derivatives_ = false;
            if (alddp_test_hooks.iterate) alddp_test_hooks.iterate(w_.nom->us);
            RememberIfBest();
            w_.merit = merit;
            last_alpha_ = alpha;
            accepted = true;
            UpdateMuAfterStep(alpha, full_curvature - w_.dv2, full_step2);
            if (o_.verbosity >= 2) {
              std::fprintf(stderr, "alddp %3d  merit %.10e  pg %.3e  alpha %.3g  mu %.1e\n",
                           iterations_, merit, stationarity_, alpha, mu_);
            }
            if (change <= o_.cost_change_tolerance * scale) {
              // The step changed the merit by less than the tolerance: stationary.
              have_derivatives = Derivatives();
              if (!have_derivatives) {
                *why = "non-finite derivatives at the current iterate";
                return Inner::kFailure;
              }
              stationarity_ = ProjectedGradient();
              return Inner::kConverged;
            }
            break;
          }
        }
        if (!accepted && !IncreaseMu()) {
          *why = "line search failed with the regularisation at mu_max";
          return Inner::kFailure;
        }
      }
      have_derivatives = false;
    }
  }

  // ‖u − clamp(u − r)‖∞ for a gradient r over the stacked controls.
  double ProjectedNorm(const Eigen::VectorXd& us, const Eigen::VectorXd& r) const {
    double m = 0.0;
    for (int k = 0; k < n_; ++k) {
      const StageWork& s = w_.stages[k];
      const int off = p_.control_offset(k);
      for (int i = 0; i < s.nu; ++i) {
        const double u = us[off + i];
        m = std::max(m, std::abs(u - std::clamp(u - r[off + i], s.lo[i], s.hi[i])));
      }
    }
    return m;
  }

  // ℓ1 merit of the polish: cost + σ (Σ_working |c_i| + Σ_others max(0, c_i)).
  double PolishMerit(const ProblemData& d, double sigma) const {
    double v = 0.0;
    const PolishWorkspace& pw = w_.polish;
    for (int i = 0; i < d.constraints.size(); ++i) {
      const double c = d.constraints[i];
      v += pw.active_row[i] ? std::abs(c) : std::max(0.0, c);
    }
    return d.cost + sigma * v;
  }

  // Active-set Gauss-Newton SQP steps from the AL iterate (see alddp_polish.h). True when every
  // tolerance is met; w_.nom then holds the polished iterate and polish_lambda_ its multipliers.
  // On false the AL iterate is restored.
  bool Polish() {
    PolishWorkspace& pw = w_.polish;
    const int nc = p_.nc_total(), nt = p_.nu_total();
    pw.backup_us = w_.nom->us;
    // Working set the AL loop identified: rows with a positive multiplier estimate, controls at
    // a bound that the merit gradient pushes against.
    for (int i = 0; i < nc; ++i) {
      pw.active_row[i] = w_.lambda[i] + w_.rho[i] * w_.nom->constraints[i] > 0.0;
    }
    for (int k = 0; k < n_; ++k) {
      const StageWork& s = w_.stages[k];
      const int off = p_.control_offset(k);
      for (int i = 0; i < s.nu; ++i) {
        const double u = w_.nom->us[off + i];
        pw.fixed[off + i] = (u <= s.lo[i] && s.grad[i] > 0.0) || (u >= s.hi[i] && s.grad[i] < 0.0);
      }
    }
    pw.ResetCurvature();
    for (int it = 0; it < par_.polish_iterations; ++it) {
      if (iterations_ >= o_.max_iterations || TimeUp()) break;
      ++iterations_;
      ++polish_iterations_;
      ProblemData& d = *w_.nom;
      // The inner loop leaves the plain stage derivatives of its last iterate in place.
      if (!nominal_derivatives_) {
        EvalScope scope(false, true);
        CalcStageDerivatives(p_, d.us, &d);
      }
      nominal_derivatives_ = false;
      pw.Condense(p_, d);
      if (it > 0) pw.UpdateCurvature();
      // Working-set corrections: release the row or bound whose multiplier has the wrong sign.
      bool solved_qp = false;
      for (int ws_iter = 0; ws_iter <= nc + nt; ++ws_iter) {
        if (!pw.SolveStep(d.constraints, std::max(mu_, 1e-12))) {
          // The quasi-Newton part can make the reduced Hessian indefinite: drop it once.
          pw.ResetCurvature();
          if (!pw.SolveStep(d.constraints, std::max(mu_, 1e-12))) break;
        }
        pw.LagrangianGradient();
        double worst = 0.0;
        int worst_row = -1, worst_control = -1;
        for (int i = 0; i < nc; ++i) {
          if (pw.active_row[i] && -pw.row_multiplier[i] > worst) {
            worst = -pw.row_multiplier[i];
            worst_row = i;
          }
        }
        // For a held control, (g + Hδ + Jᵀλ)_j at the QP solution is its bound multiplier.
        for (int k = 0; k < n_; ++k) {
          const StageWork& s = w_.stages[k];
          const int off = p_.control_offset(k);
          for (int i = 0; i < s.nu; ++i) {
            const int j = off + i;
            if (!pw.fixed[j]) continue;
            const double r = pw.lagrangian_gradient[j] + pw.HessianRow(j);
            const bool at_lower = d.us[j] <= s.lo[i];
            const double wrong = at_lower ? -r : r;  // lower: r ≥ 0 expected; upper: r ≤ 0
            if (wrong > worst) {
              worst = wrong;
              worst_row = -1;
              worst_control = j;
            }
          }
        }
        if (worst <= 1e-12) {
          solved_qp = true;
          break;
        }
        if (worst_row >= 0) {
          pw.active_row[worst_row] = 0;
        } else {
          pw.fixed[worst_control] = 0;
        }
      }
      if (!solved_qp) {
        if (o_.verbosity >= 2) {
          std::fprintf(
              stderr,
              "alddp polish %d: no step on the working set (%d rows, %d of %d controls free)\n", it,
              pw.active_row.sum(), nt - pw.fixed.sum(), nt);
        }
        break;
      }
      // Converged at the current point?
      const double violation = MaxConstraintViolation(d);
      double stat = ProjectedNorm(d.us, pw.lagrangian_gradient);
      if (o_.verbosity >= 2) {
        std::fprintf(
            stderr,
            "alddp polish %d: cost %.10e  violation %.3e  stationarity %.3e  |delta| %.3e\n", it,
            d.cost, violation, stat, pw.delta.lpNorm<Eigen::Infinity>());
      }
      if (violation <= o_.constraint_tolerance && stat <= o_.stationarity_tolerance) {
        stationarity_ = stat;
        polished_ = true;
        return true;
      }
      // Step with a backtracking line search on the ℓ1 merit.
      const double sigma = 2.0 * pw.row_multiplier.cwiseAbs().maxCoeff() + 1.0;
      const double phi0 = PolishMerit(d, sigma);
      bool accepted = false;
      for (double alpha = 1.0; alpha >= 0.1; alpha *= 0.5) {
        ProblemData& tr = *w_.trial;
        for (int k = 0; k < n_; ++k) {
          const StageWork& s = w_.stages[k];
          const int off = p_.control_offset(k);
          for (int i = 0; i < s.nu; ++i) {
            tr.us[off + i] =
                std::clamp(d.us[off + i] + alpha * pw.delta[off + i], s.lo[i], s.hi[i]);
          }
        }
        RolloutAndValues(tr.us, &tr);
        const double phi = PolishMerit(tr, sigma);
        if (std::isfinite(phi) && phi <= phi0 + 1e-12 * std::abs(phi0)) {
          accepted = true;
          break;
        }
      }
      if (!accepted) break;
      pw.delta = w_.trial->us - d.us;  // the step actually taken (clamped, scaled)
      pw.RememberPoint(pw.delta);
      std::swap(w_.nom, w_.trial);
      nominal_derivatives_ = false;
      if (alddp_test_hooks.iterate) alddp_test_hooks.iterate(w_.nom->us);
      RememberIfBest();
      // Rows the step pushed past their bound join the working set.
      for (int i = 0; i < nc; ++i) {
        if (!pw.active_row[i] && w_.nom->constraints[i] > o_.constraint_tolerance) {
          pw.active_row[i] = 1;
        }
      }
      // Controls the clamp stopped at a bound are held from now on.
      for (int k = 0; k < n_; ++k) {
        const StageWork& s = w_.stages[k];
        const int off = p_.control_offset(k);
        for (int i = 0; i < s.nu; ++i) {
          const double u = w_.nom->us[off + i];
          if (u <= s.lo[i] || u >= s.hi[i]) pw.fixed[off + i] = 1;
        }
      }
    }
    // Not converged: back to the AL iterate.
    nominal_derivatives_ = false;
    RolloutAndValues(pw.backup_us, w_.nom);
    return false;
  }

  void RememberIfBest() {
    const ProblemData& d = *w_.nom;
    if (!std::isfinite(d.cost) || !d.constraints.allFinite() ||
        MaxConstraintViolation(d) > o_.constraint_tolerance) {
      return;
    }
    if (w_.have_best && d.cost >= w_.best_cost) return;
    w_.best_us = d.us;
    w_.best_cost = d.cost;
    w_.have_best = true;
  }

  // At an iteration or time limit: back to the best feasible iterate when the last one is
  // infeasible or dearer. True when it did.
  bool RestoreBest() {
    const ProblemData& d = *w_.nom;
    if (!w_.have_best) return false;
    if (d.constraints.allFinite() && MaxConstraintViolation(d) <= o_.constraint_tolerance &&
        d.cost <= w_.best_cost) {
      return false;
    }
    RolloutAndValues(w_.best_us, w_.nom);
    nominal_derivatives_ = false;
    polished_ = false;
    return true;
  }

  bool TimeUp() const {
    return o_.time_limit_s > 0.0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
               o_.time_limit_s;
  }

  // Levenberg-Marquardt on the step actually taken. The Gauss-Newton model misses the residuals'
  // curvature (Σ w r ∇²r: large when a target is out of reach in one tick), which made the full
  // step overshoot many times over and iLQR crawl at α ≈ 1/32 with μ at its floor. A shortened
  // step raises μ to the curvature the model missed along the full step, (m(1) − m(0) − dv1 −
  // dv2) per ½‖ΔU‖², so that the next step is about the model's length; only a full step lowers
  // μ again.
  void UpdateMuAfterStep(double alpha, double missing_curvature, double step2) {
    if (alpha < 1.0 && missing_curvature > 0.0 && step2 > 0.0) {
      mu_ = std::min(par_.mu_max, std::max(mu_, 2.0 * missing_curvature / step2));
    } else if (alpha == 1.0) {
      mu_ = std::max(par_.mu_min, mu_ / par_.mu_decrease);
    }
  }

  bool IncreaseMu() {
    mu_ = std::max(par_.mu_min, mu_) * par_.mu_increase;
    if (mu_ == 0.0) mu_ = 1e-9;
    return mu_ <= par_.mu_max;
  }

  void Solve(const Eigen::VectorXd& us0, const WarmStart* warm, SolveResult* result) {
    if (alddp_test_hooks.loop) alddp_test_hooks.loop(true);
    start_ = std::chrono::steady_clock::now();
    mu_ = par_.mu_init;
    const int nc = p_.nc_total();
    w_.rho.setConstant(par_.penalty_init);
    if (warm && warm->constraint_multipliers.size() == nc &&
        warm->constraint_multipliers.allFinite()) {
      w_.lambda = warm->constraint_multipliers.cwiseMax(0.0);
      // A warm start keeps the multipliers; a large previous penalty would only make the first
      // inner solve stiff, so it is capped one scaling step above the initial one.
      auto it = warm->scalars.find("alddp.penalty");
      if (it != warm->scalars.end() && std::isfinite(it->second) && it->second > 0.0) {
        w_.rho.setConstant(
            std::clamp(it->second, par_.penalty_init, par_.penalty_init * par_.penalty_scaling));
      }
    }
    RolloutAndValues(us0, w_.nom);
    w_.have_best = false;
    RememberIfBest();
    w_.merit = Merit(*w_.nom);
    if (!std::isfinite(w_.merit)) {
      Finish(
          SolveStatus::kNumericalFailure, [] { return "the initial rollout is not finite"; }, 0,
          result);
      return;
    }
    // Row-wise KKT measure of the previous outer iteration (infinite: no history yet).
    w_.prev_violation.setConstant(std::numeric_limits<double>::infinity());
    double prev_max_violation = MaxConstraintViolation(*w_.nom);

    const char* why = "";
    int outer = 0;
    for (;; ++outer) {
      const double violation = MaxConstraintViolation(*w_.nom);
      // Loose inner solves while the constraints are far from satisfied (ALTRO) and in the first
      // outer iteration (whose multipliers are only a guess), the requested tolerance once they
      // are nearly met.
      const double loose = std::max(o_.stationarity_tolerance, par_.inner_tolerance);
      const double tol = nc == 0      ? o_.stationarity_tolerance
                         : outer == 0 ? loose
                         : violation <= o_.constraint_tolerance
                             ? o_.stationarity_tolerance
                             : std::max(o_.stationarity_tolerance, std::min(loose, violation));
      const Inner in = InnerLoop(tol, &why);
      const double v = MaxConstraintViolation(*w_.nom);
      if (in == Inner::kFailure) {
        Finish(
            SolveStatus::kNumericalFailure, [&] { return why; }, outer + 1, result);
        return;
      }
      if (in == Inner::kIterationLimit || in == Inner::kTimeLimit) {
        const bool time = in == Inner::kTimeLimit;
        Finish(
            time ? SolveStatus::kTimeLimit : SolveStatus::kIterationLimit,
            [&] {  // written into kept storage: a cut-short solve is common in a closed loop
              std::snprintf(message_, sizeof message_, "%s reached: violation %g, stationarity %g",
                            time ? "time limit" : "iteration limit", v, stationarity_);
              return message_;
            },
            outer + 1, result);
        return;
      }
      // KKT measure of the constraints (Birgin & Martínez): |max(c_i, −λ_i/ρ_i)| is small only
      // when row i is feasible and either active or without multiplier, so a strictly inactive
      // row that still carries a multiplier (over-satisfied) does not pass.
      const double kkt = ComplementarityMeasure();
      if (o_.verbosity >= 2) {
        std::fprintf(stderr, "alddp outer %d: violation %.3e  complementarity %.3e  rho_max %.1e\n",
                     outer, v, kkt, nc > 0 ? w_.rho.maxCoeff() : 0.0);
      }
      if (kkt <= o_.constraint_tolerance && tol <= o_.stationarity_tolerance) {
        Finish(
            SolveStatus::kSolved, [] { return ""; }, outer + 1, result);
        return;
      }
      if (kkt <= o_.constraint_tolerance) continue;  // re-solve at the requested tolerance
      if (par_.polish && polish_failures_ < 2 && kkt <= par_.polish_threshold) {
        if (Polish()) {
          Finish(
              SolveStatus::kSolved, [] { return ""; }, outer + 1, result);
          return;
        }
        ++polish_failures_;
      }
      if (outer + 1 >= par_.max_outer) {
        Finish(
            SolveStatus::kIterationLimit,
            [&] {
              std::snprintf(message_, sizeof message_,
                            "max_outer reached with violation %g, complementarity %g", v, kkt);
              return message_;
            },
            outer + 1, result);
        return;
      }
      // Multipliers and penalties: penalties grow on the rows whose KKT measure did not fall
      // enough (violated rows and over-satisfied rows that keep a multiplier alike).
      bool saturated = true;
      for (int i = 0; i < nc; ++i) {
        const double c = w_.nom->constraints[i];
        const double vi = std::abs(std::max(c, -w_.lambda[i] / w_.rho[i]));
        if (c > o_.constraint_tolerance && w_.rho[i] < par_.penalty_max) saturated = false;
        if (vi > o_.constraint_tolerance && vi > par_.violation_decrease * w_.prev_violation[i]) {
          w_.rho[i] = std::min(par_.penalty_max, w_.rho[i] * par_.penalty_scaling);
        }
        w_.lambda[i] = std::max(0.0, w_.lambda[i] + w_.rho[i] * c);
        w_.prev_violation[i] = vi;
      }
      if (v > o_.constraint_tolerance && saturated && v > 0.5 * prev_max_violation) {
        Finish(
            SolveStatus::kInfeasible,
            [&] {
              return "constraints cannot be met: violation " + Num(v) +
                     " stays with every violated row at penalty_max " + Num(par_.penalty_max);
            },
            outer + 1, result);
        return;
      }
      prev_max_violation = v;
      w_.merit = Merit(*w_.nom);
    }
  }

  double ComplementarityMeasure() const {
    double m = 0.0;
    const Eigen::VectorXd& c = w_.nom->constraints;
    for (int i = 0; i < c.size(); ++i) {
      m = std::max(m, std::abs(std::max(c[i], -w_.lambda[i] / w_.rho[i])));
    }
    return m;
  }

  // The message is built only here, after the loop hook: the loop itself does not allocate.
  template <class MakeMessage>
  void Finish(SolveStatus status, MakeMessage make_message, int outer, SolveResult* r) {
    if (alddp_test_hooks.loop) alddp_test_hooks.loop(false);
    r->message = make_message();
    const ProblemData& d = *w_.nom;
    r->status = status;
    r->iterations = iterations_;
    r->stationarity = stationarity_;
    const int nc = p_.nc_total();
    WarmStart& ws = r->warm_start;
    ws.us = d.us;
    ws.xs = d.xs;
    ws.constraint_multipliers.resize(nc);
    for (int i = 0; i < nc; ++i) {
      ws.constraint_multipliers[i] =
          polished_ ? w_.polish.row_multiplier[i]
                    : std::max(0.0, w_.lambda[i] + w_.rho[i] * d.constraints[i]);
    }
    // Bound multipliers from the merit gradient: ∇J + ν = 0 on active bounds.
    ws.bound_multipliers = Eigen::VectorXd::Zero(p_.nu_total());
    for (int k = 0; k < n_; ++k) {
      const StageWork& s = w_.stages[k];
      const int off = p_.control_offset(k);
      for (int i = 0; i < s.nu; ++i) {
        const double u = d.us[off + i];
        if ((u <= s.lo[i] && s.grad[i] > 0.0) || (u >= s.hi[i] && s.grad[i] < 0.0)) {
          ws.bound_multipliers[off + i] = -s.grad[i];
        }
      }
    }
    const double rho_max = nc > 0 ? w_.rho.maxCoeff() : 0.0;
    ws.scalars["alddp.penalty"] = rho_max;
    // The warm start continues from the last iterate (a solve cut short by a limit resumes
    // where it stopped); the answer is the best feasible iterate when the last one is not.
    const bool limit = status == SolveStatus::kIterationLimit || status == SolveStatus::kTimeLimit;
    const bool restored = limit && RestoreBest();
    if (restored) r->message += "; returned the best feasible iterate";
    r->us = w_.nom->us;
    const DetailKeys& k = Keys();
    r->details[k.outer] = outer;
    r->details[k.inner] = iterations_;
    r->details[k.polish] = polish_iterations_;
    r->details[k.penalty] = rho_max;
    r->details[k.mu] = mu_;
    r->details[k.merit] = w_.merit;
    r->details[k.step] = last_alpha_;
    r->details[k.best] = restored ? 1.0 : 0.0;
    if (o_.verbosity >= 1) {
      std::fprintf(stderr, "alddp: %s after %d inner / %d outer iterations, merit %.10e, pg %.3e\n",
                   ToString(status), iterations_, outer, w_.merit, stationarity_);
    }
  }

 private:
  const StagewiseProblem& p_;
  const SolverOptions& o_;
  const Params& par_;
  Workspace& w_;
  const int n_;
  char message_[160] = {};  // the message of a cut-short solve (Num's "%g" format)
  double mu_ = 0.0;
  double stationarity_ = -1.0;
  double last_alpha_ = 0.0;
  int iterations_ = 0;
  int polish_iterations_ = 0;
  int polish_failures_ = 0;
  bool polished_ = false;
  // True while the nominal ProblemData holds the stage derivatives at its own iterate (every
  // change of the nominal resets it).
  bool nominal_derivatives_ = false;
  std::chrono::steady_clock::time_point start_;
};

// ------------------------------------------------------------------------------ cache
// Workspaces kept by the solver object, so that the same object reused in a closed loop or a
// benchmark reuses them (a fresh object starts cold). An entry fits a problem of the same
// structure: stage count, per-knot coordinate and tangent sizes, per-stage control sizes and
// per-term row counts. Model data (DynamicsData, ResidualData, ...) may be model-specific
// types, so when a model differs from the entry's (a control tick rebuilds its constraint
// models) its data is re-created in the entry; every other buffer is kept. The entry holds
// shared_ptrs to its models, so that an address cannot be reused by another model meanwhile.
class WorkspaceCache {
 public:
  struct Stats {
    int created = 0;    // workspaces built from scratch
    int refreshed = 0;  // hits whose model data was (partly) re-created
    int hits = 0;       // hits on the very same models
  };

  Workspace& Get(const StagewiseProblem& p) {
    Structure(p, &key_);
    int fit = -1;
    for (std::size_t i = 0; i < entries_.size(); ++i) {
      if (entries_[i].structure != key_) continue;
      if (SameModels(entries_[i], p)) {
        fit = static_cast<int>(i);
        ++stats_.hits;
        break;
      }
      if (fit < 0) fit = static_cast<int>(i);
    }
    if (fit >= 0 && !SameModels(entries_[fit], p)) {
      Refresh(p, &entries_[fit]);
      ++stats_.refreshed;
    }
    if (fit < 0) {
      Entry e;
      e.structure = key_;
      ForEachModel(p, [&](const std::shared_ptr<const void>& m) { e.models.push_back(m); });
      e.ws = std::make_unique<Workspace>(p);
      if (entries_.size() >= kMaxEntries) entries_.pop_back();
      entries_.insert(entries_.begin(), std::move(e));
      ++stats_.created;
      fit = 0;
    }
    if (fit > 0) std::swap(entries_[0], entries_[fit]);
    return *entries_[0].ws;
  }
  const Stats& stats() const { return stats_; }

 private:
  static constexpr std::size_t kMaxEntries = 4;
  struct Entry {
    std::vector<int> structure;
    std::vector<std::shared_ptr<const void>> models;
    std::unique_ptr<Workspace> ws;
  };

  template <class F>
  static void ForEachModel(const StagewiseProblem& p, F f) {
    for (const auto& s : p.stages()) {
      f(s.dynamics);
      for (const auto& t : s.costs) f(t.residual);
      for (const auto& c : s.constraints) f(c);
      for (const auto& c : s.scalar_costs) f(c);
    }
    for (const auto& t : p.terminal().costs) f(t.residual);
    for (const auto& c : p.terminal().constraints) f(c);
    for (const auto& c : p.terminal().scalar_costs) f(c);
  }

  // Every size a Workspace depends on, with the term counts, so that the same sizes grouped
  // differently do not match. Reuses *out's storage.
  static void Structure(const StagewiseProblem& p, std::vector<int>* out) {
    out->clear();
    const int n = p.num_stages();
    out->push_back(n);
    for (int k = 0; k <= n; ++k) {
      out->push_back(p.state_space(k).nx());
      out->push_back(p.state_space(k).ndx());
      const auto& costs = k < n ? p.stage(k).costs : p.terminal().costs;
      const auto& cons = k < n ? p.stage(k).constraints : p.terminal().constraints;
      out->push_back(k < n ? p.nu(k) : 0);
      out->push_back(static_cast<int>(costs.size()));
      for (const auto& t : costs) out->push_back(t.residual->nr());
      out->push_back(static_cast<int>(cons.size()));
      for (const auto& c : cons) out->push_back(c->nc());
      out->push_back(static_cast<int>(p.scalar_costs(k).size()));
    }
  }

  static bool SameModels(const Entry& e, const StagewiseProblem& p) {
    std::size_t i = 0;
    bool same = true;
    ForEachModel(p, [&](const auto& m) {
      same = same && i < e.models.size() && e.models[i].get() == m.get();
      ++i;
    });
    return same && i == e.models.size();
  }

  // Re-creates the data of every model that differs from the entry's (same structure).
  static void Refresh(const StagewiseProblem& p, Entry* e) {
    for (ProblemData* d : {&e->ws->a, &e->ws->b, &e->ws->c}) {
      std::size_t i = 0;
      auto changed = [&](const auto& m) { return e->models[i++].get() != m.get(); };
      const int n = p.num_stages();
      for (int k = 0; k <= n; ++k) {
        StageData& sd = d->stages[k];
        if (k < n && changed(p.stage(k).dynamics)) sd.dynamics = p.stage(k).dynamics->CreateData();
        const auto& costs = k < n ? p.stage(k).costs : p.terminal().costs;
        const auto& cons = k < n ? p.stage(k).constraints : p.terminal().constraints;
        for (std::size_t t = 0; t < costs.size(); ++t) {
          if (changed(costs[t].residual)) sd.residuals[t] = costs[t].residual->CreateData();
        }
        for (std::size_t c = 0; c < cons.size(); ++c) {
          if (changed(cons[c])) sd.constraints[c] = cons[c]->CreateData();
        }
        const auto& scalars = p.scalar_costs(k);
        for (std::size_t c = 0; c < scalars.size(); ++c) {
          if (changed(scalars[c])) sd.scalar_costs[c] = scalars[c]->CreateData();
        }
      }
    }
    std::size_t i = 0;
    ForEachModel(p, [&](const std::shared_ptr<const void>& m) { e->models[i++] = m; });
  }

  std::vector<Entry> entries_;
  std::vector<int> key_;
  Stats stats_;
};

class AlddpSolver final : public Solver {
 public:
  std::string id() const override { return kId; }
  std::vector<std::string> OptionNames() const override {
    return std::vector<std::string>(std::begin(kOptionNames), std::end(kOptionNames));
  }
  bool Supports(const StagewiseProblem&, std::string*) const override { return true; }

 protected:
  void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
               const SolverOptions& options, const WarmStart* warm_start,
               SolveResult* result) const override {
    const Params params = ParseParams(options);
    Workspace& ws = cache_.Get(problem);
    ws.Reset(problem);
    ws.us0 = initial_us;
    if (warm_start && warm_start->us.allFinite()) {
      problem.StackedBounds(&ws.lo_all, &ws.hi_all);
      ws.us0 = warm_start->us.cwiseMax(ws.lo_all).cwiseMin(ws.hi_all);
    }
    Alddp(problem, options, params, &ws).Solve(ws.us0, warm_start, result);
    const WorkspaceCache::Stats& st = cache_.stats();
    const DetailKeys& k = Keys();
    result->details[k.created] = st.created;
    result->details[k.refreshed] = st.refreshed;
    result->details[k.hits] = st.hits;
  }
  // Finish writes every field it reports on every return (the reused-result contract).
  bool RewritesResult() const override { return true; }

 private:
  mutable WorkspaceCache cache_;  // Solve() holds the object's mutex
};

}  // namespace

std::unique_ptr<Solver> MakeAlddpSolver() { return std::make_unique<AlddpSolver>(); }

}  // namespace spatialchain::internal
