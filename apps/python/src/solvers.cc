// Solvers: every registered backend on a Problem, with options, warm starts and a result
// object; the GIL is released while a backend runs.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "problem_handle.h"
#include "spatialchain/solvers/solver.h"

namespace spatialchain::python {
namespace {

using SolverPtr = std::shared_ptr<Solver>;

const std::vector<std::string>& CommonOptionNames() {
  static const std::vector<std::string> names = {"constraint_tolerance",
                                                 "stationarity_tolerance",
                                                 "cost_change_tolerance",
                                                 "max_iterations",
                                                 "time_limit_s",
                                                 "warm_start",
                                                 "verbosity",
                                                 "profile"};
  return names;
}

// Backend option text: numbers as the shortest round-trip decimal, bools as 1 / 0 (the
// backends read switches as numbers), strings as they are.
std::string OptionText(const py::handle& v, const std::string& field) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "1" : "0";
  if (py::isinstance<py::int_>(v)) return std::string(py::str(v));
  if (py::isinstance<py::float_>(v)) return std::string(py::repr(v));
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  throw std::invalid_argument(field + ": expected a number, bool or string, got " +
                              std::string(py::str(py::repr(v))));
}

bool BoolOption(const py::handle& v, const std::string& field) {
  if (!py::isinstance<py::bool_>(v)) {
    throw std::invalid_argument(field + ": expected True or False, got " +
                                std::string(py::str(py::repr(v))));
  }
  return v.cast<bool>();
}

int IntOption(const py::handle& v, const std::string& field) {
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
    throw std::invalid_argument(field + ": expected an integer, got " +
                                std::string(py::str(py::repr(v))));
  }
  return v.cast<int>();
}

std::string Joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// {"max_iterations": 50, "mu_init": 1e-5, "ipopt.hessian": "gauss-newton", …}: common keys,
// then this backend's own names (with or without "<id>."), then other backends' "<id>.<name>".
SolverOptions ParseOptions(const py::dict& d, const Solver& solver) {
  SolverOptions o;
  const std::vector<std::string> own = solver.OptionNames();
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    const std::string field = "options['" + key + "']";
    const py::handle v = item.second;
    if (key == "constraint_tolerance")
      o.constraint_tolerance = NumberArg(v, field);
    else if (key == "stationarity_tolerance")
      o.stationarity_tolerance = NumberArg(v, field);
    else if (key == "cost_change_tolerance")
      o.cost_change_tolerance = NumberArg(v, field);
    else if (key == "max_iterations")
      o.max_iterations = IntOption(v, field);
    else if (key == "time_limit_s")
      o.time_limit_s = NumberArg(v, field);
    else if (key == "warm_start")
      o.warm_start = BoolOption(v, field);
    else if (key == "verbosity")
      o.verbosity = IntOption(v, field);
    else if (key == "profile")
      o.profile = BoolOption(v, field);
    else if (key.find('.') != std::string::npos)
      o.backend[key] = OptionText(v, field);
    else if (std::find(own.begin(), own.end(), key) != own.end()) {
      o.backend[solver.id() + "." + key] = OptionText(v, field);
    } else {
      throw std::invalid_argument("options: unknown key '" + key +
                                  "' (common: " + Joined(CommonOptionNames()) + "; " + solver.id() +
                                  ": " + (own.empty() ? std::string("none") : Joined(own)) + ")");
    }
  }
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("options: " + why);
  CheckBackendOptions(o);
  return o;
}

// warm_start: None, a WarmStart, a SolveResult (its warm start) or stacked controls.
WarmStart WarmStartArg(const py::handle& w, int nu, bool* given) {
  *given = !w.is_none();
  if (w.is_none()) return {};
  if (py::isinstance<WarmStart>(w)) return w.cast<WarmStart>();
  if (py::isinstance<SolveResult>(w)) return w.cast<const SolveResult&>().warm_start;
  WarmStart out;
  out.us = VectorArg(w, "warm_start", nu);
  return out;
}

SolveResult RunSolve(const Solver& solver, const ProblemHandle& h, const py::dict& options,
                     const py::object& initial_guess, const py::object& warm_start) {
  const SolverOptions o = ParseOptions(options, solver);
  const std::shared_ptr<const StagewiseProblem> problem = h.problem;
  const int nu = problem->nu_total();
  bool has_warm = false;
  const WarmStart warm = WarmStartArg(warm_start, nu, &has_warm);
  Eigen::VectorXd guess;
  if (!initial_guess.is_none()) {
    guess = VectorArg(initial_guess, "initial_guess", nu);
  } else if (has_warm && warm.us.size() == nu) {
    guess = warm.us;  // a warm start without a guess starts from its controls
  } else {
    guess = h.initial_guess;
  }
  SolveResult result;
  {
    py::gil_scoped_release release;
    result = solver.Solve(*problem, guess, o, has_warm ? &warm : nullptr);
  }
  // Bad input is an exception in Python (the C++ API reports it as a status).
  if (result.status == SolveStatus::kInvalidInput) {
    throw std::invalid_argument(solver.id() + ": " + result.message);
  }
  return result;
}

SolverPtr Make(const std::string& id) { return SolverPtr(MakeSolver(id)); }

py::tuple Supports(const Solver& s, const ProblemHandle& h) {
  std::string why;
  const bool ok = s.Supports(*h.problem, &why);
  return py::make_tuple(ok, why);
}

Eigen::MatrixXd Poses(const SolveResult& r) {
  if (r.xs.empty()) return Eigen::MatrixXd();
  Eigen::MatrixXd out(static_cast<int>(r.xs.size()), r.xs[0].size());
  for (std::size_t k = 0; k < r.xs.size(); ++k) {
    if (r.xs[k].size() == out.cols()) out.row(static_cast<int>(k)) = r.xs[k].transpose();
  }
  return out;
}

void BindResult(py::module_& m) {
  py::class_<WarmStart>(m, "WarmStart",
                        "Primal and dual state of a solve (SolveResult.warm_start), for the next "
                        "solve of a problem of the same structure.")
      .def_property_readonly("controls", [](const WarmStart& w) { return w.us; })
      .def_property_readonly("constraint_multipliers",
                             [](const WarmStart& w) { return w.constraint_multipliers; })
      .def_property_readonly("bound_multipliers",
                             [](const WarmStart& w) { return w.bound_multipliers; })
      .def_property_readonly("scalars", [](const WarmStart& w) { return w.scalars; })
      .def_property_readonly("empty", &WarmStart::empty);

  py::class_<SolveResult>(m, "SolveResult")
      .def_property_readonly("backend", [](const SolveResult& r) { return r.solver_id; })
      .def_property_readonly(
          "status", [](const SolveResult& r) { return std::string(ToString(r.status)); },
          "solved, iteration_limit, time_limit, infeasible, numerical_failure, "
          "unsupported, invalid_input or unavailable.")
      .def_property_readonly("solved", &SolveResult::solved)
      .def_property_readonly("message", [](const SolveResult& r) { return r.message; })
      .def_property_readonly("controls", [](const SolveResult& r) { return r.us; })
      .def_property_readonly("poses", &Poses, "Rolled-out knots x_0 .. x_N, (N+1) x 7.")
      .def_property_readonly("cost", [](const SolveResult& r) { return r.cost; })
      .def_property_readonly(
          "violation", [](const SolveResult& r) { return r.max_violation; },
          "max(0, c_i) and bound violation, measured by the problem itself.")
      .def_property_readonly("stationarity", [](const SolveResult& r) { return r.stationarity; })
      .def_property_readonly("iterations", [](const SolveResult& r) { return r.iterations; })
      .def_property_readonly(
          "time", [](const SolveResult& r) { return r.solve_time_s; },
          "Wall time of the backend's solve [s].")
      .def_property_readonly("function_evaluations",
                             [](const SolveResult& r) { return r.function_evaluations; })
      .def_property_readonly("derivative_evaluations",
                             [](const SolveResult& r) { return r.derivative_evaluations; })
      .def_property_readonly(
          "callback_time", [](const SolveResult& r) { return r.callback_time_s; },
          "Time in the problem's evaluations [s] (options profile=True), else -1.")
      .def_property_readonly("details", [](const SolveResult& r) { return r.details; })
      .def_property_readonly("warm_start", [](const SolveResult& r) { return r.warm_start; })
      .def("report", &SolveResult::FullReport)
      .def("__repr__", [](const SolveResult& r) {
        return "<spatialchain.SolveResult " + r.BriefReport() + ">";
      });
}

}  // namespace

void BindSolvers(py::module_& m) {
  BindResult(m);
  py::class_<Solver, SolverPtr>(m, "Solver",
                                "One backend object; it keeps its set-up between solves (steady "
                                "state), as `solve(..., solver=...)` does.")
      .def(py::init(&Make), py::arg("backend") = "alddp")
      .def_property_readonly("id", &Solver::id)
      .def_property_readonly("available", &Solver::available)
      .def_property_readonly("option_names", &Solver::OptionNames)
      .def("supports", &Supports, py::arg("problem"), "(supported, reason).")
      .def("solve", &RunSolve, py::arg("problem"), py::arg("options") = py::dict(),
           py::arg("initial_guess") = py::none(), py::arg("warm_start") = py::none());

  m.def("backends", &SolverIds,
        "Every backend id of this build: alddp, ipopt, ipopt-ss, ceres, nlopt.");
  m.def(
      "solve",
      [](const ProblemHandle& h, const std::string& backend, const py::dict& options,
         const py::object& initial_guess, const py::object& warm_start) {
        const SolverPtr s = Make(backend);
        return RunSolve(*s, h, options, initial_guess, warm_start);
      },
      py::arg("problem"), py::arg("backend") = "alddp", py::arg("options") = py::dict(),
      py::arg("initial_guess") = py::none(), py::arg("warm_start") = py::none(),
      R"(Solves `problem` with a fresh object of `backend`.

options: common keys constraint_tolerance, stationarity_tolerance, cost_change_tolerance,
max_iterations, time_limit_s, warm_start, verbosity, profile; the backend's own options by name
("mu_init") or as "<backend>.<name>" (bools as 1 / 0). Bad options or guesses raise ValueError;
numerical outcomes are the result's status. initial_guess: stacked controls (default: the problem's,
or the warm start's controls). warm_start: a SolveResult, its .warm_start, or controls.)");
}

}  // namespace spatialchain::python
