#!/usr/bin/env python3
"""Ablation of the collision constraint form (alpha | faces | vertices) in the 0.7 cubes/m²
forest, through the Python bindings: the same episodes (forest protocol pair 0, seeds
10001 + rep, as `spatialchain experiment` numbers them) with only `controller.collision_form`
changed, and a figure of progress, solver iterations per tick and outcomes.

    PYTHONPATH=build/release/apps/python python3 apps/python/examples/ablation.py
    ... ablation.py --quick --out /tmp/ablation.png   # 1 seed, 100 ticks (the CTest run)

Solves are not cut by the control period (controller.enforce_period: false), so the runs are
reproducible on a loaded machine; the figure shows no timings.
"""
import argparse
import os
import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import spatialchain as sc  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[3]
FORMS = ("alpha", "faces", "vertices")
COLOURS = {"alpha": "tab:red", "faces": "tab:orange", "vertices": "tab:blue"}


def run(scenario, form, seed, max_steps):
    overrides = {"controller.collision_form": form, "controller.enforce_period": False}
    summary, steps = sc.simulate(scenario, overrides, seed=seed, pair=0, max_steps=max_steps)
    return summary, steps


def progress(steps):
    xy = np.column_stack([steps["x"], steps["y"]])
    return np.linalg.norm(xy - xy[0], axis=1)


def plot(runs, out, title):
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    ax = axes[0]
    for (form, seed), (summary, steps) in runs.items():
        ax.plot(steps["t"], progress(steps), color=COLOURS[form], lw=1.2, alpha=0.8,
                label=form if seed == min(s for f, s in runs if f == form) else None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("base distance from start [m]")
    ax.set_title("progress")
    ax.legend(title="collision form")
    ax.grid(alpha=0.3)

    ax = axes[1]
    data = [np.concatenate([st["iterations"] for (f, _), (_, st) in runs.items() if f == form])
            for form in FORMS]
    parts = ax.boxplot([np.maximum(d, 1) for d in data], labels=FORMS, showfliers=True,
                       patch_artist=True)
    for patch, form in zip(parts["boxes"], FORMS):
        patch.set_facecolor(COLOURS[form])
        patch.set_alpha(0.5)
    ax.set_yscale("log")
    ax.set_ylabel("alddp iterations per tick")
    ax.set_title("solver effort")
    ax.grid(alpha=0.3, axis="y")

    ax = axes[2]
    x = np.arange(len(FORMS))
    success = [np.mean([s["success"] for (f, _), (s, _) in runs.items() if f == form])
               for form in FORMS]
    unsolved = [np.mean(np.concatenate([st["status"] != "solved"
                                        for (f, _), (_, st) in runs.items() if f == form]))
                for form in FORMS]
    ax.bar(x - 0.2, success, 0.4, label="episodes reaching the goal", color="tab:green")
    ax.bar(x + 0.2, unsolved, 0.4, label="ticks not 'solved'", color="tab:gray")
    ax.set_xticks(x, FORMS)
    ax.set_ylim(0, 1.05)
    ax.set_title("outcomes")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=80)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "data/scenarios/forest_d07.yaml"))
    ap.add_argument("--seeds", type=int, default=4, help="repetitions (seeds 10001, 10002, ...)")
    ap.add_argument("--max-steps", type=int, default=-1, help="-1: the scenario's time limit")
    ap.add_argument("--quick", action="store_true", help="1 seed, 100 ticks (for CTest)")
    ap.add_argument("--out", default=str(ROOT / "docs/python_ablation.png"))
    a = ap.parse_args()
    if a.quick:
        a.seeds, a.max_steps = 1, 100
    runs = {}
    t0 = time.time()
    print(f"{'form':<9} {'seed':>6} {'success':>8} {'termination':<14} {'path [m]':>9} "
          f"{'iter/tick':>9} {'unsolved':>9} {'min clear [m]':>13}")
    for form in FORMS:
        for rep in range(a.seeds):
            seed = 10001 + rep
            summary, steps = runs[(form, seed)] = run(a.scenario, form, seed, a.max_steps)
            print(f"{form:<9} {seed:>6} {str(summary['success']):>8} "
                  f"{summary['termination'][:14]:<14} {summary['path_length_m']:>9.2f} "
                  f"{np.mean(steps['iterations']):>9.1f} "
                  f"{np.mean(steps['status'] != 'solved'):>9.3f} "
                  f"{summary['min_clearance_m']:>13.3f}")
    name = pathlib.Path(a.scenario).stem
    plot(runs, a.out, f"collision form ablation: {name}, pair 0, {a.seeds} seed(s)"
                      + (f", {a.max_steps} ticks" if a.max_steps > 0 else ""))
    print(f"wrote {a.out} ({time.time() - t0:.1f} s)")
    return 0 if os.path.getsize(a.out) > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
