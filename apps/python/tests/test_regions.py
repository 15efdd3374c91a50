"""α with its gradient against finite differences, and free regions on synthetic clouds."""
import numpy as np
import pytest

import spatialchain as sc
from conftest import pose_integrate, quat_rotate, random_quat, rel_error, start_config

SHAPES = ["box:0.05,0.04,0.12", "sphere:0.06", "capsule:0.04,0.2", "ellipsoid:0.05,0.07,0.1",
          "cylinder:0.05,0.15", "superellipsoid:0.05,0.05,0.1,4"]


def cube(center, half):
    A = np.vstack([np.eye(3), -np.eye(3)])
    b = np.concatenate([center + half, -(center - half)])
    return {"A": A, "b": b, "center": center}


def slanted_region():
    """A 10-face polytope (a cube with four corners cut)."""
    A = [np.eye(3), -np.eye(3), np.array([[1, 1, 0], [1, -1, 1], [-1, 1, 1], [-1, -1, -1.0]])]
    A = np.vstack(A)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    b = np.concatenate([np.full(6, 0.4), np.full(4, 0.5)])
    return {"A": A, "b": b}


def alpha_at(shape, region, x):
    return sc.alpha(shape, region, x)["alpha"]


def test_alpha_of_a_sphere_at_the_centre_of_a_cube_is_the_radius_ratio():
    region = cube(np.array([1.0, 2.0, 0.5]), 0.5)
    a = sc.alpha("sphere:0.2", region, [1.0, 2.0, 0.5, 0, 0, 0, 1])
    assert a["alpha"] == pytest.approx(0.4, abs=1e-14)
    moved = sc.alpha("sphere:0.2", region, [1.1, 2.0, 0.5, 0, 0, 0, 1])
    assert moved["alpha"] == pytest.approx(0.6, abs=1e-14)  # (0.1 + 0.2) / 0.5 along +x
    assert np.allclose(moved["gradient"], [2.0, 0, 0, 0, 0, 0])
    assert moved["active_face"] == 0


@pytest.mark.parametrize("shape", SHAPES)
def test_alpha_gradient_against_central_differences(shape, rng):
    region = slanted_region()
    h = 1e-6
    checked = 0
    for _ in range(20):
        x = np.concatenate([rng.uniform(-0.15, 0.15, 3), random_quat(rng)])
        a = sc.alpha(shape, region, x)
        assert a["status"] == "ok"
        g_fd = np.array([(alpha_at(shape, region, pose_integrate(x, h * e)) -
                          alpha_at(shape, region, pose_integrate(x, -h * e))) / (2 * h)
                         for e in np.eye(6)])
        assert rel_error(a["gradient"], g_fd) < 1e-5, (shape, x)
        checked += 1
    assert checked == 20


def test_sos_alpha_equals_the_closed_form_for_a_box(rng):
    region = slanted_region()
    x = np.concatenate([rng.uniform(-0.1, 0.1, 3), random_quat(rng)])
    closed = sc.alpha("box:0.05,0.04,0.12", region, x)
    sos = sc.alpha("box:0.05,0.04,0.12", region, x, method="sos-csdp")
    assert sos["method"] == "sos-csdp"
    assert sos["alpha"] == pytest.approx(closed["alpha"], abs=1e-6)
    assert np.allclose(sos["gradient"], closed["gradient"], atol=1e-4)


def synthetic_cloud():
    boxes = [{"center": [0.0, 0.45, 0.5], "half_extents": [0.6, 0.05, 0.6]},   # wall at y ≈ 0.4
             {"center": [0.55, -0.3, 0.5], "size": [0.2, 0.2, 0.2], "yaw": 0.3},
             {"center": [-0.4, -0.35, 0.9], "size": [0.3, 0.2, 0.2]}]
    return sc.sample_boxes(boxes, resolution=0.05)


@pytest.mark.parametrize("method", ["ellipsoid", "box"])
def test_free_region_holds_the_segment_and_no_cloud_point(method):
    cloud = synthetic_cloud()
    assert cloud.ndim == 2 and cloud.shape[1] == 3 and len(cloud) > 500
    segment = np.array([[-0.2, 0.0, 0.5], [0.2, 0.0, 0.6]])
    r = sc.free_region(cloud, segment, box=(0.4, 0.3, 0.3), method=method)
    assert r.status == "ok" and r.usable and r.safe, r.message
    A, b = r.A, r.b
    assert A.shape[1] == 3 and len(b) == len(A) >= 4
    assert np.allclose(np.linalg.norm(A, axis=1), 1.0)
    # the seed inside, every vertex on or inside every face, no cloud point inside
    for p in segment:
        assert np.all(A @ p <= b)
        assert r.contains(p)
    assert r.vertices.shape[1] == 3 and len(r.vertices) >= 4
    assert np.all(r.vertices @ A.T <= b + 1e-9)
    inside = np.all(cloud @ A.T < b, axis=1)
    assert not inside.any()
    # planes keep resolution/√2 from every point: the closest point is at least that far out
    excess = np.max(cloud @ A.T - b, axis=1)
    assert excess.min() >= 0.05 / np.sqrt(2) - 1e-9
    assert r.volume > 0
    if method == "box":
        assert len(A) <= 6
    # the wall at y = 0.4 bounds the region in +y
    assert r.vertices[:, 1].max() <= 0.4 - 0.05 / np.sqrt(2) + 1e-9
    # the region's centroid is a valid α frame: a small sphere on the seed is inside
    a = sc.alpha("sphere:0.01", r, [0.0, 0.0, 0.55, 0, 0, 0, 1])
    assert a["alpha"] < 1.0


def test_free_region_volume_matches_a_monte_carlo_estimate(rng):
    r = sc.free_region(synthetic_cloud(), [[-0.2, 0.0, 0.5], [0.2, 0.0, 0.6]])
    lo, hi = r.vertices.min(axis=0), r.vertices.max(axis=0)
    n = 200_000
    pts = rng.uniform(lo, hi, size=(n, 3))
    frac = np.mean(np.all(pts @ r.A.T <= r.b, axis=1))
    estimate = frac * np.prod(hi - lo)
    assert r.volume == pytest.approx(estimate, rel=0.02)


def test_a_point_on_the_seed_gives_no_region():
    cloud = np.array([[0.0, 0.0, 0.5], [1.0, 1.0, 1.0]])
    r = sc.free_region(cloud, [[-0.2, 0.0, 0.5], [0.2, 0.0, 0.5]])
    assert r.status == "obstacle_on_seed" and not r.usable
    with pytest.raises(ValueError, match="not usable"):
        sc.alpha("sphere:0.1", r, [0, 0, 0.5, 0, 0, 0, 1])


def test_a_free_region_constrains_a_problem(robot):
    """A region built in Python becomes the collision constraint of a link."""
    c = start_config(robot)
    fk = robot.forward_kinematics(c)
    b = len(robot.bodies) - 1
    body = fk["body_poses"][b]
    far = body[:3] + np.array([2.0, 2.0, 2.0])
    cloud = np.array([far, far + 0.1, far - [0.1, 0.0, 0.0]])
    seg = [body[:3] + quat_rotate(body[3:], s) for s in robot.bodies[b]["segment"]]
    region = sc.free_region(cloud, seg, box=(0.5, 0.5, 0.5))
    p = sc.Problem(robot, c, regions=[{"body": robot.bodies[b]["name"], "region": region,
                                       "form": "alpha"}])
    assert p.nc == 1
    assert p.constraints(np.zeros(p.nu))[0] < 0.0  # the link at rest is inside
