#include "spatialchain/sos/gradcheck.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/collision_constraint.h"

namespace spatialchain {
namespace {

std::uint32_t Fnv1a(const std::string& s) {
  std::uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

// Controls in their bounds (±1 where unbounded), some exactly at a bound.
Eigen::VectorXd RandomControls(const StagewiseProblem& p, std::mt19937& rng, int sample) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::VectorXd lo = p.StackedLowerBounds(), hi = p.StackedUpperBounds();
  Eigen::VectorXd us(p.nu_total());
  for (int k = 0; k < us.size(); ++k) {
    const double l = std::isfinite(lo[k]) ? lo[k] : std::min(-1.0, hi[k] - 2.0);
    const double h = std::isfinite(hi[k]) ? hi[k] : std::max(1.0, l + 2.0);
    const double r = uni(rng);
    us[k] = (sample + k) % 7 == 0 ? h : (sample + k) % 7 == 1 ? l : l + (h - l) * r;
  }
  return us;
}

Eigen::VectorXd RandomTangent(int n, double size, std::mt19937& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = nd(rng);
  return d.norm() > 0.0 ? Eigen::VectorXd(size * d / d.norm()) : d;
}

// Knot `stage` of a rollout at random controls, perturbed as the sample asks (header).
void KnotPoint(const StagewiseProblem& p, int stage, std::mt19937& rng, int sample,
               Eigen::VectorXd* x, Eigen::VectorXd* u) {
  const Eigen::VectorXd us = RandomControls(p, rng, sample);
  ProblemData data = CreateProblemData(p);
  Rollout(p, us, &data);
  *x = data.xs[stage];
  *u = stage < p.num_stages() ? Eigen::VectorXd(us.segment(p.control_offset(stage), p.nu(stage)))
                              : Eigen::VectorXd();
  const StateSpace& space = p.state_space(stage);
  if (sample % 4 == 1) {
    Eigen::VectorXd moved(space.nx());
    space.Integrate(*x, RandomTangent(space.ndx(), 0.1, rng), moved);
    *x = moved;
  } else if (sample % 4 == 3 && dynamic_cast<const PoseSpace*>(&space) != nullptr) {
    std::normal_distribution<double> nd(0.0, 1.0);
    Eigen::Vector4d q(nd(rng), nd(rng), nd(rng), 1e-4 * nd(rng));  // [qx qy qz qw]
    x->tail<4>() = q.normalized();
  }
}

// Moves x along a random tangent direction onto max_i c_i(x) = 0 (bisection) when the sign
// changes within 4 tangent units; up to 8 directions are tried, else x stays as it is.
void Touch(const ConstraintModel& model, const Eigen::VectorXd& u, std::mt19937& rng,
           Eigen::VectorXd* x) {
  if (model.nc() == 0) return;
  const StateSpace& space = model.state();
  auto data = model.CreateData();
  Eigen::VectorXd xt(space.nx()), d;
  auto g = [&](double t) {
    space.Integrate(*x, t * d, xt);
    model.Calc(data.get(), xt, u);
    return data->c.maxCoeff();
  };
  for (int attempt = 0; attempt < 8; ++attempt) {
    d = RandomTangent(space.ndx(), 1.0, rng);
    const bool inside = g(0.0) <= 0.0;
    for (double sign : {1.0, -1.0}) {
      double prev = 0.0;
      for (double t = 0.005; t <= 4.0; t *= 2.0) {
        if ((g(sign * t) <= 0.0) == inside) {
          prev = t;
          continue;
        }
        double a = prev, b = t;  // g(sign a) on the side of g(0), g(sign b) across
        for (int it = 0; it < 48; ++it) {
          const double m = 0.5 * (a + b);
          ((g(sign * m) <= 0.0) == inside ? a : b) = m;
        }
        space.Integrate(*x, sign * 0.5 * (a + b) * d, xt);
        *x = xt;
        return;
      }
    }
  }
}

// The SOS variants of a collision constraint (empty when its shapes do not allow them).
std::vector<std::pair<std::string, std::shared_ptr<const ConstraintModel>>> SosVariants(
    const ConstraintModel& c) {
  const AlphaModel* alpha = nullptr;
  ConvexRegion region;
  CollisionConstraintOptions o;
  Eigen::VectorXd relax;
  if (const auto* a = dynamic_cast<const AlphaCollisionConstraint*>(&c)) {
    alpha = &a->model();
    region = a->region();
    o.form = CollisionForm::kAlpha;
    o.margin = a->margin();
    relax = a->relaxation();
  } else if (const auto* f = dynamic_cast<const FacesCollisionConstraint*>(&c)) {
    alpha = &f->model();
    region = f->region();
    o = f->options();
    relax = f->relaxation();
  }
  std::vector<std::pair<std::string, std::shared_ptr<const ConstraintModel>>> out;
  if (!alpha || alpha->options().method != AlphaMethod::kClosedForm || o.smoothing > 0.0)
    return out;
  for (const PlacedShape& s : alpha->shapes()) {
    if (s.shape.polynomial_inequalities().empty()) return out;
  }
  for (const char* method : {"sos-csdp", "sos-dsdp"}) {
    auto model = std::make_shared<const AlphaModel>(alpha->shapes(), ParseAlphaMethod(method));
    out.emplace_back(c.name() + "[" + method + "]",
                     MakeCollisionConstraint(model, region, c.nu(), o, relax));
  }
  return out;
}

CheckableModel StageCheck(
    const std::string& problem, const std::string& name, int stage,
    std::shared_ptr<const StagewiseProblem> p,
    std::function<JacobianCheck(const Eigen::VectorXd&, const Eigen::VectorXd&,
                                const NumDiffOptions&)>
        check) {
  CheckableModel m;
  m.problem = problem;
  m.name = name;
  m.stage = stage;
  m.check = [p, stage, check](std::mt19937& rng, int sample, const NumDiffOptions& o,
                              Eigen::VectorXd* x, Eigen::VectorXd* u) {
    KnotPoint(*p, stage, rng, sample, x, u);
    return check(*x, *u, o);
  };
  return m;
}

CheckableModel CondensedModel(const std::string& problem, const std::string& name,
                              std::shared_ptr<const StagewiseProblem> p,
                              JacobianCheck CondensedCheck::*part) {
  CheckableModel m;
  m.problem = problem;
  m.name = name;
  m.check = [p, part](std::mt19937& rng, int sample, const NumDiffOptions& o, Eigen::VectorXd* x,
                      Eigen::VectorXd* u) {
    *x = Eigen::VectorXd();
    *u = RandomControls(*p, rng, sample);
    return CheckCondensed(*p, *u, o).*part;
  };
  return m;
}

}  // namespace

bool GradcheckOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (samples < 1) return fail("samples: expected >= 1, got " + std::to_string(samples));
  if (sos_samples < 1)
    return fail("sos samples: expected >= 1, got " + std::to_string(sos_samples));
  if (sample >= samples) {
    return fail("sample: expected < samples (" + std::to_string(samples) + "), got " +
                std::to_string(sample));
  }
  std::string w;
  if (!numdiff.IsValid(&w)) return fail(w);
  if (!sos_numdiff.IsValid(&w)) return fail("sos: " + w);
  return true;
}

std::mt19937 SampleRng(unsigned seed, const CheckableModel& model, int sample) {
  std::seed_seq seq{seed, Fnv1a(model.problem), Fnv1a(model.name),
                    static_cast<std::uint32_t>(model.stage + 1),
                    static_cast<std::uint32_t>(sample)};
  return std::mt19937(seq);
}

namespace {

// `touch` finds the boundary points (an SOS variant uses its closed-form twin: same boundary
// for the exact kinks, without hundreds of SDPs).
CheckableModel MakeConstraintCheck(const std::string& problem, const std::string& name, int stage,
                                   std::shared_ptr<const ConstraintModel> model,
                                   std::shared_ptr<const ConstraintModel> touch,
                                   PointSampler sampler, bool sos) {
  CheckableModel m;
  m.problem = problem;
  m.name = name;
  m.stage = stage;
  m.sos = sos;
  m.check = [model, touch, sampler](std::mt19937& rng, int sample, const NumDiffOptions& o,
                                    Eigen::VectorXd* x, Eigen::VectorXd* u) {
    sampler(rng, sample, x, u);
    if (sample % 4 == 2) Touch(*touch, *u, rng, x);
    return CheckConstraint(*model, *x, *u, o);
  };
  return m;
}

}  // namespace

CheckableModel ConstraintCheck(const std::string& problem, const std::string& name, int stage,
                               std::shared_ptr<const ConstraintModel> model, PointSampler sampler,
                               bool sos) {
  return MakeConstraintCheck(problem, name, stage, model, model, std::move(sampler), sos);
}

std::vector<CheckableModel> ProblemModels(const std::string& problem_name,
                                          std::shared_ptr<const StagewiseProblem> problem,
                                          const GradcheckOptions& options) {
  const auto p = problem;
  const int n = p->num_stages();
  std::vector<CheckableModel> out;
  for (int k = 0; k <= n; ++k) {
    if (k < n) {
      auto dyn = p->stage(k).dynamics;
      out.push_back(
          StageCheck(problem_name, "propagation", k, p,
                     [dyn](const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                           const NumDiffOptions& o) { return CheckDynamics(*dyn, x, u, o); }));
    }
    for (const CostTerm& t : k < n ? p->stage(k).costs : p->terminal().costs) {
      auto res = t.residual;
      out.push_back(
          StageCheck(problem_name, "residual/" + t.name, k, p,
                     [res](const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                           const NumDiffOptions& o) { return CheckResidual(*res, x, u, o); }));
    }
    for (const auto& c : k < n ? p->stage(k).constraints : p->terminal().constraints) {
      std::vector<std::pair<std::string, std::shared_ptr<const ConstraintModel>>> variants = {
          {c->name(), c}};
      if (options.sos) {
        for (auto& v : SosVariants(*c)) variants.push_back(std::move(v));
      }
      for (std::size_t v = 0; v < variants.size(); ++v) {
        PointSampler sampler = [p, k](std::mt19937& rng, int sample, Eigen::VectorXd* x,
                                      Eigen::VectorXd* u) { KnotPoint(*p, k, rng, sample, x, u); };
        out.push_back(MakeConstraintCheck(problem_name, "constraint/" + variants[v].first, k,
                                          variants[v].second, c, sampler, v > 0));
      }
    }
  }
  out.push_back(CondensedModel(problem_name, "gradient", p, &CondensedCheck::gradient));
  out.push_back(
      CondensedModel(problem_name, "gauss_newton_hessian", p, &CondensedCheck::hessian_gn));
  if (p->nc_total() > 0) {
    out.push_back(CondensedModel(problem_name, "constraint_jacobian", p,
                                 &CondensedCheck::constraint_jacobian));
  }
  return out;
}

GradcheckReport RunGradcheck(const std::vector<CheckableModel>& models,
                             const GradcheckOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("RunGradcheck: " + why);
  GradcheckReport report;
  for (const CheckableModel& m : models) {
    ModelReport r;
    r.problem = m.problem;
    r.name = m.name;
    r.stage = m.stage;
    const int count = m.sos ? std::min(options.samples, options.sos_samples) : options.samples;
    const NumDiffOptions& o = m.sos ? options.sos_numdiff : options.numdiff;
    for (int i = 0; i < count; ++i) {
      if (options.sample >= 0 && i != options.sample) continue;
      std::mt19937 rng = SampleRng(options.seed, m, i);
      Eigen::VectorXd x, u;
      JacobianCheck c;
      try {
        c = m.check(rng, i, o, &x, &u);
      } catch (const std::exception& e) {
        c.pass = false;
        c.max_rel_error = INFINITY;
        c.worst = std::string("error: ") + e.what();
      }
      ++r.samples;
      r.kinks += c.kinks;
      if (r.worst_sample < 0 || c.max_rel_error > r.max_rel_error || (r.pass && !c.pass)) {
        r.max_rel_error = c.max_rel_error;
        r.worst_sample = i;
        r.worst_entry = c.worst;
        r.worst_x = x;
        r.worst_u = u;
      }
      r.pass = r.pass && c.pass;
    }
    report.pass = report.pass && r.pass;
    report.models.push_back(std::move(r));
  }
  return report;
}

}  // namespace spatialchain
