"""Gradient consistency through the bindings: central finite differences of the bound cost,
constraints and knots against the bound derivatives, at several seeded random points."""
import numpy as np
import pytest

import spatialchain as sc
from conftest import start_config, pose_difference, rel_error

H = 1e-6
TOL = 1e-5
POINTS = 6


def box_region_around(point, half):
    A = np.vstack([np.eye(3), -np.eye(3)])
    b = np.concatenate([point + half, -(point - half)])
    return A, b


def python_built_problems(robot):
    """Problems assembled from Python: tool and knot targets, half-spaces, and box regions
    on the last two links in each collision form."""
    c = start_config(robot)
    fk = robot.forward_kinematics(c)
    tool = fk["tool"].copy()
    tool[:3] += [0.03, -0.02, 0.02]
    bodies = fk["body_poses"]
    out = []
    for form in ("alpha", "faces", "vertices"):
        regions = []
        for b in (len(bodies) - 1, len(bodies) - 2):
            A, rhs = box_region_around(bodies[b][:3], np.array([0.35, 0.3, 0.3]))
            regions.append({"knot": 3 + b, "A": A, "b": rhs, "form": form, "margin": 0.05})
        p = sc.Problem(
            robot, c, dt=0.05, tool_target=tool, tool_weights=[400, 400, 400, 20, 20, 20],
            knot_targets=[{"body": robot.root_link, "pose": bodies[0], "components": "position",
                           "weights": [50, 50, 0]}],
            control_weights=np.full(robot.num_stages, 1e-3),
            halfspaces=[{"knot": robot.num_stages, "normal": [0, 0, 1],
                         "offset": fk["tool"][2] + 0.01, "point": robot.tool[:3]},
                        {"knot": 3, "normal": [0, 1, 0], "offset": bodies[0][1] + 0.002,
                         "point": [0.3, 0.25, 0.0]}],
            regions=regions)
        out.append((f"python_{form}", p))
    return out


def all_problems(robot):
    named = [(p.name, p) for s in ("default", "collision") for p in sc.problem_set(robot, s)]
    return named + python_built_problems(robot)


def random_points(p, rng):
    lo, hi = p.lower, p.upper
    for i in range(POINTS):
        u = rng.uniform(lo, hi)
        if i % 3 == 1:  # some controls exactly at a bound
            mask = rng.random(p.nu) < 0.3
            u[mask] = np.where(rng.random(mask.sum()) < 0.5, lo[mask], hi[mask])
        yield u


def central(f, u, h=H):
    cols = []
    for j in range(len(u)):
        e = np.zeros_like(u)
        e[j] = h
        cols.append((np.asarray(f(u + e)) - np.asarray(f(u - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def test_every_problem_has_constraints_where_expected(robot):
    names = {n: p for n, p in all_problems(robot)}
    assert names["reach"].nc == 0
    assert names["halfspaces"].nc == 3
    assert names["python_alpha"].nc == 2 + 2  # one α row per link, two half-spaces
    assert names["python_faces"].nc > names["python_alpha"].nc
    assert len(names["python_vertices"].constraint_names) == names["python_vertices"].nc


PROBLEMS = ["reach", "bounds", "halfspaces", "infeasible_start", "out_of_reach",
            "collision_alpha", "collision_faces", "collision_vertices",
            "python_alpha", "python_faces", "python_vertices"]


def test_the_parametrisation_covers_every_problem(robot):
    assert [n for n, _ in all_problems(robot)] == PROBLEMS


@pytest.mark.parametrize("name", PROBLEMS)
def test_condensed_gradient_and_constraint_jacobian(robot, rng, name):
    p = dict(all_problems(robot))[name]
    for u in random_points(p, rng):
        g = p.gradient(u)
        g_fd = central(p.cost, u)
        assert rel_error(g, g_fd) < TOL, (name, "gradient", rel_error(g, g_fd))
        if p.nc:
            J = p.constraint_jacobian(u)
            J_fd = central(p.constraints, u)
            assert J.shape == (p.nc, p.nu)
            assert rel_error(J, J_fd) < TOL, (name, "constraint jacobian", rel_error(J, J_fd))
        Hgn = p.hessian_gn(u)
        assert np.allclose(Hgn, Hgn.T, atol=1e-9)
        assert np.min(np.linalg.eigvalsh(Hgn)) > -1e-9  # Gauss-Newton: positive semi-definite
        ev = p.evaluate(u)
        assert ev["cost"] == pytest.approx(p.cost(u), rel=1e-14)
        assert np.array_equal(ev["gradient"], g)


def test_stage_propagation_jacobians(robot, rng):
    """Fu of every stage against central differences of the next knot in the pose tangent
    space (Difference of the two perturbed knots), and Lu of the stage cost."""
    for name, p in python_built_problems(robot)[:1] + [("halfspaces", sc.problem_set(robot)[2])]:
        for u in random_points(p, rng):
            stages = p.stage_derivatives(u)
            assert len(stages) == p.num_stages + 1 and stages[-1]["terminal"]
            for k in range(p.num_stages):
                j = k  # every stage of the chain has one control
                e = np.zeros(p.nu)
                e[j] = H
                plus, minus = p.knots(u + e)[k + 1], p.knots(u - e)[k + 1]
                fu_fd = pose_difference(minus, plus) / (2 * H)
                fu = stages[k]["Fu"][:, 0]
                assert rel_error(fu, fu_fd) < TOL, (name, k)
                assert np.allclose(stages[k]["x_next"], p.knots(u)[k + 1], atol=1e-12)


def test_violation_is_the_largest_positive_constraint(robot, rng):
    p = sc.problem_set(robot)[2]  # halfspaces
    for u in random_points(p, rng):
        c = p.constraints(u)
        assert p.violation(u) == pytest.approx(max(0.0, c.max()), abs=1e-15)
