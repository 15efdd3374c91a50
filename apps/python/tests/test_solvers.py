"""Every backend through the bindings: the same problem to the same cost, result fields that
agree with the problem's own evaluation, options, warm starts, and solves from threads."""
import threading

import numpy as np
import pytest

import spatialchain as sc
from conftest import start_config

TIGHT = {"constraint_tolerance": 1e-8, "stationarity_tolerance": 1e-8,
         "cost_change_tolerance": 1e-14, "max_iterations": 1000}


def constrained_problem(robot):
    """Tool target 3 cm up with the tool held below a plane 5 mm up: the plane is active."""
    c = start_config(robot)
    fk = robot.forward_kinematics(c)
    target = fk["tool"].copy()
    target[2] += 0.03
    return sc.Problem(
        robot, c, tool_target=target, tool_weights=[400, 400, 400, 20, 20, 20],
        knot_targets=[{"knot": 3, "pose": fk["body_poses"][0], "components": "position",
                       "weights": [50, 50, 0]}],
        halfspaces=[{"knot": robot.num_stages, "normal": [0, 0, 1],
                     "offset": fk["tool"][2] + 0.005, "point": robot.tool[:3]}])


def test_backends_are_listed():
    assert sc.backends() == ["alddp", "ipopt", "ipopt-ss", "ceres", "nlopt"]
    for b in sc.backends():
        assert sc.Solver(b).available, b


@pytest.mark.parametrize("which", ["python", "halfspaces"])
def test_every_backend_reaches_the_same_cost(robot, which):
    p = constrained_problem(robot) if which == "python" else sc.problem_set(robot)[2]
    results = {b: sc.solve(p, backend=b, options=TIGHT) for b in sc.backends()}
    for b, r in results.items():
        assert r.status == "solved", (b, r.message)
        assert r.backend == b
        assert r.violation <= 1e-6, b
    best = min(r.cost for r in results.values())
    assert best > 0
    active = max(p.constraints(results["alddp"].controls))
    assert active == pytest.approx(0.0, abs=1e-6)  # the plane is active at the optimum
    for b, r in results.items():
        assert r.cost == pytest.approx(best, rel=1e-6, abs=1e-9), b
        assert np.allclose(r.controls, results["alddp"].controls, atol=1e-4), b


def test_result_fields_agree_with_the_problem(robot):
    p = constrained_problem(robot)
    r = sc.solve(p, "alddp", {"profile": True})
    assert r.solved and r.iterations > 0 and r.time > 0
    assert r.controls.shape == (p.nu,)
    assert r.poses.shape == (p.num_stages + 1, 7)
    assert np.allclose(r.poses, p.knots(r.controls), atol=1e-12)
    assert r.cost == pytest.approx(p.cost(r.controls), rel=1e-12)
    assert r.violation == pytest.approx(p.violation(r.controls), abs=1e-15)
    assert r.function_evaluations > 0 and r.derivative_evaluations > 0
    assert 0 <= r.callback_time <= r.time
    assert isinstance(r.details, dict)
    assert np.all(r.controls >= p.lower - 1e-12) and np.all(r.controls <= p.upper + 1e-12)


def test_backend_options_reach_the_backend(robot):
    p = constrained_problem(robot)
    one = sc.solve(p, "alddp", {"max_iterations": 1})
    assert one.status == "iteration_limit" and one.iterations <= 1
    # own names with or without the prefix; bools become 0/1
    r = sc.solve(p, "alddp", {"mu_init": 1e-5, "alddp.polish": False})
    assert r.solved
    r = sc.solve(p, "ipopt", {"hessian": "gauss-newton"})
    assert r.solved and "gauss-newton" in r.message


def test_warm_start_from_the_last_result_needs_fewer_iterations(robot):
    p = constrained_problem(robot)
    s = sc.Solver("alddp")
    first = s.solve(p)
    again = s.solve(p, warm_start=first)
    assert again.solved
    assert again.iterations <= first.iterations
    assert again.cost == pytest.approx(first.cost, rel=1e-8)
    from_controls = sc.solve(p, "alddp", warm_start=first.controls)
    assert from_controls.cost == pytest.approx(first.cost, rel=1e-8)
    assert np.allclose(first.warm_start.controls, first.controls)


def test_bad_initial_guess_is_a_value_error(robot):
    p = constrained_problem(robot)
    with pytest.raises(ValueError, match="initial_guess"):
        sc.solve(p, "alddp", initial_guess=np.full(p.nu, np.nan))
    with pytest.raises(ValueError, match="expected 9 numbers, got 4"):
        sc.solve(p, "alddp", initial_guess=np.zeros(4))
    ok, why = sc.Solver("alddp").supports(p)
    assert ok and why == ""


def test_solves_in_threads_give_the_sequential_results(robot):
    """The GIL is released while solving: solves from several Python threads, each with its
    own solver object, equal the sequential ones."""
    problems = [constrained_problem(robot)] + sc.problem_set(robot)[:3]
    backends = ["alddp", "nlopt", "ceres", "alddp"]
    sequential = [sc.solve(p, b).controls for p, b in zip(problems, backends)]
    out = [None] * len(problems)

    def run(i):
        out[i] = sc.solve(problems[i], backends[i]).controls

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(problems))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(out, sequential):
        assert np.array_equal(a, b)
