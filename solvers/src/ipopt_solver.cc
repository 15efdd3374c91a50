// `ipopt` (multiple shooting) and `ipopt-ss` (condensed single shooting) backends.
//
// The NLPs themselves are in ipopt_transcription.h; this file is the Ipopt glue: options,
// starting point and multipliers, the process-wide lock, status mapping.
//
// Options ("<id>." with id = ipopt or ipopt-ss):
//   hessian      gauss-newton | limited-memory | finite-difference: the last is the Lagrangian
//                Hessian by central differences of the analytic Lagrangian gradient (the models
//                give first derivatives only; there is no analytic second-order option).
//                Default finite-difference for `ipopt`, gauss-newton for `ipopt-ss` (see
//                ParseSettings for why).
//   mu_strategy  monotone | adaptive;  mu_init (0.1);  warm_start_mu (1e-6, the barrier
//                parameter when restarting from a primal-dual warm start);  fd_step (1e-5,
//                relative);  print_level (0..12, overrides verbosity).
// Common options: constr_viol_tol = constraint_tolerance / 10 (the violation is re-measured on
// the rollout), dual_inf_tol = stationarity_tolerance, tol and compl_inf_tol a hundredth of
// it, max_iter = max_iterations, max_cpu_time = time_limit_s, mumps_mem_percent = 100 (see
// SetOptions). cost_change_tolerance has no Ipopt counterpart and is not used.
//
// Set-up kept across solves, as an Ipopt user would: one IpoptApplication per solver object,
// Initialize()d once; while the NLP structure (sizes, sparsity, which bounds are finite, the
// Hessian mode) stays the same, the next solve is ReOptimizeTNLP on the same TNLP object
// (Ipopt keeps its algorithm objects and linear-solver set-up); otherwise OptimizeTNLP builds
// them anew. Every option is set before every solve, so none leaks from one solve to the next.
// Warm start: the primal point always, multipliers too when the WarmStart carries them all
// (warm_start_init_point).
//
// Ipopt 3.11 with MUMPS keeps global state (MUMPS' Fortran modules, the shared journalist):
// two solves at once corrupt each other. Every use of Ipopt — application creation, options,
// solve, destruction — happens under one process-wide mutex.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "backend_options.h"
#include "backends.h"
#include "ipopt_transcription.h"

namespace spatialchain::internal {
namespace {

std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

constexpr double kIpoptInf = 1e20;  // Ipopt treats |bound| ≥ 1e19 as no bound

const char* const kKnownOptions[] = {"hessian",       "mu_strategy", "mu_init",
                                     "warm_start_mu", "fd_step",     "print_level"};

struct IpoptSettings {
  HessianMode hessian = HessianMode::kGaussNewton;
  std::string mu_strategy = "monotone";
  double mu_init = 0.1;
  double warm_start_mu = 1e-6;  // barrier parameter when restarting from a primal-dual point
  double fd_step = 1e-5;        // relative step of the finite-difference Hessian
  int print_level = 0;
};

IpoptSettings ParseSettings(const std::string& id, const SolverOptions& options) {
  const std::string prefix = id + ".";
  RejectUnknownOptions(options, id, kKnownOptions);
  IpoptSettings s;
  s.print_level = options.verbosity == 0 ? 0 : (options.verbosity == 1 ? 3 : 5);
  // Default for multiple shooting: the finite-difference Lagrangian Hessian. There
  // Gauss-Newton drops the curvature of the propagation defects, weighted by multipliers as
  // large as the costates, and Ipopt oscillates on large-residual problems (unreachable
  // targets); on the 9-stage examples the FD Hessian also needs half the iterations.
  // Default for single shooting: Gauss-Newton, which converged on every example, and whose
  // cost does not grow with the horizon (the FD Hessian costs 2 nu condensed evaluations).
  const std::string hessian = options.BackendOption(
      id, "hessian", std::string(id == "ipopt" ? "finite-difference" : "gauss-newton"));
  if (hessian == "gauss-newton") {
    s.hessian = HessianMode::kGaussNewton;
  } else if (hessian == "limited-memory") {
    s.hessian = HessianMode::kLimitedMemory;
  } else if (hessian == "finite-difference") {
    s.hessian = HessianMode::kFiniteDifference;
  } else {
    throw std::invalid_argument("option '" + prefix +
                                "hessian': expected gauss-newton, limited-memory or "
                                "finite-difference, got '" +
                                hessian + "'");
  }
  s.mu_strategy = options.BackendOption(id, "mu_strategy", s.mu_strategy);
  if (s.mu_strategy != "monotone" && s.mu_strategy != "adaptive") {
    throw std::invalid_argument("option '" + prefix + "mu_strategy': expected monotone or " +
                                "adaptive, got '" + s.mu_strategy + "'");
  }
  auto positive = [&](const char* name, double fallback) {
    return FiniteNumberOption(options, id, name, fallback, 0.0, false);
  };
  s.mu_init = positive("mu_init", s.mu_init);
  s.warm_start_mu = positive("warm_start_mu", s.warm_start_mu);
  s.fd_step = positive("fd_step", s.fd_step);
  const double pl = options.BackendOption(id, "print_level", static_cast<double>(s.print_level));
  if (pl != std::floor(pl) || pl < 0 || pl > 12) {
    std::ostringstream os;
    os << "option '" << prefix << "print_level': expected an integer in [0, 12], got " << pl;
    throw std::invalid_argument(os.str());
  }
  s.print_level = static_cast<int>(pl);
  return s;
}

// Ipopt's view of an NlpTranscription plus the starting point and the final iterate.
class TnlpAdapter final : public Ipopt::TNLP {
 public:
  // The NLP and starting point of the next solve (the same adapter serves every re-solve).
  void Bind(NlpTranscription* nlp, Eigen::VectorXd z0, const Eigen::VectorXd* lambda0,
            const Eigen::VectorXd* z_lower0, const Eigen::VectorXd* z_upper0,
            bool clear_result = true) {
    nlp_ = nlp;
    z0_ = std::move(z0);
    lambda0_ = lambda0;
    zl0_ = z_lower0;
    zu0_ = z_upper0;
    if (!clear_result) return;
    finalized = false;
    callback_error.clear();
  }
  void Unbind() { Bind(nullptr, Eigen::VectorXd(), nullptr, nullptr, nullptr, false); }

  bool finalized = false;
  Eigen::VectorXd z, z_lower_mult, z_upper_mult, lambda;
  std::string callback_error;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = nlp_->n();
    m = nlp_->m();
    nnz_jac_g = static_cast<Ipopt::Index>(nlp_->jacobian_rows().size());
    nnz_h_lag = nlp_->hessian_mode() == HessianMode::kLimitedMemory
                    ? 0
                    : static_cast<Ipopt::Index>(nlp_->hessian_rows().size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    for (int i = 0; i < n; ++i) {
      x_l[i] = std::max(nlp_->z_lower()[i], -kIpoptInf);
      x_u[i] = std::min(nlp_->z_upper()[i], kIpoptInf);
    }
    for (int i = 0; i < m; ++i) {
      g_l[i] = std::max(nlp_->g_lower()[i], -kIpoptInf);
      g_u[i] = std::min(nlp_->g_upper()[i], kIpoptInf);
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda,
                          Ipopt::Number* lambda_out) override {
    if (init_x) Eigen::Map<Eigen::VectorXd>(x, n) = z0_;
    if (init_z) {
      if (!zl0_ || !zu0_) return false;
      Eigen::Map<Eigen::VectorXd>(z_L, n) = *zl0_;
      Eigen::Map<Eigen::VectorXd>(z_U, n) = *zu0_;
    }
    if (init_lambda) {
      if (!lambda0_) return false;
      Eigen::Map<Eigen::VectorXd>(lambda_out, m) = *lambda0_;
    }
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    return Guard([&] { return nlp_->Objective(x, &obj); });
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    return Guard([&] { return nlp_->Gradient(x, grad); });
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    return Guard([&] { return nlp_->Constraints(x, g); });
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (!values) {
      const auto& r = nlp_->jacobian_rows();
      const auto& c = nlp_->jacobian_cols();
      for (std::size_t i = 0; i < r.size(); ++i) {
        rows[i] = r[i];
        cols[i] = c[i];
      }
      return true;
    }
    return Guard([&] { return nlp_->JacobianValues(x, values); });
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda_in, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (nlp_->hessian_mode() == HessianMode::kLimitedMemory) return false;
    if (!values) {
      const auto& r = nlp_->hessian_rows();
      const auto& c = nlp_->hessian_cols();
      for (std::size_t i = 0; i < r.size(); ++i) {
        rows[i] = r[i];
        cols[i] = c[i];
      }
      return true;
    }
    return Guard([&] { return nlp_->HessianValues(x, obj_factor, lambda_in, values); });
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* lambda_in, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    finalized = true;
    z = Eigen::Map<const Eigen::VectorXd>(x, n);
    z_lower_mult = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    z_upper_mult = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    lambda = Eigen::Map<const Eigen::VectorXd>(lambda_in, m);
  }

 private:
  // Exceptions must not cross Ipopt's frames: report them as a failed evaluation.
  template <typename F>
  bool Guard(F&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      if (callback_error.empty()) callback_error = e.what();
      return false;
    }
  }

  NlpTranscription* nlp_ = nullptr;
  Eigen::VectorXd z0_;
  const Eigen::VectorXd* lambda0_ = nullptr;
  const Eigen::VectorXd* zl0_ = nullptr;
  const Eigen::VectorXd* zu0_ = nullptr;
};

// What Ipopt fixes at OptimizeTNLP and ReOptimizeTNLP requires unchanged: sizes, sparsity,
// which bounds are finite (Ipopt builds its bound spaces from them) and which are equalities,
// whether a Hessian is given, and the print level (set up by Initialize).
void StructureKey(const NlpTranscription& nlp, int print_level, std::vector<int>* key) {
  key->clear();
  key->push_back(nlp.n());
  key->push_back(nlp.m());
  key->push_back(nlp.hessian_mode() == HessianMode::kLimitedMemory);
  key->push_back(print_level);
  auto bounds = [&](const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    for (int i = 0; i < lo.size(); ++i) {
      key->push_back((lo[i] > -kIpoptInf) | (hi[i] < kIpoptInf) << 1 | (lo[i] == hi[i]) << 2);
    }
  };
  bounds(nlp.z_lower(), nlp.z_upper());
  bounds(nlp.g_lower(), nlp.g_upper());
  key->push_back(static_cast<int>(nlp.jacobian_rows().size()));
  key->insert(key->end(), nlp.jacobian_rows().begin(), nlp.jacobian_rows().end());
  key->insert(key->end(), nlp.jacobian_cols().begin(), nlp.jacobian_cols().end());
  if (nlp.hessian_mode() != HessianMode::kLimitedMemory) {
    key->insert(key->end(), nlp.hessian_rows().begin(), nlp.hessian_rows().end());
    key->insert(key->end(), nlp.hessian_cols().begin(), nlp.hessian_cols().end());
  }
}

// The Ipopt objects one solver object keeps (created, used and released under IpoptMutex).
struct IpoptState {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<TnlpAdapter> adapter;  // the TNLP of the last (Re)OptimizeTNLP
  std::vector<int> key, next_key;        // structure of the adapter's last NLP
  bool optimized = false;                // the adapter went through OptimizeTNLP
  int initializations = 0, rebuilds = 0, reoptimizations = 0;
};

const char* ReturnName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "unknown";
}

// Ipopt's outcome as a SolveStatus. `meets_tolerances`: the final iterate satisfies the
// constraint and stationarity tolerances by Ipopt's own (unscaled) measures.
SolveStatus MapStatus(Ipopt::ApplicationReturnStatus s, bool meets_tolerances, std::string* note) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Feasible_Point_Found:
      return SolveStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level:
      *note =
          "Ipopt stopped at its 'acceptable' level (tolerances nearly met for several "
          "iterations)";
      return SolveStatus::kSolved;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      if (meets_tolerances) {
        *note = "the search direction became too small at a point that meets the tolerances";
        return SolveStatus::kSolved;
      }
      *note = "the search direction became too small before the tolerances were met";
      return SolveStatus::kNumericalFailure;
    case Ipopt::Infeasible_Problem_Detected:
      *note = "Ipopt converged to a point of locally minimal infeasibility";
      return SolveStatus::kInfeasible;
    case Ipopt::Restoration_Failed:
      *note = "Ipopt's feasibility restoration failed (the problem may be locally infeasible)";
      return meets_tolerances ? SolveStatus::kNumericalFailure : SolveStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::kTimeLimit;
    case Ipopt::Invalid_Option:
      *note = "Ipopt rejected an option";
      return SolveStatus::kInvalidInput;
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
    case Ipopt::Invalid_Problem_Definition:
      *note = "Ipopt rejected the problem definition";
      return SolveStatus::kInvalidInput;
    case Ipopt::Invalid_Number_Detected:
      *note = "the problem's models returned NaN or infinity";
      return SolveStatus::kNumericalFailure;
    default:
      return SolveStatus::kNumericalFailure;
  }
}

// Every option of one solve (all of them each time: the application keeps its option list).
void SetOptions(const IpoptSettings& settings, const SolverOptions& options, bool warm_duals,
                const Ipopt::SmartPtr<Ipopt::OptionsList>& o) {
  bool ok = true;
  ok &= o->SetIntegerValue("print_level", settings.print_level);
  // Ipopt's "tol" bounds its scaled overall error, complementarity included: the barrier
  // parameter ends near tol/10, and inactive-but-close constraints keep slacks ~ μ/λ.
  // A hundredth of the stationarity tolerance puts the returned controls within ~1e-5 of
  // the optimum on the examples; the absolute tests below are the common tolerances.
  ok &= o->SetNumericValue("tol", 0.01 * options.stationarity_tolerance);
  ok &= o->SetNumericValue("dual_inf_tol", options.stationarity_tolerance);
  // The reported violation is measured on the rollout of the returned controls, where the
  // knots' constraint slack and the defects add up: ask Ipopt for a tenth of it.
  ok &= o->SetNumericValue("constr_viol_tol", 0.1 * options.constraint_tolerance);
  // Ipopt relaxes every bound by this (relative) amount; keep it well inside the tolerance.
  ok &=
      o->SetNumericValue("bound_relax_factor", std::min(1e-8, 0.01 * options.constraint_tolerance));
  ok &= o->SetNumericValue("compl_inf_tol", 0.01 * options.stationarity_tolerance);
  ok &= o->SetIntegerValue("max_iter", options.max_iterations);
  // Ipopt's default (1e6 s) when there is no limit.
  ok &= o->SetNumericValue("max_cpu_time", options.time_limit_s > 0.0 ? options.time_limit_s : 1e6);
  ok &= o->SetStringValue("mu_strategy", settings.mu_strategy);
  // Ipopt's default (1000) has MUMPS allocate 11x its workspace estimate at every
  // factorization; glibc gives that block back to the OS on free and page-faults it in again
  // next time, which cost a quarter of a solve on the examples. Twice the estimate is MUMPS's
  // own margin many times over, and Ipopt doubles it and refactorises if MUMPS ever runs out
  // (error -9). Only the workspace changes, not the factorization. Not checked: an Ipopt
  // without MUMPS does not know the option.
  o->SetIntegerValue("mumps_mem_percent", 100);
  ok &= o->SetNumericValue("mu_init", warm_duals ? settings.warm_start_mu : settings.mu_init);
  ok &= o->SetStringValue("hessian_approximation", settings.hessian == HessianMode::kLimitedMemory
                                                       ? "limited-memory"
                                                       : "exact");
  ok &= o->SetStringValue("warm_start_init_point", warm_duals ? "yes" : "no");
  if (warm_duals) {
    ok &= o->SetNumericValue("warm_start_bound_push", 1e-9);
    ok &= o->SetNumericValue("warm_start_bound_frac", 1e-9);
    ok &= o->SetNumericValue("warm_start_slack_bound_push", 1e-9);
    ok &= o->SetNumericValue("warm_start_slack_bound_frac", 1e-9);
    ok &= o->SetNumericValue("warm_start_mult_bound_push", 1e-9);
  }
  if (!ok) throw std::logic_error("Ipopt rejected one of the backend's own option settings");
}

class IpoptSolver final : public Solver {
 public:
  explicit IpoptSolver(bool single_shooting) : single_shooting_(single_shooting) {}
  ~IpoptSolver() override {
    std::lock_guard<std::mutex> lock(IpoptMutex());
    state_.reset();
  }

  std::string id() const override { return single_shooting_ ? "ipopt-ss" : "ipopt"; }
  std::vector<std::string> OptionNames() const override {
    return std::vector<std::string>(std::begin(kKnownOptions), std::end(kKnownOptions));
  }

  bool Supports(const StagewiseProblem& problem, std::string* why) const override {
    if (problem.nu_total() == 0) {
      if (why) *why = id() + ": the problem has no controls to optimise";
      return false;
    }
    return true;
  }

 protected:
  void DoSolve(const StagewiseProblem& problem, const Eigen::VectorXd& initial_us,
               const SolverOptions& options, const WarmStart* warm,
               SolveResult* result) const override {
    const IpoptSettings settings = ParseSettings(id(), options);
    const Eigen::VectorXd lo = problem.StackedLowerBounds(), hi = problem.StackedUpperBounds();
    const Eigen::VectorXd u0 =
        warm ? Eigen::VectorXd(warm->us.cwiseMax(lo).cwiseMin(hi)) : initial_us;

    // Transcription and primal starting point.
    std::unique_ptr<NlpTranscription> nlp;
    Eigen::VectorXd z0;
    if (single_shooting_) {
      nlp = std::make_unique<SingleShootingNlp>(problem, settings.hessian, settings.fd_step);
      z0 = u0;
    } else {
      // Reference knots x̄ (δ = 0 at the start): the warm start's knots when they fit the
      // problem's manifolds, else the rollout of the starting controls.
      std::vector<Eigen::VectorXd> knots;
      if (warm && KnotsFit(problem, warm->xs)) {
        knots = warm->xs;
      } else {
        ProblemData data = CreateProblemData(problem);
        Rollout(problem, u0, &data);
        knots = data.xs;
      }
      auto ms =
          std::make_unique<MultipleShootingNlp>(problem, knots, settings.hessian, settings.fd_step);
      z0 = ms->Pack(u0, knots);
      nlp = std::move(ms);
    }

    // Dual starting point, when the warm start carries every multiplier Ipopt needs.
    Eigen::VectorXd lambda0, zl0, zu0;
    bool warm_duals = false;
    if (warm) {
      Eigen::VectorXd cm = warm->constraint_multipliers;
      if (cm.size() == problem.nc_total()) cm = cm.cwiseMax(0.0);
      warm_duals = nlp->JoinMultipliers(cm, warm->dynamics_multipliers, &lambda0);
      if (warm_duals) {
        zl0 = Eigen::VectorXd::Zero(nlp->n());
        zu0 = Eigen::VectorXd::Zero(nlp->n());
        if (warm->bound_multipliers.size() == problem.nu_total()) {
          nlp->ScatterControls(warm->bound_multipliers.cwiseMax(0.0), zu0.data());
          nlp->ScatterControls((-warm->bound_multipliers).cwiseMax(0.0), zl0.data());
        }
      }
    }

    Ipopt::ApplicationReturnStatus status;
    int iterations = 0;
    double dual_inf = -1.0, constr_viol = -1.0, compl_inf = -1.0;
    int obj_evals = 0, hess_evals = 0;
    bool reoptimized = false;
    {
      std::lock_guard<std::mutex> lock(IpoptMutex());
      if (!state_) state_ = std::make_unique<IpoptState>();
      IpoptState& st = *state_;
      StructureKey(*nlp, settings.print_level, &st.next_key);
      const bool same = st.optimized && st.next_key == st.key;
      if (!same && Ipopt::IsValid(st.app) && st.key.size() > 3 &&
          st.key[3] != settings.print_level) {
        st.app = nullptr;  // the journalist's print level is fixed by Initialize
      }
      if (Ipopt::IsNull(st.app)) {
        st.app = IpoptApplicationFactory();
        st.app->Options()->SetIntegerValue("print_level", settings.print_level);
        st.app->Options()->SetStringValue("sb", "yes");
        // "" = do not read an ipopt.opt from the working directory.
        status = st.app->Initialize("");
        ++st.initializations;
        st.optimized = false;
        if (status != Ipopt::Solve_Succeeded) {
          st.app = nullptr;
          throw std::runtime_error("Ipopt's Initialize failed");
        }
      }
      SetOptions(settings, options, warm_duals, st.app->Options());
      if (!same) st.adapter = new TnlpAdapter();
      st.adapter->Bind(nlp.get(), z0, warm_duals ? &lambda0 : nullptr, warm_duals ? &zl0 : nullptr,
                       warm_duals ? &zu0 : nullptr);
      reoptimized = same;
      if (reoptimized) {
        status = st.app->ReOptimizeTNLP(Ipopt::GetRawPtr(st.adapter));
        ++st.reoptimizations;
      } else {
        status = st.app->OptimizeTNLP(Ipopt::GetRawPtr(st.adapter));
        ++st.rebuilds;
        st.key.swap(st.next_key);
        st.optimized = true;
      }
      Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = st.app->Statistics();
      if (Ipopt::IsValid(stats)) {
        iterations = stats->IterationCount();
        double kkt = 0.0;
        stats->Infeasibilities(dual_inf, constr_viol, compl_inf, kkt);
        int n_con = 0, n_grad = 0, n_jac = 0;
        stats->NumberOfEvaluations(obj_evals, n_con, n_grad, n_jac, hess_evals);
      }
      result->details["ipopt_initializations"] = st.initializations;
      result->details["ipopt_structure_builds"] = st.rebuilds;
      result->details["ipopt_reoptimizations"] = st.reoptimizations;
      st.adapter->Unbind();  // the transcription does not outlive this solve
    }
    // Read without IpoptMutex: only this object (whose mutex Solve holds) touches the adapter.
    const TnlpAdapter* adapter = Ipopt::GetRawPtr(state_->adapter);

    const bool meets = constr_viol >= 0.0 && constr_viol <= options.constraint_tolerance &&
                       dual_inf >= 0.0 && dual_inf <= options.stationarity_tolerance;
    std::string note;
    result->status = MapStatus(status, meets, &note);
    std::ostringstream msg;
    msg << "Ipopt: " << ReturnName(status) << " (" << ToString(settings.hessian) << " Hessian)";
    if (!note.empty()) msg << "; " << note;
    if (!adapter->callback_error.empty()) msg << "; evaluation error: " << adapter->callback_error;
    result->message = msg.str();
    result->iterations = iterations;
    result->stationarity = dual_inf;
    result->details["ipopt_status"] = static_cast<double>(status);
    result->details["nlp_variables"] = nlp->n();
    result->details["nlp_rows"] = nlp->m();
    result->details["jacobian_nonzeros"] = static_cast<double>(nlp->jacobian_rows().size());
    result->details["hessian_nonzeros"] = static_cast<double>(nlp->hessian_rows().size());
    result->details["nlp_constraint_violation"] = constr_viol;
    result->details["complementarity"] = compl_inf;
    result->details["objective_evaluations"] = obj_evals;
    result->details["hessian_evaluations"] = hess_evals;
    result->details["warm_started_duals"] = warm_duals ? 1.0 : 0.0;
    result->details["ipopt_reoptimized"] = reoptimized ? 1.0 : 0.0;

    if (!adapter->finalized || adapter->z.size() != nlp->n()) return;
    nlp->Controls(adapter->z.data(), &result->us);
    // Ipopt may end a hair outside a bound (bound_relax_factor); the box is exact for us.
    result->us = result->us.cwiseMax(lo).cwiseMin(hi);
    WarmStart& ws = result->warm_start;
    ws.us = result->us;
    nlp->Knots(adapter->z.data(), &ws.xs);
    nlp->SplitMultipliers(adapter->lambda, &ws.constraint_multipliers, &ws.dynamics_multipliers);
    const Eigen::VectorXd bound_mult = adapter->z_upper_mult - adapter->z_lower_mult;
    nlp->Controls(bound_mult.data(), &ws.bound_multipliers);
  }

 private:
  static bool KnotsFit(const StagewiseProblem& problem, const std::vector<Eigen::VectorXd>& xs) {
    if (static_cast<int>(xs.size()) != problem.num_stages() + 1) return false;
    for (int k = 1; k <= problem.num_stages(); ++k) {
      if (!problem.state_space(k).IsValidPoint(xs[k], nullptr)) return false;
    }
    return true;
  }

  bool single_shooting_;
  mutable std::unique_ptr<IpoptState> state_;  // Solve() holds the object's mutex
};

}  // namespace

std::unique_ptr<Solver> MakeIpoptSolver(bool single_shooting) {
  return std::make_unique<IpoptSolver>(single_shooting);
}

}  // namespace spatialchain::internal
