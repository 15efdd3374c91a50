"""Bad input raises ValueError with the C++ message, naming the field."""
import numpy as np
import pytest

import spatialchain as sc
from conftest import data_path, start_config

DEMO = data_path("scenarios", "demo_forest.yaml")


def test_robot_errors_name_the_file_and_the_config_field(robot):
    with pytest.raises(ValueError, match="no_such.urdf"):
        sc.load_robot("no_such.urdf")
    with pytest.raises(ValueError, match=r"config: expected 9 numbers \(x, y, yaw, then 6 joints\), got 5"):
        robot.forward_kinematics(np.zeros(5))
    with pytest.raises(ValueError, match=r"config: .*q\[2\] \(joint_3\) is not finite"):
        c = robot.neutral()
        c[5] = np.nan
        robot.forward_kinematics(c)
    with pytest.raises(ValueError, match="u: expected 9 numbers"):
        robot.step(robot.neutral(), [0.1, 0.2])


def test_problem_errors_name_the_field(robot):
    c = start_config(robot)
    tool = robot.forward_kinematics(c)["tool"]
    with pytest.raises(ValueError, match=r"tool_target.weights: expected 6 numbers, got 3"):
        sc.Problem(robot, c, tool_target=tool, tool_weights=[1, 2, 3])
    with pytest.raises(ValueError, match="tool_target.pose: expected a unit quaternion"):
        sc.Problem(robot, c, tool_target=[0, 0, 0, 0, 0, 0, 2])
    with pytest.raises(ValueError, match=r"halfspaces\[0\].knot: expected 1..9, got 12"):
        sc.Problem(robot, c, halfspaces=[{"knot": 12, "normal": [0, 0, 1], "offset": 1.0}])
    with pytest.raises(ValueError, match=r"regions\[0\].A: expected an array of shape \(n, 3\)"):
        sc.Problem(robot, c, regions=[{"body": robot.bodies[2]["name"], "A": np.eye(2),
                                       "b": [1, 1]}])
    with pytest.raises(ValueError, match=r"regions\[0\]: unknown key 'fomr'"):
        sc.Problem(robot, c, regions=[{"knot": 5, "A": np.eye(3), "b": [1, 1, 1], "fomr": "x"}])
    with pytest.raises(ValueError, match=r"regions\[0\]: .*center|bounded|faces"):
        sc.Problem(robot, c, regions=[{"knot": 5, "A": np.eye(3), "b": [1, 1, 1]}])
    with pytest.raises(ValueError, match=r"knot_targets\[0\].body: no body 'elbow'"):
        sc.Problem(robot, c, knot_targets=[{"body": "elbow", "pose": tool}])
    p = sc.Problem(robot, c, tool_target=tool)
    with pytest.raises(ValueError, match="us: expected 9 numbers, got 8"):
        p.cost(np.zeros(8))


def test_solver_errors_name_the_option(robot):
    p = sc.problem_set(robot)[0]
    with pytest.raises(ValueError, match=r"options: unknown key 'mu_start' .*mu_init"):
        sc.solve(p, "alddp", {"mu_start": 1.0})
    with pytest.raises(ValueError, match=r"options\['max_iterations'\]: expected an integer, got 2.5"):
        sc.solve(p, "alddp", {"max_iterations": 2.5})
    with pytest.raises(ValueError, match="alddp.mu_init"):
        sc.solve(p, "alddp", {"alddp.mu_init": "fast"})
    with pytest.raises(ValueError, match="unknown|known"):
        sc.solve(p, "snopt")


def test_region_and_alpha_errors_name_the_field():
    with pytest.raises(ValueError, match=r"cloud: expected an array of shape \(n, 3\), got shape \(4, 2\)"):
        sc.free_region(np.zeros((4, 2)), [[0, 0, 0], [1, 0, 0]])
    with pytest.raises(ValueError, match="segment: expected 6 numbers"):
        sc.free_region(np.ones((4, 3)), [0, 0, 0, 1])
    with pytest.raises(ValueError, match="method: .*ellipsoid"):
        sc.free_region(np.ones((4, 3)) * 5, [[0, 0, 0], [1, 0, 0]], method="voronoi")
    A = np.vstack([np.eye(3), -np.eye(3)])
    with pytest.raises(ValueError, match="shape: .*blob"):
        sc.alpha("blob:1", (A, np.ones(6)), [0, 0, 0, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="region.b: expected 6 numbers, got 5"):
        sc.alpha("sphere:0.1", (A, np.ones(5)), [0, 0, 0, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="capsule.*SOS"):
        sc.alpha("capsule:0.1,0.2", (A, np.ones(6)), [0, 0, 0, 0, 0, 0, 1], method="sos-csdp")


def test_scenario_override_errors_name_the_key():
    with pytest.raises(ValueError, match="collision_form"):
        sc.simulate(DEMO, {"controller.collision_form": "spheres"}, max_steps=1)
    with pytest.raises(ValueError, match="controller.no_such_key"):
        sc.simulate(DEMO, {"controller.no_such_key": 1}, max_steps=1)
    with pytest.raises(ValueError, match=r"overrides\['controller.dt'\]: cannot write a object"):
        sc.simulate(DEMO, {"controller.dt": object()}, max_steps=1)
    with pytest.raises(ValueError, match="seed: expected an integer"):
        sc.simulate(DEMO, seed=-1, max_steps=1)
    with pytest.raises(ValueError, match="no_such.yaml"):
        sc.simulate("no_such.yaml")
    with pytest.raises(ValueError, match="protocol|reps"):
        sc.experiment(protocol="maze", reps=1)
