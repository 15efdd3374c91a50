"""Robots: loading, stages, bodies, forward kinematics against the chain's own rollout."""
import numpy as np
import pytest

import spatialchain as sc
from conftest import data_path, start_config, yaw_quat, pose_difference


def test_default_robot_has_the_documented_chain(robot):
    assert robot.num_joints == 6 and robot.num_stages == 9
    assert robot.stage_names[:3] == ["base_x", "base_y", "base_yaw"]
    stages = robot.stages
    assert [s["index"] for s in stages] == list(range(9))
    # J2 ±2.24 rad (README "The default robot"), J1 continuous (no limits).
    assert stages[3]["lower"] is None and stages[3]["upper"] is None
    assert stages[4]["lower"] == pytest.approx(-2.24, abs=1e-2)
    assert stages[4]["upper"] == pytest.approx(2.24, abs=1e-2)
    assert np.allclose(robot.base_limits, [0.5, 0.5, 1.0])
    bodies = robot.bodies
    assert len(bodies) == 7 and bodies[0]["name"] == robot.root_link
    assert all(b["knot"] == 3 + i for i, b in enumerate(bodies))
    assert any(len(b["shapes"]) > 0 for b in bodies[1:])
    assert bodies[1]["segment"].shape == (2, 3)


def test_panda_has_ten_stages(panda):
    assert panda.num_stages == 10
    assert len(panda.forward_kinematics(panda.neutral())["body_poses"]) == 8


def test_base_link_pose_is_the_configured_base(robot, rng):
    for _ in range(10):
        c = start_config(robot)
        c[:3] = rng.uniform(-3, 3, size=3)
        fk = robot.forward_kinematics(c)
        base = fk["link_poses"][fk["link_names"].index(robot.root_link)]
        assert np.allclose(base[:3], [c[0], c[1], 0.0], atol=1e-12)
        assert abs(np.dot(base[3:], yaw_quat(c[2]))) == pytest.approx(1.0, abs=1e-12)
        assert fk["link_poses"].shape == (len(fk["link_names"]), 7)
        assert np.allclose(np.linalg.norm(fk["link_poses"][:, 3:], axis=1), 1.0)


def test_rollout_of_one_step_equals_forward_kinematics_after_it(robot, rng):
    """The propagation identity, through the bindings: knots of the spatial chain rolled out
    with u equal the body poses of forward kinematics after robot.step(config, u)."""
    c = start_config(robot)
    p = sc.Problem(robot, c, dt=0.05)
    for _ in range(20):
        u = rng.uniform(p.lower, p.upper)
        knots = p.knots(u)
        assert knots.shape == (p.num_stages + 1, 7)
        after = robot.forward_kinematics(robot.step(c, u, 0.05))["body_poses"]
        for b in range(len(after)):
            assert np.allclose(pose_difference(after[b], knots[3 + b]), 0.0, atol=1e-9)


def test_control_bounds_respect_limits_and_speeds(robot):
    c = start_config(robot)
    stages = robot.stages
    c[4] = stages[4]["upper"] - 0.01  # 1 cm (rad) below J2's upper limit
    lo, hi = robot.control_bounds(c, 0.05)
    assert hi[4] == pytest.approx(0.01 / 0.05)
    assert lo[4] == pytest.approx(-stages[4]["velocity_limit"])
    assert np.allclose(hi[:3], robot.base_limits)


def test_sidecar_none_loads_the_plain_urdf():
    r = sc.load_robot(data_path("robots", "gen3_mobile.urdf"), sidecar="none")
    assert r.num_stages == 9
    kinds = {s["kind"] for b in r.bodies for s in b["shapes"]}
    assert "capsule" not in kinds  # capsules come from the sidecar only


def test_body_segments_are_the_body_frame_segments_placed_by_forward_kinematics(robot, rng):
    from conftest import quat_rotate
    for _ in range(5):
        c = start_config(robot)
        c[3:] += rng.uniform(-0.3, 0.3, robot.num_joints)
        poses = robot.forward_kinematics(c)["body_poses"]
        segs = robot.body_segments(c)
        assert len(segs) == len(poses)
        for pose, body, seg in zip(poses, robot.bodies, segs):
            expected = [pose[:3] + quat_rotate(pose[3:], s) for s in body["segment"]]
            assert np.allclose(seg, expected, atol=1e-12)
