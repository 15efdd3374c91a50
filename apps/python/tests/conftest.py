"""Shared fixtures of the spatialchain Python tests (run by CTest with PYTHONPATH set to the
module's folder in the build tree, see tests/python/CMakeLists.txt)."""
import os
import pathlib

import numpy as np
import pytest

import spatialchain as sc

SOURCE_DIR = pathlib.Path(
    os.environ.get("SC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[3]))


def data_path(*parts):
    return str(SOURCE_DIR.joinpath("data", *parts))


@pytest.fixture(scope="session")
def robot():
    return sc.load_robot(data_path("robots", "gen3_mobile.urdf"))


@pytest.fixture(scope="session")
def panda():
    return sc.load_robot(data_path("robots", "panda_mobile.urdf"))


@pytest.fixture
def rng():
    return np.random.default_rng(17)


def start_config(robot):
    """A non-singular configuration: joints 40 % of the way from the middle of their limits."""
    c = robot.neutral()
    c[:3] = [1.0, -0.5, 0.3]
    for i, s in enumerate(robot.stages[3:]):
        sign = -1.0 if i % 2 else 1.0
        lo, hi = s["lower"], s["upper"]
        c[3 + i] = 0.5 * (lo + hi) + sign * 0.2 * (hi - lo) if lo is not None else sign * 0.4
    return c


# Pose-space helpers in numpy: poses [p; q] with q = [qx, qy, qz, qw], tangent [dp world;
# dtheta body] (README "Conventions").
def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def quat_exp(w):
    angle = np.linalg.norm(w)
    if angle < 1e-12:
        return np.array([0.5 * w[0], 0.5 * w[1], 0.5 * w[2], 1.0])
    axis = w / angle
    return np.concatenate([np.sin(0.5 * angle) * axis, [np.cos(0.5 * angle)]])


def quat_rotate(q, v):
    return quat_mul(quat_mul(q, np.concatenate([v, [0.0]])), quat_conj(q))[:3]


def quat_log(q):
    q = q if q[3] >= 0 else -q
    v = q[:3]
    s = np.linalg.norm(v)
    if s < 1e-12:
        return 2.0 * v
    return 2.0 * np.arctan2(s, q[3]) * v / s


def quat_conj(q):
    return np.array([-q[0], -q[1], -q[2], q[3]])


def pose_integrate(x, d):
    return np.concatenate([x[:3] + d[:3], quat_mul(x[3:], quat_exp(d[3:]))])


def pose_difference(x0, x1):
    return np.concatenate([x1[:3] - x0[:3], quat_log(quat_mul(quat_conj(x0[3:]), x1[3:]))])


def yaw_quat(yaw):
    return np.array([0.0, 0.0, np.sin(0.5 * yaw), np.cos(0.5 * yaw)])


def random_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def rel_error(analytic, numeric):
    """|a − n| / max(1, largest entry of the row), per row (the checker's measure)."""
    a = np.atleast_2d(analytic)
    n = np.atleast_2d(numeric)
    scale = np.maximum(1.0, np.max(np.abs(a), axis=1, keepdims=True))
    return np.max(np.abs(a - n) / scale)
