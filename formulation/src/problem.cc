#include "spatialchain/ocp/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace spatialchain {
namespace {

std::string StageLabel(int k, int n) {
  return k == n ? std::string("terminal") : "stage " + std::to_string(k);
}

void CheckTerm(const CostTerm& t, const StateSpace& space, int nu, const std::string& where) {
  if (!t.residual)
    throw std::invalid_argument(where + ": cost term '" + t.name + "' has no residual");
  if (t.residual->nu() != nu || t.residual->state().ndx() != space.ndx() ||
      t.residual->state().nx() != space.nx()) {
    std::ostringstream os;
    os << where << ": cost term '" << t.name << "' expects (nx " << t.residual->state().nx()
       << ", nu " << t.residual->nu() << "), the knot has (nx " << space.nx() << ", nu " << nu
       << ")";
    throw std::invalid_argument(os.str());
  }
  if (t.weights.size() != t.residual->nr()) {
    std::ostringstream os;
    os << where << ": cost term '" << t.name << "' has " << t.weights.size()
       << " weights, expected " << t.residual->nr();
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < t.weights.size(); ++i) {
    if (!(t.weights[i] >= 0.0) || !std::isfinite(t.weights[i])) {
      throw std::invalid_argument(where + ": cost term '" + t.name + "' weight " +
                                  std::to_string(i) + " must be finite and >= 0");
    }
  }
}

void CheckConstraint(const ConstraintModel* c, const StateSpace& space, int nu,
                     const std::string& where) {
  if (!c) throw std::invalid_argument(where + ": null constraint");
  if (c->nu() != nu || c->state().ndx() != space.ndx() || c->state().nx() != space.nx()) {
    std::ostringstream os;
    os << where << ": constraint '" << c->name() << "' expects (nx " << c->state().nx() << ", nu "
       << c->nu() << "), the knot has (nx " << space.nx() << ", nu " << nu << ")";
    throw std::invalid_argument(os.str());
  }
}

// Accumulates Σ w r² and its Gauss-Newton derivatives from residual data.
void AccumulateCost(const std::vector<CostTerm>& terms, StageData* sd, bool derivatives) {
  sd->cost = 0.0;
  if (derivatives) {
    sd->Lx.setZero();
    sd->Lu.setZero();
    sd->Lxx.setZero();
    sd->Luu.setZero();
    sd->Lux.setZero();
  }
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const auto& w = terms[t].weights;
    const ResidualData& rd = *sd->residuals[t];
    sd->cost += (w.array() * rd.r.array().square()).sum();
    if (!derivatives) continue;
    for (int i = 0; i < w.size(); ++i) {
      if (w[i] == 0.0) continue;
      const double wi = 2.0 * w[i];
      sd->Lx.noalias() += wi * rd.r[i] * rd.Rx.row(i).transpose();
      sd->Lxx.noalias() += wi * rd.Rx.row(i).transpose() * rd.Rx.row(i);
      if (rd.Ru.cols() > 0) {
        sd->Lu.noalias() += wi * rd.r[i] * rd.Ru.row(i).transpose();
        sd->Luu.noalias() += wi * rd.Ru.row(i).transpose() * rd.Ru.row(i);
        sd->Lux.noalias() += wi * rd.Ru.row(i).transpose() * rd.Rx.row(i);
      }
    }
  }
}

void CheckScalarCost(const ScalarCostModel* c, const StateSpace& space, int nu,
                     const std::string& where) {
  if (!c) throw std::invalid_argument(where + ": null scalar cost");
  if (c->nu() != nu || c->state().ndx() != space.ndx() || c->state().nx() != space.nx()) {
    std::ostringstream os;
    os << where << ": scalar cost '" << c->name() << "' expects (nx " << c->state().nx() << ", nu "
       << c->nu() << "), the knot has (nx " << space.nx() << ", nu " << nu << ")";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

StagewiseProblem::StagewiseProblem(Eigen::VectorXd x0, std::vector<StageModel> stages,
                                   TerminalModel terminal)
    : x0_(std::move(x0)), stages_(std::move(stages)), terminal_(std::move(terminal)) {
  const int n = num_stages();
  if (n == 0) throw std::invalid_argument("StagewiseProblem: needs at least one stage");
  spaces_.reserve(n + 1);
  u_offset_.assign(1, 0);
  c_offset_.assign(1, 0);
  for (int k = 0; k < n; ++k) {
    const StageModel& s = stages_[k];
    const std::string where =
        "StagewiseProblem " + StageLabel(k, n) + (s.name.empty() ? "" : " (" + s.name + ")");
    if (!s.dynamics) throw std::invalid_argument(where + ": no propagation model");
    if (k > 0 && (s.dynamics->state().nx() != spaces_[k]->nx() ||
                  s.dynamics->state().ndx() != spaces_[k]->ndx())) {
      throw std::invalid_argument(where + ": propagation expects a state of " +
                                  s.dynamics->state().name() + ", previous stage produces " +
                                  spaces_[k]->name());
    }
    if (k == 0) {
      spaces_.push_back(s.dynamics->state_ptr());
    }
    spaces_.push_back(s.dynamics->next_state_ptr());
    const int nu = s.dynamics->nu();
    if (s.u_lower.size() != nu || s.u_upper.size() != nu) {
      std::ostringstream os;
      os << where << ": control bounds have sizes " << s.u_lower.size() << "/" << s.u_upper.size()
         << ", expected " << nu;
      throw std::invalid_argument(os.str());
    }
    for (int i = 0; i < nu; ++i) {
      if (std::isnan(s.u_lower[i]) || std::isnan(s.u_upper[i]) || s.u_lower[i] > s.u_upper[i]) {
        std::ostringstream os;
        os << where << ": control bound " << i << " is [" << s.u_lower[i] << ", " << s.u_upper[i]
           << "], expected lower <= upper";
        throw std::invalid_argument(os.str());
      }
    }
    int nc = 0;
    for (const auto& t : s.costs) CheckTerm(t, *spaces_[k], nu, where);
    for (const auto& c : s.scalar_costs) CheckScalarCost(c.get(), *spaces_[k], nu, where);
    for (const auto& c : s.constraints) {
      CheckConstraint(c.get(), *spaces_[k], nu, where);
      nc += c->nc();
    }
    u_offset_.push_back(u_offset_.back() + nu);
    c_offset_.push_back(c_offset_.back() + nc);
  }
  int nc_terminal = 0;
  for (const auto& t : terminal_.costs) CheckTerm(t, *spaces_[n], 0, "StagewiseProblem terminal");
  for (const auto& c : terminal_.scalar_costs) {
    CheckScalarCost(c.get(), *spaces_[n], 0, "StagewiseProblem terminal");
  }
  for (const auto& c : terminal_.constraints) {
    CheckConstraint(c.get(), *spaces_[n], 0, "StagewiseProblem terminal");
    nc_terminal += c->nc();
  }
  c_offset_.push_back(c_offset_.back() + nc_terminal);
  std::string why;
  if (!spaces_[0]->IsValidPoint(x0_, &why)) {
    throw std::invalid_argument("StagewiseProblem: initial state x0: " + why);
  }
}

bool StagewiseProblem::has_scalar_costs() const {
  if (!terminal_.scalar_costs.empty()) return true;
  for (const auto& s : stages_) {
    if (!s.scalar_costs.empty()) return true;
  }
  return false;
}

Eigen::VectorXd StagewiseProblem::StackedLowerBounds() const {
  Eigen::VectorXd lo, hi;
  StackedBounds(&lo, &hi);
  return lo;
}

Eigen::VectorXd StagewiseProblem::StackedUpperBounds() const {
  Eigen::VectorXd lo, hi;
  StackedBounds(&lo, &hi);
  return hi;
}

void StagewiseProblem::StackedBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const {
  lo->resize(nu_total());
  hi->resize(nu_total());
  for (int k = 0; k < num_stages(); ++k) {
    lo->segment(u_offset_[k], nu(k)) = stages_[k].u_lower;
    hi->segment(u_offset_[k], nu(k)) = stages_[k].u_upper;
  }
}

void StagewiseProblem::set_x0(const ConstVectorRef& x0) {
  std::string why;
  if (x0.size() != x0_.size() || !spaces_[0]->IsValidPoint(x0, &why)) {
    throw std::invalid_argument("StagewiseProblem: initial state x0: " +
                                (why.empty() ? "expected the size of the present one" : why));
  }
  x0_ = x0;
}

void StagewiseProblem::SetControlBounds(int k, const ConstVectorRef& lower,
                                        const ConstVectorRef& upper) {
  if (k < 0 || k >= num_stages() || lower.size() != nu(k) || upper.size() != nu(k)) {
    throw std::invalid_argument("StagewiseProblem::SetControlBounds: no stage " +
                                std::to_string(k) + " with bounds of these sizes");
  }
  for (int i = 0; i < nu(k); ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] > upper[i]) {
      throw std::invalid_argument("StagewiseProblem::SetControlBounds: stage " + std::to_string(k) +
                                  " bound " + std::to_string(i) + ": expected lower <= upper");
    }
  }
  stages_[k].u_lower = lower;
  stages_[k].u_upper = upper;
}

void StagewiseProblem::SetCostWeights(int k, int term, const ConstVectorRef& weights) {
  const int n = num_stages();
  std::vector<CostTerm>* costs = k >= 0 && k < n ? &stages_[k].costs
                                 : k == n        ? &terminal_.costs
                                                 : nullptr;
  if (!costs || term < 0 || term >= static_cast<int>(costs->size()) ||
      weights.size() != (*costs)[term].weights.size() || !weights.allFinite() ||
      (weights.array() < 0.0).any()) {
    throw std::invalid_argument("StagewiseProblem::SetCostWeights: stage " + std::to_string(k) +
                                " term " + std::to_string(term) +
                                ": expected finite weights >= 0 of the present size");
  }
  (*costs)[term].weights = weights;
}

std::vector<std::string> StagewiseProblem::ConstraintRowNames() const {
  std::vector<std::string> names;
  names.reserve(nc_total());
  const int n = num_stages();
  for (int k = 0; k <= n; ++k) {
    const auto& cons = k < n ? stages_[k].constraints : terminal_.constraints;
    for (const auto& c : cons) {
      for (int i = 0; i < c->nc(); ++i) {
        names.push_back(StageLabel(k, n) + "/" + c->name() +
                        (c->nc() > 1 ? "[" + std::to_string(i) + "]" : ""));
      }
    }
  }
  return names;
}

ProblemData CreateProblemData(const StagewiseProblem& problem) {
  const int n = problem.num_stages();
  ProblemData data;
  data.xs.reserve(n + 1);
  data.xs.push_back(problem.x0());
  for (int k = 1; k <= n; ++k) data.xs.push_back(problem.state_space(k).Neutral());
  data.us = Eigen::VectorXd::Zero(problem.nu_total());
  data.stages.resize(n + 1);
  for (int k = 0; k <= n; ++k) {
    StageData& sd = data.stages[k];
    const int ndx = problem.state_space(k).ndx();
    const int nu = k < n ? problem.nu(k) : 0;
    const auto& costs = k < n ? problem.stage(k).costs : problem.terminal().costs;
    const auto& cons = k < n ? problem.stage(k).constraints : problem.terminal().constraints;
    if (k < n) sd.dynamics = problem.stage(k).dynamics->CreateData();
    // One allocation per list: CreateProblemData runs several times per control tick.
    sd.residuals.reserve(costs.size());
    sd.constraints.reserve(cons.size());
    sd.scalar_costs.reserve(problem.scalar_costs(k).size());
    for (const auto& t : costs) sd.residuals.push_back(t.residual->CreateData());
    for (const auto& c : cons) sd.constraints.push_back(c->CreateData());
    for (const auto& c : problem.scalar_costs(k)) sd.scalar_costs.push_back(c->CreateData());
    const int nc = problem.nc(k);
    sd.Lx = Eigen::VectorXd::Zero(ndx);
    sd.Lu = Eigen::VectorXd::Zero(nu);
    sd.Lxx = Eigen::MatrixXd::Zero(ndx, ndx);
    sd.Luu = Eigen::MatrixXd::Zero(nu, nu);
    sd.Lux = Eigen::MatrixXd::Zero(nu, ndx);
    sd.c = Eigen::VectorXd::Zero(nc);
    sd.Cx = Eigen::MatrixXd::Zero(nc, ndx);
    sd.Cu = Eigen::MatrixXd::Zero(nc, nu);
  }
  const int nu_total = problem.nu_total();
  data.constraints = Eigen::VectorXd::Zero(problem.nc_total());
  data.sensitivity.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    data.sensitivity.push_back(Eigen::MatrixXd::Zero(problem.state_space(k).ndx(), nu_total));
  }
  data.gradient = Eigen::VectorXd::Zero(nu_total);
  data.hessian_gn = Eigen::MatrixXd::Zero(nu_total, nu_total);
  data.constraint_jacobian = Eigen::MatrixXd::Zero(problem.nc_total(), nu_total);
  return data;
}

void Rollout(const StagewiseProblem& problem, const ConstVectorRef& us, ProblemData* data) {
  if (us.size() != problem.nu_total()) {
    throw std::invalid_argument("Rollout: expected " + std::to_string(problem.nu_total()) +
                                " controls, got " + std::to_string(us.size()));
  }
  data->us = us;
  data->xs[0] = problem.x0();
  for (int k = 0; k < problem.num_stages(); ++k) {
    const auto u = us.segment(problem.control_offset(k), problem.nu(k));
    DynamicsData* dd = data->stages[k].dynamics.get();
    problem.stage(k).dynamics->Calc(dd, data->xs[k], u);
    data->xs[k + 1] = dd->xnext;
  }
}

double CalcCostsAndConstraints(const StagewiseProblem& problem, const ConstVectorRef& us,
                               ProblemData* data) {
  const int n = problem.num_stages();
  const Eigen::VectorXd empty;
  double total = 0.0;
  for (int k = 0; k <= n; ++k) {
    StageData& sd = data->stages[k];
    const auto& costs = k < n ? problem.stage(k).costs : problem.terminal().costs;
    const auto& cons = k < n ? problem.stage(k).constraints : problem.terminal().constraints;
    const ConstVectorRef u =
        k < n ? ConstVectorRef(us.segment(problem.control_offset(k), problem.nu(k)))
              : ConstVectorRef(empty);
    for (std::size_t t = 0; t < costs.size(); ++t) {
      costs[t].residual->Calc(sd.residuals[t].get(), data->xs[k], u);
    }
    AccumulateCost(costs, &sd, false);
    AddScalarCosts(problem, k, data->xs[k], u, false, &sd);
    total += sd.cost;
    int row = 0;
    for (std::size_t c = 0; c < cons.size(); ++c) {
      ConstraintData* cd = sd.constraints[c].get();
      cons[c]->Calc(cd, data->xs[k], u);
      sd.c.segment(row, cons[c]->nc()) = cd->c;
      row += cons[c]->nc();
    }
    data->constraints.segment(problem.constraint_offset(k), row) = sd.c;
  }
  data->cost = total;
  return total;
}

void CalcStageDerivatives(const StagewiseProblem& problem, const ConstVectorRef& us,
                          ProblemData* data) {
  const int n = problem.num_stages();
  const Eigen::VectorXd empty;
  for (int k = 0; k <= n; ++k) {
    StageData& sd = data->stages[k];
    const auto& costs = k < n ? problem.stage(k).costs : problem.terminal().costs;
    const auto& cons = k < n ? problem.stage(k).constraints : problem.terminal().constraints;
    const ConstVectorRef u =
        k < n ? ConstVectorRef(us.segment(problem.control_offset(k), problem.nu(k)))
              : ConstVectorRef(empty);
    if (k < n) problem.stage(k).dynamics->CalcDiff(sd.dynamics.get(), data->xs[k], u);
    for (std::size_t t = 0; t < costs.size(); ++t) {
      costs[t].residual->CalcDiff(sd.residuals[t].get(), data->xs[k], u);
    }
    AccumulateCost(costs, &sd, true);
    AddScalarCosts(problem, k, data->xs[k], u, true, &sd);
    int row = 0;
    for (std::size_t c = 0; c < cons.size(); ++c) {
      ConstraintData* cd = sd.constraints[c].get();
      cons[c]->CalcDiff(cd, data->xs[k], u);
      const int nc = cons[c]->nc();
      sd.Cx.middleRows(row, nc) = cd->Cx;
      if (k < n) sd.Cu.middleRows(row, nc) = cd->Cu;
      row += nc;
    }
  }
}

void CalcCondensedDerivatives(const StagewiseProblem& problem, ProblemData* data) {
  const int n = problem.num_stages();
  // dx_{k+1}/dU = Fx dx_k/dU + Fu e_k.
  data->sensitivity[0].setZero();
  for (int k = 0; k < n; ++k) {
    const DynamicsData& dd = *data->stages[k].dynamics;
    data->sensitivity[k + 1].noalias() = dd.Fx * data->sensitivity[k];
    data->sensitivity[k + 1].middleCols(problem.control_offset(k), problem.nu(k)) += dd.Fu;
  }
  data->gradient.setZero();
  data->hessian_gn.setZero();
  for (int k = 0; k <= n; ++k) {
    const StageData& sd = data->stages[k];
    const Eigen::MatrixXd& S = data->sensitivity[k];
    data->gradient.noalias() += S.transpose() * sd.Lx;
    data->hessian_gn.noalias() += S.transpose() * sd.Lxx * S;
    if (k < n) {
      const int off = problem.control_offset(k), nu = problem.nu(k);
      data->gradient.segment(off, nu) += sd.Lu;
      data->hessian_gn.block(off, off, nu, nu) += sd.Luu;
      // Cross terms Lux couple u_k with everything x_k depends on.
      data->hessian_gn.middleRows(off, nu).noalias() += sd.Lux * S;
      data->hessian_gn.middleCols(off, nu).noalias() += S.transpose() * sd.Lux.transpose();
    }
    const int nc = problem.nc(k);
    if (nc > 0) {
      auto J = data->constraint_jacobian.middleRows(problem.constraint_offset(k), nc);
      J.noalias() = sd.Cx * S;
      if (k < n) J.middleCols(problem.control_offset(k), problem.nu(k)) += sd.Cu;
    }
  }
}

double Evaluate(const StagewiseProblem& problem, const ConstVectorRef& us, ProblemData* data,
                bool with_derivatives, bool condensed) {
  Rollout(problem, us, data);
  const double cost = CalcCostsAndConstraints(problem, us, data);
  if (with_derivatives || condensed) CalcStageDerivatives(problem, us, data);
  if (condensed) CalcCondensedDerivatives(problem, data);
  return cost;
}

void AddScalarCosts(const StagewiseProblem& problem, int k, const ConstVectorRef& x,
                    const ConstVectorRef& u, bool derivatives, StageData* sd, bool add_hessians) {
  const auto& models = problem.scalar_costs(k);
  for (std::size_t t = 0; t < models.size(); ++t) {
    ScalarCostData* d = sd->scalar_costs[t].get();
    if (!derivatives) {
      models[t]->Calc(d, x, u);
      sd->cost += d->value;
      continue;
    }
    models[t]->CalcDiff(d, x, u);
    sd->cost += d->value;
    sd->Lx += d->Lx;
    if (add_hessians) sd->Lxx += d->Lxx;
    if (d->Lu.size() > 0) {
      sd->Lu += d->Lu;
      if (add_hessians) {
        sd->Luu += d->Luu;
        sd->Lux += d->Lux;
      }
    }
  }
}

double StageCost(const StagewiseProblem&, int k, const ProblemData& data) {
  return data.stages[k].cost;
}

double MaxConstraintViolation(const ProblemData& data) {
  if (data.constraints.size() == 0) return 0.0;
  return std::max(0.0, data.constraints.maxCoeff());
}

}  // namespace spatialchain
