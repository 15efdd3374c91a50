#include "spatialchain/ocp/numdiff_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace spatialchain {
namespace {

std::string Entry(const std::string& what, int i, int j) {
  return what + "(" + std::to_string(i) + "," + std::to_string(j) + ")";
}

void RequireSize(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& what) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    std::ostringstream os;
    os << "CompareJacobian " << what << ": analytic is " << a.rows() << "x" << a.cols()
       << ", finite differences " << b.rows() << "x" << b.cols();
    throw std::invalid_argument(os.str());
  }
}

// True when the stencil of entry (i, j) is not smooth (see the header) and its slope jump
// explains the discrepancy |a − central| (a kink within the stencil leaves |a − central| at
// half the jump). Thresholds never go below the rounding noise of the differences.
bool KinkExplains(const FiniteDifferences& fd, int i, int j, double a, double central,
                  double tol_abs) {
  const double h = fd.step;
  const double jump = std::abs(fd.plus(i, j) + fd.minus(i, j)) / h;
  const double jump_half = std::abs(fd.plus_half(i, j) + fd.minus_half(i, j)) / (0.5 * h);
  const double central_half = (fd.plus_half(i, j) - fd.minus_half(i, j)) / h;
  const double spread = std::abs(central - central_half);
  const bool kinked = (jump > std::max(tol_abs, fd.noise) && jump_half > 0.75 * jump) ||
                      spread > std::max(0.25 * tol_abs, fd.noise);
  return kinked && std::abs(a - central) <= std::max(jump, 2.0 * spread) + fd.noise;
}

// Distance of a to the nearest one-sided slope of entry (i, j).
double OneSidedDistance(const FiniteDifferences& fd, int i, int j, double a) {
  const double h = fd.step;
  const double slopes[] = {fd.plus(i, j) / h, -fd.minus(i, j) / h, fd.plus_half(i, j) / (0.5 * h),
                           -fd.minus_half(i, j) / (0.5 * h)};
  double best = std::abs(a - slopes[0]);
  for (double s : slopes) best = std::min(best, std::abs(a - s));
  return best;
}

void Record(JacobianCheck* c, double err, const std::string& what, int i, int j, double tol) {
  if (err > c->max_rel_error || (c->worst.empty() && err > 0.0)) {
    c->max_rel_error = err;
    c->worst = Entry(what, i, j);
  }
  if (!(err <= tol)) c->pass = false;
}

}  // namespace

bool NumDiffOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(step > 0.0) || !std::isfinite(step)) return fail("numdiff step: expected > 0");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance: expected > 0");
  if (!(kink_tolerance > 0.0) || !std::isfinite(kink_tolerance)) {
    return fail("kink tolerance: expected > 0");
  }
  if (!(scale_floor >= 0.0) || !std::isfinite(scale_floor)) {
    return fail("scale floor: expected >= 0");
  }
  return true;
}

Eigen::MatrixXd FiniteDifferences::Central() const { return (plus - minus) / (2.0 * step); }

FiniteDifferences FiniteDifferences::Rows(int start, int n) const {
  FiniteDifferences out;
  out.step = step;
  out.noise = noise;
  out.plus = plus.middleRows(start, n);
  out.minus = minus.middleRows(start, n);
  out.plus_half = plus_half.middleRows(start, n);
  out.minus_half = minus_half.middleRows(start, n);
  return out;
}

FiniteDifferences NumDiff(const StateSpace& in, const StateSpace* out, const Eigen::VectorXd& x,
                          int value_size, const PointFunction& f, double step) {
  if (x.size() != in.nx()) {
    throw std::invalid_argument("NumDiff: expected a point with " + std::to_string(in.nx()) +
                                " coordinates, got " + std::to_string(x.size()));
  }
  if (!(step > 0.0)) throw std::invalid_argument("NumDiff: step must be > 0");
  const int rows = out ? out->ndx() : value_size;
  FiniteDifferences fd;
  fd.step = step;
  Eigen::MatrixXd* cols[] = {&fd.plus, &fd.minus, &fd.plus_half, &fd.minus_half};
  const double steps[] = {step, -step, 0.5 * step, -0.5 * step};
  for (Eigen::MatrixXd* m : cols) m->resize(rows, in.ndx());
  Eigen::VectorXd f0(value_size), v(value_size), xs(in.nx()), d = Eigen::VectorXd::Zero(in.ndx());
  Eigen::VectorXd diff(rows);
  f(x, &f0);
  double magnitude = f0.size() ? f0.cwiseAbs().maxCoeff() : 0.0;
  for (int j = 0; j < in.ndx(); ++j) {
    for (int s = 0; s < 4; ++s) {
      d.setZero();
      d[j] = steps[s];
      in.Integrate(x, d, xs);
      f(xs, &v);
      if (v.size()) magnitude = std::max(magnitude, v.cwiseAbs().maxCoeff());
      if (out) {
        out->Difference(f0, v, diff);
      } else {
        diff = v - f0;
      }
      cols[s]->col(j) = diff;
    }
  }
  // Rounding of the values, amplified by 1/h (generously: evaluations lose a few digits).
  fd.noise = 64.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, magnitude) / step;
  return fd;
}

void JacobianCheck::Merge(const JacobianCheck& other) {
  if (other.max_rel_error > max_rel_error || (worst.empty() && !other.worst.empty())) {
    max_rel_error = other.max_rel_error;
    worst = other.worst;
  }
  entries += other.entries;
  kinks += other.kinks;
  pass = pass && other.pass;
}

JacobianCheck CompareJacobian(const Eigen::MatrixXd& analytic, const FiniteDifferences& fd,
                              const NumDiffOptions& options, const std::string& what) {
  const Eigen::MatrixXd central = fd.Central();
  RequireSize(analytic, central, what);
  JacobianCheck c;
  c.entries = static_cast<int>(analytic.size());
  for (int i = 0; i < analytic.rows(); ++i) {
    const double row_scale =
        std::max(options.scale_floor, central.cols() ? central.row(i).cwiseAbs().maxCoeff() : 0.0);
    for (int j = 0; j < analytic.cols(); ++j) {
      const double scale =
          options.entry_scale ? std::max(options.scale_floor, std::abs(central(i, j))) : row_scale;
      const double s = scale > 0.0 ? scale : 1.0;
      const double err = std::abs(analytic(i, j) - central(i, j)) / s;
      if (err > options.tolerance && std::isfinite(analytic(i, j)) &&
          KinkExplains(fd, i, j, analytic(i, j), central(i, j), options.tolerance * s) &&
          OneSidedDistance(fd, i, j, analytic(i, j)) / s <= options.kink_tolerance) {
        ++c.kinks;
        continue;
      }
      Record(&c, std::isnan(err) ? INFINITY : err, what, i, j, options.tolerance);
    }
  }
  return c;
}

JacobianCheck CompareMatrices(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& reference,
                              const NumDiffOptions& options, const std::string& what) {
  RequireSize(analytic, reference, what);
  JacobianCheck c;
  c.entries = static_cast<int>(analytic.size());
  for (int i = 0; i < analytic.rows(); ++i) {
    const double row_scale = std::max(
        options.scale_floor, reference.cols() ? reference.row(i).cwiseAbs().maxCoeff() : 0.0);
    for (int j = 0; j < analytic.cols(); ++j) {
      const double scale = options.entry_scale
                               ? std::max(options.scale_floor, std::abs(reference(i, j)))
                               : row_scale;
      const double s = scale > 0.0 ? scale : 1.0;
      const double err = std::abs(analytic(i, j) - reference(i, j)) / s;
      Record(&c, std::isnan(err) ? INFINITY : err, what, i, j, options.tolerance);
    }
  }
  return c;
}

JacobianCheck CheckDynamics(const DynamicsModel& model, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& u, const NumDiffOptions& options) {
  auto data = model.CreateData();
  auto probe = model.CreateData();
  model.Calc(data.get(), x, u);
  model.CalcDiff(data.get(), x, u);
  const int nx = model.next_state().nx();
  JacobianCheck c = CompareJacobian(data->Fx,
                                    NumDiff(
                                        model.state(), &model.next_state(), x, nx,
                                        [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) {
                                          model.Calc(probe.get(), xx, u);
                                          *v = probe->xnext;
                                        },
                                        options.step),
                                    options, "Fx");
  if (model.nu() > 0) {
    const EuclideanSpace controls(model.nu());
    c.Merge(CompareJacobian(data->Fu,
                            NumDiff(
                                controls, &model.next_state(), u, nx,
                                [&](const Eigen::VectorXd& uu, Eigen::VectorXd* v) {
                                  model.Calc(probe.get(), x, uu);
                                  *v = probe->xnext;
                                },
                                options.step),
                            options, "Fu"));
  }
  return c;
}

JacobianCheck CheckResidual(const ResidualModel& model, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& u, const NumDiffOptions& options) {
  auto data = model.CreateData();
  auto probe = model.CreateData();
  model.Calc(data.get(), x, u);
  model.CalcDiff(data.get(), x, u);
  JacobianCheck c = CompareJacobian(data->Rx,
                                    NumDiff(
                                        model.state(), nullptr, x, model.nr(),
                                        [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) {
                                          model.Calc(probe.get(), xx, u);
                                          *v = probe->r;
                                        },
                                        options.step),
                                    options, "Rx");
  if (model.nu() > 0) {
    const EuclideanSpace controls(model.nu());
    c.Merge(CompareJacobian(data->Ru,
                            NumDiff(
                                controls, nullptr, u, model.nr(),
                                [&](const Eigen::VectorXd& uu, Eigen::VectorXd* v) {
                                  model.Calc(probe.get(), x, uu);
                                  *v = probe->r;
                                },
                                options.step),
                            options, "Ru"));
  }
  return c;
}

JacobianCheck CheckConstraint(const ConstraintModel& model, const Eigen::VectorXd& x,
                              const Eigen::VectorXd& u, const NumDiffOptions& options) {
  auto data = model.CreateData();
  auto probe = model.CreateData();
  model.Calc(data.get(), x, u);
  model.CalcDiff(data.get(), x, u);
  JacobianCheck c = CompareJacobian(data->Cx,
                                    NumDiff(
                                        model.state(), nullptr, x, model.nc(),
                                        [&](const Eigen::VectorXd& xx, Eigen::VectorXd* v) {
                                          model.Calc(probe.get(), xx, u);
                                          *v = probe->c;
                                        },
                                        options.step),
                                    options, "Cx");
  if (model.nu() > 0) {
    const EuclideanSpace controls(model.nu());
    c.Merge(CompareJacobian(data->Cu,
                            NumDiff(
                                controls, nullptr, u, model.nc(),
                                [&](const Eigen::VectorXd& uu, Eigen::VectorXd* v) {
                                  model.Calc(probe.get(), x, uu);
                                  *v = probe->c;
                                },
                                options.step),
                            options, "Cu"));
  }
  return c;
}

Eigen::VectorXd StackedWeightedResiduals(const StagewiseProblem& problem, const ProblemData& data) {
  const int n = problem.num_stages();
  int rows = 0;
  for (int k = 0; k <= n; ++k) {
    for (const auto& t : k < n ? problem.stage(k).costs : problem.terminal().costs) {
      rows += t.residual->nr();
    }
  }
  Eigen::VectorXd out(rows);
  int row = 0;
  for (int k = 0; k <= n; ++k) {
    const auto& costs = k < n ? problem.stage(k).costs : problem.terminal().costs;
    for (std::size_t t = 0; t < costs.size(); ++t) {
      const int nr = costs[t].residual->nr();
      out.segment(row, nr) =
          costs[t].weights.cwiseSqrt().cwiseProduct(data.stages[k].residuals[t]->r);
      row += nr;
    }
  }
  return out;
}

CondensedCheck CheckCondensed(const StagewiseProblem& problem, const Eigen::VectorXd& us,
                              const NumDiffOptions& options) {
  ProblemData data = CreateProblemData(problem);
  ProblemData probe = CreateProblemData(problem);
  Evaluate(problem, us, &data, true, true);
  const int nr = static_cast<int>(StackedWeightedResiduals(problem, data).size());
  const int nc = problem.nc_total();
  // One stencil for everything: [cost; √w r; c].
  const EuclideanSpace controls(problem.nu_total());
  const FiniteDifferences fd = NumDiff(
      controls, nullptr, us, 1 + nr + nc,
      [&](const Eigen::VectorXd& uu, Eigen::VectorXd* v) {
        (*v)[0] = Evaluate(problem, uu, &probe, false);
        v->segment(1, nr) = StackedWeightedResiduals(problem, probe);
        v->tail(nc) = probe.constraints;
      },
      options.step);
  CondensedCheck out;
  out.gradient = CompareJacobian(data.gradient.transpose(), fd.Rows(0, 1), options, "dJ/dU");
  const Eigen::MatrixXd jr = fd.Rows(1, nr).Central();
  out.hessian_gn = CompareMatrices(data.hessian_gn, 2.0 * jr.transpose() * jr, options, "H_gn");
  out.constraint_jacobian =
      CompareJacobian(data.constraint_jacobian, fd.Rows(1 + nr, nc), options, "dc/dU");
  return out;
}

}  // namespace spatialchain
