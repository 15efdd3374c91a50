// Closed loop: one episode of a scenario (with key-path overrides) or a protocol experiment,
// returned as a summary dict and the step / episode log as numpy arrays.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "spatialchain/sim/episode.h"
#include "spatialchain/sim/experiment.h"
#include "spatialchain/sim/scenario.h"
#include "yaml_text.h"

namespace spatialchain::python {
namespace {

// One numpy column from a log: getter(row) for every row.
template <typename T, typename Row, typename Get>
py::array_t<T> Column(const std::vector<Row>& rows, Get get) {
  py::array_t<T> out(static_cast<py::ssize_t>(rows.size()));
  auto view = out.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < rows.size(); ++i) view(static_cast<py::ssize_t>(i)) = get(rows[i]);
  return out;
}

template <typename Row, typename Get>
py::array StringColumn(const std::vector<Row>& rows, Get get) {
  py::list l;
  for (const Row& r : rows) l.append(get(r));
  return py::module_::import("numpy").attr("array")(l, "str");
}

py::dict Summary(const EpisodeResult& r) {
  py::dict d;
  d["scenario"] = r.scenario;
  d["controller"] = r.controller;
  d["backend"] = r.backend;
  d["success"] = r.success;
  d["contact"] = r.contact;
  d["termination"] = r.termination;
  d["time_s"] = r.time;
  d["path_length_m"] = r.path_length;
  d["min_clearance_m"] = r.min_clearance;
  d["step_p50_ms"] = r.step_p50_ms;
  d["step_p99_ms"] = r.step_p99_ms;
  d["solve_p50_ms"] = r.solve_p50_ms;
  d["planning_ms"] = r.planning_ms;
  d["steps"] = r.steps;
  d["solve_failures"] = r.solve_failures;
  d["stops"] = r.stops;
  d["stages_reached"] = r.stages_reached;
  d["overruns"] = r.overruns;
  d["stuck_events"] = r.stuck_events;
  d["stuck_time_s"] = r.stuck_time;
  d["goal_distance_m"] = r.goal_distance;
  d["slack_ticks"] = r.slack_ticks;
  d["max_plan_slack_m"] = r.max_plan_slack;
  d["velocity_clips"] = r.velocity_clips;
  d["position_clips"] = r.position_clips;
  d["contact_kind"] = r.contact_kind;
  d["contact_body"] = r.contact_body;
  d["contact_link"] = r.contact_link;
  d["contact_obstacle"] = r.contact_obstacle;
  d["contact_time_s"] = r.contact_time;
  d["checked_intervals"] = r.checked_intervals;
  d["ground_truth_ms"] = r.ground_truth_ms;
  d["final_config"] = ConfigArray(r.final_config);
  return d;
}

// Rows of per-step vectors (q, u) as a (T, n) array; rows of another size are NaN.
template <typename Get>
Eigen::MatrixXd VectorRows(const std::vector<StepRecord>& log, Get get) {
  const int n = log.empty() ? 0 : static_cast<int>(get(log[0]).size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(static_cast<int>(log.size()), n, NAN);
  for (std::size_t i = 0; i < log.size(); ++i) {
    const Eigen::VectorXd& v = get(log[i]);
    if (v.size() == n) out.row(static_cast<int>(i)) = v.transpose();
  }
  return out;
}

py::dict Steps(const std::vector<StepRecord>& log) {
  using S = StepRecord;
  py::dict d;
  d["t"] = Column<double>(log, [](const S& s) { return s.t; });
  d["x"] = Column<double>(log, [](const S& s) { return s.config.x; });
  d["y"] = Column<double>(log, [](const S& s) { return s.config.y; });
  d["yaw"] = Column<double>(log, [](const S& s) { return s.config.yaw; });
  d["q"] = VectorRows(log, [](const S& s) -> const Eigen::VectorXd& { return s.config.q; });
  d["u"] = VectorRows(log, [](const S& s) -> const Eigen::VectorXd& { return s.u; });
  d["stopped"] = Column<bool>(log, [](const S& s) { return s.stopped; });
  d["scale"] = Column<double>(log, [](const S& s) { return s.scale; });
  d["status"] = StringColumn(log, [](const S& s) { return s.status; });
  d["solver"] = StringColumn(log, [](const S& s) { return s.solver_id; });
  d["iterations"] = Column<int>(log, [](const S& s) { return s.iterations; });
  d["perception_us"] = Column<double>(log, [](const S& s) { return s.timing.perception_us; });
  d["regions_us"] = Column<double>(log, [](const S& s) { return s.timing.regions_us; });
  d["setup_us"] = Column<double>(log, [](const S& s) { return s.timing.setup_us; });
  d["solve_us"] = Column<double>(log, [](const S& s) { return s.timing.solve_us; });
  d["step_us"] = Column<double>(log, [](const S& s) { return s.timing.total_us; });
  d["overrun"] = Column<bool>(log, [](const S& s) { return s.overrun; });
  d["stuck"] = Column<bool>(log, [](const S& s) { return s.stuck; });
  d["recovering"] = Column<bool>(log, [](const S& s) { return s.recovering; });
  d["clipped"] = Column<bool>(log, [](const S& s) { return s.clipped; });
  d["clearance"] = Column<double>(log, [](const S& s) { return s.clearance; });
  d["stage"] = Column<int>(log, [](const S& s) { return s.stage; });
  d["relaxed_links"] = Column<int>(log, [](const S& s) { return s.relaxed_links; });
  d["cloud_points"] = Column<int>(log, [](const S& s) { return s.cloud_points; });
  d["clamped_planes"] = Column<int>(log, [](const S& s) { return s.clamped_planes; });
  d["region_clearance"] = Column<double>(log, [](const S& s) { return s.region_clearance; });
  d["detour_deg"] = Column<double>(log, [](const S& s) { return s.detour_deg; });
  d["plan_slack"] = Column<double>(log, [](const S& s) { return s.plan_slack; });
  return d;
}

std::optional<unsigned> SeedArg(const py::handle& seed, const std::string& field) {
  if (seed.is_none()) return std::nullopt;
  if (py::isinstance<py::bool_>(seed) || !py::isinstance<py::int_>(seed) ||
      seed.cast<long long>() < 0 || seed.cast<long long>() > 0xffffffffLL) {
    throw std::invalid_argument(field + ": expected an integer in [0, 2^32), got " +
                                std::string(py::str(py::repr(seed))));
  }
  return static_cast<unsigned>(seed.cast<long long>());
}

py::tuple Simulate(const std::string& scenario_path, const py::handle& overrides,
                   const std::optional<std::string>& controller,
                   const std::optional<std::string>& backend, const py::handle& seed, int max_steps,
                   int pair, double density, const std::optional<std::string>& out) {
  const ScenarioOverrides o = OverridesArg(overrides);
  const std::optional<unsigned> s = SeedArg(seed, "seed");
  EpisodeOptions options;
  options.controller = controller;
  options.backend = backend;
  options.max_steps = max_steps;
  options.record_replay = out.has_value();
  EpisodeResult r;
  std::string warning;
  {
    py::gil_scoped_release release;
    Scenario sc = LoadScenario(scenario_path, s, o);
    if (pair != -1 || density > 0.0) SetForestEpisode(&sc, density, pair);
    r = RunEpisode(sc, options);
    if (out) WriteEpisodeFolder(r, *out, &warning);
  }
  py::dict summary = Summary(r);
  if (out) summary["report_warning"] = warning;
  return py::make_tuple(summary, Steps(r.log));
}

py::list Rows(const std::vector<ExperimentRow>& rows) {
  py::list out;
  for (const ExperimentRow& r : rows) {
    py::dict d;
    d["protocol"] = r.protocol;
    d["controller"] = r.controller;
    d["backend"] = r.backend;
    d["density"] = r.density;
    d["episodes"] = r.episodes;
    d["success_rate"] = r.success_rate;
    d["contacts"] = r.contacts;
    d["path_length"] = r.path_length;
    d["step_p50_ms"] = r.step_p50_ms;
    d["step_p99_ms"] = r.step_p99_ms;
    d["period_ms"] = r.period_ms;
    d["errors"] = r.errors;
    out.append(d);
  }
  return out;
}

py::dict Episodes(const std::vector<EpisodeRow>& e) {
  using E = EpisodeRow;
  py::dict d;
  d["protocol"] = StringColumn(e, [](const E& r) { return r.protocol; });
  d["controller"] = StringColumn(e, [](const E& r) { return r.controller; });
  d["backend"] = StringColumn(e, [](const E& r) { return r.backend; });
  d["density"] = Column<double>(e, [](const E& r) { return r.density; });
  d["pair"] = Column<int>(e, [](const E& r) { return r.pair; });
  d["rep"] = Column<int>(e, [](const E& r) { return r.rep; });
  d["seed"] = Column<long long>(e, [](const E& r) { return static_cast<long long>(r.seed); });
  d["success"] = Column<bool>(e, [](const E& r) { return r.result.success; });
  d["contact"] = Column<bool>(e, [](const E& r) { return r.result.contact; });
  d["termination"] = StringColumn(e, [](const E& r) { return r.result.termination; });
  d["time_s"] = Column<double>(e, [](const E& r) { return r.result.time; });
  d["path_length_m"] = Column<double>(e, [](const E& r) { return r.result.path_length; });
  d["min_clearance_m"] = Column<double>(e, [](const E& r) { return r.result.min_clearance; });
  d["step_p50_ms"] = Column<double>(e, [](const E& r) { return r.result.step_p50_ms; });
  d["step_p99_ms"] = Column<double>(e, [](const E& r) { return r.result.step_p99_ms; });
  d["steps"] = Column<int>(e, [](const E& r) { return r.result.steps; });
  d["solve_failures"] = Column<int>(e, [](const E& r) { return r.result.solve_failures; });
  d["stops"] = Column<int>(e, [](const E& r) { return r.result.stops; });
  d["stages_reached"] = Column<int>(e, [](const E& r) { return r.result.stages_reached; });
  d["error"] = StringColumn(e, [](const E& r) { return r.error; });
  return d;
}

py::tuple Experiment(const std::string& protocol, int reps,
                     const std::vector<std::string>& controllers,
                     const std::vector<std::string>& backends, const std::vector<double>& densities,
                     const std::vector<int>& people, const py::handle& seed_base, int jobs,
                     int max_steps, const py::handle& overrides, const std::string& robot,
                     const std::string& robot_sidecar, const std::string& scenario_dir) {
  ExperimentOptions o;
  o.protocol = protocol;
  o.reps = reps;
  o.controllers = controllers;
  o.backends = backends;
  o.densities = densities;
  o.people = people;
  o.seed_base = SeedArg(seed_base, "seed_base").value_or(1);
  o.jobs = jobs;
  o.max_steps = max_steps;
  o.overrides = OverridesArg(overrides);
  o.robot = robot;
  o.robot_sidecar = robot_sidecar;
  o.scenario_dir = scenario_dir;
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  ExperimentReport report;
  {
    py::gil_scoped_release release;
    report = RunExperiment(o);
  }
  return py::make_tuple(Rows(report.rows), Episodes(report.episodes));
}

}  // namespace

void BindSim(py::module_& m) {
  m.def("simulate", &Simulate, py::arg("scenario"), py::arg("overrides") = py::none(),
        py::kw_only(), py::arg("controller") = py::none(), py::arg("backend") = py::none(),
        py::arg("seed") = py::none(), py::arg("max_steps") = -1, py::arg("pair") = -1,
        py::arg("density") = 0.0, py::arg("out") = py::none(),
        R"(One closed-loop episode of a scenario file; returns (summary, steps).

overrides: {"controller.collision_form": "faces", "world.forest.density": 0.4, ...} — dotted
scenario key paths (as `simulate --set`), values converted to YAML (bool -> true/false, numbers,
lists, dicts; a str is YAML text). controller / backend: registry ids (default: the
scenario's); seed: replaces every generator and simulation seed; max_steps: stop after this
many control periods (-1: the time limit); pair / density: forest protocol episode (as
`simulate --pair --density`); out: also write the episode folder (summary.json, steps.csv,
replay.json, report.html). summary: dict of the episode's metrics; steps: dict of numpy
arrays, one entry per control tick (t, x, y, yaw, q, u, status, iterations, clearance, ...).)");
  m.def("experiment", &Experiment, py::kw_only(), py::arg("protocol") = "forest",
        py::arg("reps") = 1, py::arg("controllers") = std::vector<std::string>{"spatial-chain"},
        py::arg("backends") = std::vector<std::string>{"alddp"},
        py::arg("densities") = std::vector<double>{0.4, 0.7},
        py::arg("people") = std::vector<int>{3, 5}, py::arg("seed_base") = 1, py::arg("jobs") = 1,
        py::arg("max_steps") = -1, py::arg("overrides") = py::none(), py::arg("robot") = "",
        py::arg("robot_sidecar") = "", py::arg("scenario_dir") = "",
        R"(A protocol of `spatialchain experiment`; returns (rows, episodes).

rows: one dict per (controller, backend, density) with success_rate, contacts, path_length,
step_p50_ms, step_p99_ms, ...; episodes: dict of numpy arrays, one entry per episode
(controller, backend, density, pair, rep, seed, success, contact, path_length_m, ...).)");
}

}  // namespace spatialchain::python
