"""Closed loop through the bindings: short episodes with scenario overrides, the step log as
numpy arrays, seeds, and a small experiment."""
import json

import numpy as np
import pytest

import spatialchain as sc
from conftest import data_path

DEMO = data_path("scenarios", "demo_forest.yaml")
FOREST = data_path("scenarios", "forest_d04.yaml")
QUIET = {"controller.enforce_period": False}  # no time limits on solves: reproducible runs


def test_short_episode_with_overrides():
    overrides = dict(QUIET, **{"controller.backend": "nlopt",
                               "task.start.base": [0.6, 2.1, 0.1],
                               "controller.collision_form": "faces"})
    summary, steps = sc.simulate(DEMO, overrides, max_steps=6)
    assert summary["steps"] == 6 and summary["termination"] == "step limit"
    assert summary["backend"] == "nlopt" and not summary["contact"]
    n = len(steps["t"])
    assert n == 6
    assert np.allclose(np.diff(steps["t"]), 0.05)
    assert list(steps["solver"]) == ["nlopt"] * n           # the backend override took effect
    assert (steps["x"][0], steps["y"][0], steps["yaw"][0]) == (0.6, 2.1, 0.1)  # the list one
    assert steps["q"].shape == (n, 6) and steps["u"].shape == (n, 9)
    assert steps["stopped"].dtype == bool and steps["iterations"].dtype.kind == "i"
    assert np.all(steps["clearance"] > 0) and np.all(steps["step_us"] > 0)
    # the summary's path length is the base path of the log (and its end configuration)
    xy = np.vstack([np.column_stack([steps["x"], steps["y"]]), summary["final_config"][:2]])
    assert summary["path_length_m"] == pytest.approx(np.sum(np.linalg.norm(np.diff(xy, axis=0),
                                                                           axis=1)), rel=1e-9)


def test_keyword_backend_and_controller():
    summary, steps = sc.simulate(DEMO, QUIET, backend="ceres", max_steps=3)
    assert set(steps["solver"]) == {"ceres"}
    summary, steps = sc.simulate(DEMO, QUIET, controller="neo", max_steps=3)
    assert summary["controller"] == "neo" and summary["steps"] == 3


def test_seeds_repeat_and_differ():
    a = sc.simulate(FOREST, QUIET, seed=3, max_steps=4)[1]
    b = sc.simulate(FOREST, QUIET, seed=3, max_steps=4)[1]
    c = sc.simulate(FOREST, QUIET, seed=4, max_steps=4)[1]
    assert np.array_equal(a["u"], b["u"]) and np.array_equal(a["cloud_points"], b["cloud_points"])
    assert not np.array_equal(a["cloud_points"], c["cloud_points"])  # another forest


def test_an_override_that_puts_a_cube_on_the_robot_is_refused():
    with pytest.raises(ValueError, match="collision"):
        sc.simulate(DEMO, {"world.obstacles.0.center": [0.5, 2.0, 0.1]}, max_steps=2)


def test_out_writes_the_episode_folder(tmp_path):
    summary, _ = sc.simulate(DEMO, QUIET, max_steps=3, out=str(tmp_path))
    written = json.loads((tmp_path / "summary.json").read_text())
    assert (tmp_path / "steps.csv").exists() and (tmp_path / "replay.json").exists()
    assert written["steps"] == summary["steps"] == 3


def test_small_experiment_pairs_the_backends():
    rows, episodes = sc.experiment(protocol="forest", reps=1, densities=[0.4],
                                   backends=["alddp", "nlopt"], max_steps=3, overrides=QUIET)
    assert [(r["backend"], r["episodes"]) for r in rows] == [("alddp", 3), ("nlopt", 3)]
    assert len(episodes["seed"]) == 6
    for b in ("alddp", "nlopt"):
        mine = episodes["backend"] == b
        assert sorted(episodes["seed"][mine]) == [1, 1001, 2001]  # 1 + 1000·pair
        assert np.all(episodes["steps"][mine] == 3)
    assert set(episodes["termination"]) == {"step limit"}


def test_the_gil_is_released_while_an_episode_runs():
    """A Python thread keeps running while another thread is inside simulate(): the longest
    pause between its loop iterations stays well below the episode's duration (with the GIL
    held it would span the whole call)."""
    import threading
    import time
    done = threading.Event()
    span = {}

    def episode():
        t0 = time.perf_counter()
        sc.simulate(DEMO, QUIET, max_steps=300)
        span["s"] = time.perf_counter() - t0
        done.set()

    worker = threading.Thread(target=episode)
    stamps = [time.perf_counter()]
    worker.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
    worker.join()
    gaps = np.diff(stamps)
    assert span["s"] > 0.05
    assert gaps.max() < 0.5 * span["s"], (gaps.max(), span["s"])
