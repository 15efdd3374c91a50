#!/usr/bin/env python3
"""Chain-length benchmark (issue #16): solve time against the stage count, per backend.

Runs the `chain/<backend>/<N>` family of sc_bench (bench/bench_chain_length.cc: the reach
problem on generic arms of N = 6, 12, 24, 48 joints, 9-51 stages) with --benchmark_format=json
and, per backend, fits the medians by least squares:

  time = a + b * stages        slope b [us/stage], intercept a [us], R^2
  log time = log c + p * log stages    exponent p (1 = linear, 2 = quadratic, ...)

and the same for the time per iteration (median time / the iteration counter of the last solve).

  bench/chain_length.py [--bench build/release/bench/sc_bench] [--repetitions 10]
                        [--time real|cpu] [--save out.json] [--json out.json] [--markdown]

--json reads a saved run instead of running the benchmark. Only the standard library.
"""
import argparse
import json
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_benchmark(bench, repetitions):
    cmd = [bench, "--benchmark_filter=^chain/", "--benchmark_format=json",
           "--benchmark_repetitions=%d" % repetitions,
           "--benchmark_report_aggregates_only=true"]
    print("running: " + " ".join(cmd), file=sys.stderr)
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, universal_newlines=True)
    return json.loads(out.stdout)


def to_us(value, unit):
    return value * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[unit]


def collect(report, time_key):
    """{backend: {joints: row}} of the medians, and {backend: {joints: error}} of the skips."""
    medians, skipped = {}, {}
    for b in report["benchmarks"]:
        parts = b.get("run_name", b["name"]).split("/")
        if len(parts) < 3 or parts[0] != "chain":
            continue
        backend, joints = parts[1], int(parts[2])
        if b.get("error_occurred"):
            skipped.setdefault(backend, {})[joints] = b.get("error_message", "skipped")
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        medians.setdefault(backend, {})[joints] = {
            "us": to_us(b[time_key], b.get("time_unit", "ns")),
            "stages": int(round(b["stages"])),
            "solved": b.get("solved", 0.0),
            "iterations": b.get("iterations", float("nan")),
            "repetitions": b.get("repetitions", 1),
        }
    return medians, skipped


def fit_line(xs, ys):
    """Least squares y = a + b x: (a, b, R^2)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx
    a = my - b * mx
    ss_tot = sum((y - my) ** 2 for y in ys)
    ss_res = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys))
    return a, b, (1.0 - ss_res / ss_tot) if ss_tot > 0 else 1.0


def fits(medians, per_iteration=False):
    out = {}
    for backend, rows in medians.items():
        if len(rows) < 2:
            continue
        pts = sorted((r["stages"], r["us"] / (r["iterations"] if per_iteration else 1.0))
                     for r in rows.values())
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        a, b, r2 = fit_line(xs, ys)
        _, p, r2_log = fit_line([math.log(x) for x in xs], [math.log(y) for y in ys])
        out[backend] = {"intercept_us": a, "slope_us_per_stage": b, "r2": r2, "exponent": p,
                        "r2_log": r2_log, "points": len(xs)}
    return out


def cell(row):
    if row is None:
        return "-"
    text = "%.0f" % row["us"] if row["us"] >= 100 else "%.1f" % row["us"]
    return text if row["solved"] >= 1.0 else text + " (not solved)"


def print_tables(medians, skipped, fitted, joints, markdown):
    order = [b for b in ["alddp", "ipopt", "ipopt-ss", "ceres", "nlopt"] if b in medians]
    order += sorted(b for b in medians if b not in order)
    stages = {}
    for rows in medians.values():
        for n, r in rows.items():
            stages[n] = r["stages"]
    head = ["backend"] + ["N=%d (%s st.)" % (n, stages.get(n, "?")) for n in joints]
    head += ["slope us/stage", "intercept us", "R^2", "exponent p"]
    lines = []
    for b in order:
        f = fitted.get(b)
        row = [b] + [cell(medians[b].get(n)) for n in joints]
        if f:
            row += ["%.2f" % f["slope_us_per_stage"], "%.1f" % f["intercept_us"],
                    "%.4f" % f["r2"], "%.2f" % f["exponent"]]
        else:
            row += ["-"] * 4
        lines.append(row)
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for row in lines:
            print("| " + " | ".join(row) + " |")
    else:
        widths = [max(len(r[i]) for r in [head] + lines) for i in range(len(head))]
        for row in [head] + lines:
            print("  ".join(c.rjust(w) for c, w in zip(row, widths)))
    for b, errs in sorted(skipped.items()):
        for n, msg in sorted(errs.items()):
            print("skipped chain/%s/%d: %s" % (b, n, msg))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bench", default=os.path.join(ROOT, "build/release/bench/sc_bench"))
    ap.add_argument("--repetitions", type=int, default=10)
    ap.add_argument("--time", choices=["real", "cpu"], default="real",
                    help="median wall (real) or CPU time of the solves")
    ap.add_argument("--json", help="read this saved sc_bench JSON instead of running")
    ap.add_argument("--save", help="write the raw sc_bench JSON here")
    ap.add_argument("--markdown", action="store_true", help="table as Markdown")
    args = ap.parse_args()
    if args.repetitions < 1:
        ap.error("--repetitions: expected >= 1, got %d" % args.repetitions)
    if args.json:
        with open(args.json) as f:
            report = json.load(f)
    else:
        report = run_benchmark(args.bench, args.repetitions)
    if args.save:
        with open(args.save, "w") as f:
            json.dump(report, f, indent=1)
    medians, skipped = collect(report, args.time + "_time")
    if not medians and not skipped:
        sys.exit("no chain/ benchmarks in the report")
    fitted = fits(medians)
    joints = sorted({n for rows in list(medians.values()) + list(skipped.values()) for n in rows})
    ctx = report.get("context", {})
    reps = sorted({r["repetitions"] for rows in medians.values() for r in rows.values()})
    print("%s time, medians of %s repetitions; %s, load average %s" % (
        args.time, "/".join(str(r) for r in reps), ctx.get("date", "?"),
        " ".join("%.2f" % x for x in ctx.get("load_avg", []))))
    print_tables(medians, skipped, fitted, joints, args.markdown)
    # Per backend iteration (what each counts: solvers/.../solver.h): the growth of one
    # iteration's cost, apart from how the iteration count changes with N.
    per_it = fits(medians, per_iteration=True)
    print("per iteration: " + "; ".join(
        "%s %.2f us/stage, R^2 %.4f, p %.2f" % (b, f["slope_us_per_stage"], f["r2"], f["exponent"])
        for b, f in per_it.items()))
    print(json.dumps({"fits": fitted, "per_iteration_fits": per_it}, indent=1))


if __name__ == "__main__":
    main()
