// Problems: the spatial-chain problem of one control tick from a robot, a measured
// configuration, targets, weights and constraints (half-spaces, regions in a collision form);
// cost, constraints and their derivatives as numpy arrays.
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "problem_handle.h"
#include "spatialchain/compare/problem_sets.h"
#include "spatialchain/formulation/spatial_chain.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/collision_constraint.h"
#include "spatialchain/sos/region.h"

namespace spatialchain::python {
namespace {

using RobotPtr = std::shared_ptr<RobotModel>;
using HandlePtr = std::shared_ptr<ProblemHandle>;

PoseComponents ParseComponents(const std::string& text, const std::string& field) {
  if (text == "position") return PoseComponents::kPosition;
  if (text == "orientation") return PoseComponents::kOrientation;
  if (text == "both") return PoseComponents::kBoth;
  throw std::invalid_argument(field + ": expected 'position', 'orientation' or 'both', got '" +
                              text + "'");
}

// The knot of a constraint or target: "knot" (1 … N) or "body" (a body name).
int KnotOf(const RobotModel& robot, const py::dict& d, const std::string& field) {
  const py::object knot = DictGet(d, "knot"), body = DictGet(d, "body");
  if (knot.is_none() == body.is_none()) {
    throw std::invalid_argument(field + ": expected exactly one of 'knot' (1.." +
                                std::to_string(robot.num_stages()) + ") or 'body' (a body name)");
  }
  if (!knot.is_none()) {
    if (!py::isinstance<py::int_>(knot) || py::isinstance<py::bool_>(knot)) {
      throw std::invalid_argument(field + ".knot: expected an integer");
    }
    const int k = knot.cast<int>();
    if (k < 1 || k > robot.num_stages()) {
      throw std::invalid_argument(field + ".knot: expected 1.." +
                                  std::to_string(robot.num_stages()) + ", got " +
                                  std::to_string(k));
    }
    return k;
  }
  const std::string name = StringArg(body, field + ".body");
  std::string known;
  for (std::size_t b = 0; b < robot.bodies.size(); ++b) {
    if (robot.bodies[b].name == name) return RobotModel::BodyKnot(static_cast<int>(b));
    known += (known.empty() ? "" : ", ") + robot.bodies[b].name;
  }
  throw std::invalid_argument(field + ".body: no body '" + name + "' (bodies: " + known + ")");
}

PoseTarget Target(const py::handle& pose, const py::handle& weights, const std::string& components,
                  const std::string& field) {
  PoseTarget t;
  t.pose = PoseArg(pose, field + ".pose");
  t.components = ParseComponents(components, field + ".components");
  const int n = t.components == PoseComponents::kBoth ? 6 : 3;
  t.weights =
      weights.is_none() ? Eigen::VectorXd::Ones(n) : VectorArg(weights, field + ".weights", n);
  if ((t.weights.array() < 0.0).any()) {
    throw std::invalid_argument(field + ".weights: expected entries >= 0");
  }
  return t;
}

PoseTarget TargetFromDict(const py::dict& d, const std::string& field) {
  RejectUnknownKeys(d, {"knot", "body", "pose", "weights", "components"}, field);
  if (!d.contains("pose")) throw std::invalid_argument(field + ": missing 'pose'");
  const py::object comp = DictGet(d, "components");
  return Target(d["pose"], DictGet(d, "weights"),
                comp.is_none() ? "both" : StringArg(comp, field + ".components"), field);
}

py::dict AsDict(const py::handle& h, const std::string& field) {
  if (!py::isinstance<py::dict>(h)) throw std::invalid_argument(field + ": expected a dict");
  return py::reinterpret_borrow<py::dict>(h);
}

void AddHalfSpace(const RobotModel& robot, const py::dict& d, const std::string& field,
                  SpatialChainTask* task) {
  RejectUnknownKeys(d, {"knot", "body", "normal", "offset", "point", "label"}, field);
  const int knot = KnotOf(robot, d, field);
  if (!d.contains("normal") || !d.contains("offset")) {
    throw std::invalid_argument(field +
                                ": expected 'normal' and 'offset' (n.(p + R point) <= offset)");
  }
  const Eigen::Vector3d n = Vector3Arg(d["normal"], field + ".normal");
  const double offset = NumberArg(d["offset"], field + ".offset");
  const py::object point = DictGet(d, "point");
  const Eigen::Vector3d p =
      point.is_none() ? Eigen::Vector3d::Zero() : Vector3Arg(point, field + ".point");
  const py::object label = DictGet(d, "label");
  task->constraints.push_back(
      {knot, std::make_shared<HalfSpaceConstraint>(
                 n, offset, p, ChainConstraintNu(robot, knot),
                 label.is_none() ? "halfspace" : StringArg(label, field + ".label"))});
}

// A region: "A", "b" (and "center"), or "region" = any object with attributes A, b, center
// (spatialchain.free_region's result).
ConvexRegion RegionOf(const py::dict& d, const std::string& field) {
  py::object A = DictGet(d, "A"), b = DictGet(d, "b"), c = DictGet(d, "center");
  const py::object r = DictGet(d, "region");
  if (!r.is_none()) {
    if (!A.is_none() || !b.is_none()) {
      throw std::invalid_argument(field + ": expected 'region' or 'A' and 'b', not both");
    }
    A = r.attr("A");
    b = r.attr("b");
    if (c.is_none() && py::hasattr(r, "center")) c = r.attr("center");
  }
  if (A.is_none() || b.is_none()) {
    throw std::invalid_argument(field + ": expected 'A' (m x 3) and 'b' (m), or 'region'");
  }
  const Eigen::MatrixXd AA = MatrixArg(A, field + ".A", -1, 3);
  const Eigen::VectorXd bb = VectorArg(b, field + ".b", static_cast<int>(AA.rows()));
  try {
    if (c.is_none()) return ConvexRegion::FromHalfspaces(AA, bb);
    return ConvexRegion::FromHalfspaces(AA, bb, Vector3Arg(c, field + ".center"));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(field + ": " + e.what());
  }
}

void AddRegion(const RobotModel& robot, const py::dict& d, const std::string& field,
               SpatialChainTask* task) {
  RejectUnknownKeys(d,
                    {"knot", "body", "A", "b", "center", "region", "form", "margin", "smoothing",
                     "method", "shapes"},
                    field);
  const int knot = KnotOf(robot, d, field);
  const int body = knot - 3;
  std::vector<PlacedShape> shapes;
  const py::object specs = DictGet(d, "shapes");
  if (specs.is_none()) {
    if (body < 0) {
      throw std::invalid_argument(field + ": knot " + std::to_string(knot) +
                                  " is a virtual base knot without shapes; give 'shapes'");
    }
    shapes = robot.bodies[body].shapes;
    if (shapes.empty()) {
      throw std::invalid_argument(field + ": body '" + robot.bodies[body].name +
                                  "' has no shapes; give 'shapes'");
    }
  } else {
    for (const auto& s : specs) {
      shapes.push_back({"", "python", Shape::Parse(StringArg(s, field + ".shapes")),
                        Eigen::Isometry3d::Identity()});
    }
  }
  CollisionConstraintOptions options;
  options.form = ParseCollisionForm(
      DictGet(d, "form").is_none() ? "vertices" : StringArg(d["form"], field + ".form"));
  if (d.contains("margin")) options.margin = NumberArg(d["margin"], field + ".margin");
  if (d.contains("smoothing")) options.smoothing = NumberArg(d["smoothing"], field + ".smoothing");
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(field + ": " + why);
  const AlphaOptions alpha = ParseAlphaMethod(
      DictGet(d, "method").is_none() ? "closed" : StringArg(d["method"], field + ".method"));
  auto model = std::make_shared<const AlphaModel>(shapes, alpha);
  task->constraints.push_back(
      {knot, MakeCollisionConstraint(model, RegionOf(d, field), ChainConstraintNu(robot, knot),
                                     options)});
}

// Problem(robot, config, ...) — the keyword arguments of the Python constructor.
HandlePtr MakeProblem(const RobotPtr& robot, const py::handle& config, double dt,
                      const py::object& tool_target, const py::object& tool_weights,
                      const std::string& tool_components, const py::object& knot_targets,
                      const py::object& control_reference, const py::object& control_weights,
                      const py::object& halfspaces, const py::object& regions,
                      const py::object& initial_guess) {
  const RobotModel& r = *robot;
  const ChainConfiguration c = ConfigArg(r, config);
  SpatialChainTask task;
  task.dt = dt;
  if (!tool_target.is_none()) {
    task.tool_target = py::isinstance<py::dict>(tool_target)
                           ? TargetFromDict(AsDict(tool_target, "tool_target"), "tool_target")
                           : Target(tool_target, tool_weights, tool_components, "tool_target");
  }
  if (!knot_targets.is_none()) {
    task.knot_targets.resize(r.num_stages() + 1);
    int i = 0;
    for (const auto& h : knot_targets) {
      const std::string field = "knot_targets[" + std::to_string(i++) + "]";
      const py::dict d = AsDict(h, field);
      task.knot_targets[KnotOf(r, d, field)] = TargetFromDict(d, field);
    }
  }
  const int n = r.num_stages();
  if (!control_reference.is_none())
    task.control_reference = VectorArg(control_reference, "control_reference", n);
  if (!control_weights.is_none())
    task.control_weights = VectorArg(control_weights, "control_weights", n);
  if (!halfspaces.is_none()) {
    int i = 0;
    for (const auto& h : halfspaces) {
      const std::string field = "halfspaces[" + std::to_string(i++) + "]";
      AddHalfSpace(r, AsDict(h, field), field, &task);
    }
  }
  if (!regions.is_none()) {
    int i = 0;
    for (const auto& h : regions) {
      const std::string field = "regions[" + std::to_string(i++) + "]";
      AddRegion(r, AsDict(h, field), field, &task);
    }
  }
  auto problem = std::make_shared<const StagewiseProblem>(BuildSpatialChainProblem(r, c, task));
  Eigen::VectorXd guess;
  if (!initial_guess.is_none())
    guess = VectorArg(initial_guess, "initial_guess", problem->nu_total());
  return std::make_shared<ProblemHandle>(problem, "problem", "", guess, true);
}

const Eigen::VectorXd Controls(const ProblemHandle& h, const py::handle& us) {
  return VectorArg(us, "us", h.problem->nu_total());
}

// Knots as an (N+1) x nx array (every knot of the spatial chain is a pose).
Eigen::MatrixXd KnotRows(const std::vector<Eigen::VectorXd>& xs) {
  Eigen::MatrixXd out(static_cast<int>(xs.size()), xs.empty() ? 0 : xs[0].size());
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (xs[k].size() != out.cols()) {
      throw std::runtime_error("knots of different sizes cannot form one array");
    }
    out.row(static_cast<int>(k)) = xs[k].transpose();
  }
  return out;
}

double Cost(ProblemHandle& h, const py::handle& us) {
  return Evaluate(*h.problem, Controls(h, us), &h.data, false);
}

py::dict EvaluateDict(ProblemHandle& h, const py::handle& us, bool derivatives) {
  const Eigen::VectorXd u = Controls(h, us);
  py::dict out;
  out["cost"] = Evaluate(*h.problem, u, &h.data, derivatives, derivatives);
  out["constraints"] = h.data.constraints;
  out["violation"] = MaxConstraintViolation(h.data);
  out["knots"] = KnotRows(h.data.xs);
  if (derivatives) {
    out["gradient"] = h.data.gradient;
    out["hessian_gn"] = h.data.hessian_gn;
    out["constraint_jacobian"] = h.data.constraint_jacobian;
  }
  return out;
}

// Per stage (and the terminal, last): propagation, cost and constraint derivatives.
py::list StageDerivatives(ProblemHandle& h, const py::handle& us) {
  const Eigen::VectorXd u = Controls(h, us);
  Evaluate(*h.problem, u, &h.data, true, false);
  py::list out;
  const int n = h.problem->num_stages();
  for (int k = 0; k <= n; ++k) {
    const StageData& sd = h.data.stages[k];
    py::dict d;
    d["stage"] = k;
    d["terminal"] = k == n;
    d["x"] = h.data.xs[k];
    d["u"] = k < n ? Eigen::VectorXd(u.segment(h.problem->control_offset(k), h.problem->nu(k)))
                   : Eigen::VectorXd();
    d["cost"] = sd.cost;
    d["Lx"] = sd.Lx;
    d["Lu"] = sd.Lu;
    d["Lxx"] = sd.Lxx;
    d["Luu"] = sd.Luu;
    d["Lux"] = sd.Lux;
    d["c"] = sd.c;
    d["Cx"] = sd.Cx;
    d["Cu"] = sd.Cu;
    if (sd.dynamics) {
      d["x_next"] = sd.dynamics->xnext;
      d["Fx"] = sd.dynamics->Fx;
      d["Fu"] = sd.dynamics->Fu;
    }
    out.append(d);
  }
  return out;
}

py::list ProblemSet(const RobotPtr& robot, const std::string& set) {
  py::list out;
  for (NamedProblem& p : MakeProblemSet(*robot, set)) {
    out.append(std::make_shared<ProblemHandle>(p.problem, p.name, p.description, p.initial_guess,
                                               p.expect_feasible));
  }
  return out;
}

constexpr char kProblemDoc[] = R"(The spatial-chain problem of one control tick.

Problem(robot, config, dt=0.05, tool_target=None, tool_weights=None, tool_components="both",
        knot_targets=None, control_reference=None, control_weights=None, halfspaces=None,
        regions=None, initial_guess=None)

tool_target: a pose (7 or 4x4) tracked by the tool frame with tool_weights (6 for "both", 3 for
"position"/"orientation"; default ones), or a dict {pose, weights, components}.
knot_targets: dicts {knot | body, pose, weights, components}.
control_reference, control_weights: one entry per stage (defaults 0 and 1e-3).
halfspaces: dicts {knot | body, normal, offset, point=(0,0,0), label}: n.(p + R point) <= offset.
regions: dicts {knot | body, A, b, center | region, form="vertices" (alpha|faces|vertices),
margin=0, smoothing=0, method="closed" (closed|sos-csdp|sos-dsdp), shapes=the body's}.
Controls us are stacked: base v_x, v_y, omega, then the joint rates.)";

// The evaluation methods: cost, constraints and their derivatives at stacked controls.
void BindEvaluation(py::class_<ProblemHandle, HandlePtr>* cls) {
  cls->def("cost", &Cost, py::arg("us"), "Total cost at the stacked controls us.")
      .def(
          "constraints",
          [](ProblemHandle& h, const py::handle& us) {
            EvaluateDict(h, us, false);
            return h.data.constraints;
          },
          py::arg("us"), "Stacked constraint values c(us) (feasible: all <= 0).")
      .def(
          "violation",
          [](ProblemHandle& h, const py::handle& us) {
            Cost(h, us);
            return MaxConstraintViolation(h.data);
          },
          py::arg("us"), "max(0, max_i c_i).")
      .def(
          "knots",
          [](ProblemHandle& h, const py::handle& us) {
            Rollout(*h.problem, Controls(h, us), &h.data);
            return KnotRows(h.data.xs);
          },
          py::arg("us"), "Rolled-out knots x_0 .. x_N, (N+1) x 7.")
      .def(
          "gradient",
          [](ProblemHandle& h, const py::handle& us) {
            Evaluate(*h.problem, Controls(h, us), &h.data, true, true);
            return h.data.gradient;
          },
          py::arg("us"), "dJ/dU (condensed: through the rollout).")
      .def(
          "hessian_gn",
          [](ProblemHandle& h, const py::handle& us) {
            Evaluate(*h.problem, Controls(h, us), &h.data, true, true);
            return h.data.hessian_gn;
          },
          py::arg("us"), "Gauss-Newton d2J/dU2.")
      .def(
          "constraint_jacobian",
          [](ProblemHandle& h, const py::handle& us) {
            Evaluate(*h.problem, Controls(h, us), &h.data, true, true);
            return h.data.constraint_jacobian;
          },
          py::arg("us"), "dc/dU, nc x nu.")
      .def("evaluate", &EvaluateDict, py::arg("us"), py::arg("derivatives") = true,
           "dict: cost, constraints, violation, knots and (derivatives) gradient, hessian_gn, "
           "constraint_jacobian.")
      .def("stage_derivatives", &StageDerivatives, py::arg("us"),
           "Per stage and terminal: x, u, cost, Lx, Lu, Lxx, Luu, Lux, c, Cx, Cu and (stages) "
           "x_next, Fx, Fu, in the knots' tangent spaces [dp world; dtheta body].");
}

}  // namespace

void BindProblem(py::module_& m) {
  py::class_<ProblemHandle, HandlePtr> cls(m, "Problem", kProblemDoc);
  cls.def(py::init(&MakeProblem), py::arg("robot"), py::arg("config"), py::kw_only(),
          py::arg("dt") = 0.05, py::arg("tool_target") = py::none(),
          py::arg("tool_weights") = py::none(), py::arg("tool_components") = "both",
          py::arg("knot_targets") = py::none(), py::arg("control_reference") = py::none(),
          py::arg("control_weights") = py::none(), py::arg("halfspaces") = py::none(),
          py::arg("regions") = py::none(), py::arg("initial_guess") = py::none())
      .def_readonly("name", &ProblemHandle::name)
      .def_readonly("description", &ProblemHandle::description)
      .def_readonly("expect_feasible", &ProblemHandle::expect_feasible)
      .def_property_readonly("initial_guess",
                             [](const ProblemHandle& h) { return h.initial_guess; })
      .def_property_readonly("num_stages",
                             [](const ProblemHandle& h) { return h.problem->num_stages(); })
      .def_property_readonly(
          "nu", [](const ProblemHandle& h) { return h.problem->nu_total(); },
          "Number of stacked controls.")
      .def_property_readonly(
          "nc", [](const ProblemHandle& h) { return h.problem->nc_total(); },
          "Number of constraint rows c <= 0.")
      .def_property_readonly("x0", [](const ProblemHandle& h) { return h.problem->x0(); })
      .def_property_readonly("lower",
                             [](const ProblemHandle& h) { return h.problem->StackedLowerBounds(); })
      .def_property_readonly("upper",
                             [](const ProblemHandle& h) { return h.problem->StackedUpperBounds(); })
      .def_property_readonly("constraint_names",
                             [](const ProblemHandle& h) { return h.problem->ConstraintRowNames(); })
      .def_property_readonly("stage_names", [](const ProblemHandle& h) {
        std::vector<std::string> names;
        for (const auto& s : h.problem->stages()) names.push_back(s.name);
        return names;
      });
  BindEvaluation(&cls);
  cls.def("__repr__", [](const ProblemHandle& h) {
    return "<spatialchain.Problem '" + h.name + "': " + std::to_string(h.problem->num_stages()) +
           " stages, nu " + std::to_string(h.problem->nu_total()) + ", nc " +
           std::to_string(h.problem->nc_total()) + ">";
  });

  m.def("problem_set", &ProblemSet, py::arg("robot"), py::arg("set") = "default",
        "The named problems of `spatialchain compare` for this robot: 'default' (reach, bounds, "
        "halfspaces, infeasible_start, out_of_reach) or 'collision' (collision_alpha, _faces, "
        "_vertices); each with name, description and initial_guess.");
  m.def("problem_set_names", &ProblemSetNames);
}

}  // namespace spatialchain::python
