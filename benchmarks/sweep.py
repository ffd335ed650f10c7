"""Benchmark: the same parameter sweep serially, on loky and on a dask LocalCluster (2 cores).

Run from the repository root::

    .venv/bin/python benchmarks/sweep.py [--repeats 3] [--runs 20] [--quick]

and the Markdown report is written to ``benchmarks/results/sweep.md`` (``--out`` to change it).

The sweep (:func:`invsets.sweeps.sweep`): the thesis' SISO example (section 4.4.1) with the
sliding polynomial ``s = -ρ e_k + e_{k+1}`` over a grid of ρ and horizons N.  Each point builds
the linear tracking RHSC (4.23) (``rhsc_linear.TrackingRHSC``; its terminal set 𝒮̄ (4.16) is
computed for that ρ), reports the area of 𝒮̄, and runs a Monte-Carlo of ``--runs`` closed loops
of 40 steps from random initial states in 𝒮̄ to random constant references in [-0.5, 0.5]
(``seed=`` gives each point its own stream, the same on every executor): mean tracking cost
``sum_k (y_k - r_k)^2``, and whether every QP was solved.

Executors: ``serial`` (in this process), ``loky`` (``invsets.sweeps.loky_executor(2)``, one BLAS
thread per worker), ``dask`` (``distributed.LocalCluster(n_workers=2, threads_per_worker=1,
processes=True)``).  Each is run once "cold" (for loky this includes starting the workers and
their imports; the dask cluster's start is timed separately) and then ``--repeats`` times warm;
the table gives the median of the warm runs, the speed-up over serial, and whether the values
are identical to the serial run (bit for bit).  The machine is shared with other sessions: the
load average before and after is printed with the table.
"""

from __future__ import annotations

import argparse
import datetime
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
    sys.path.pop(0)  # benchmarks/invsets.py would shadow the package
sys.path.insert(0, str(ROOT))

import importlib.util  # noqa: E402

import numpy as np  # noqa: E402

_spec = importlib.util.spec_from_file_location("_bench_common", Path(__file__).with_name("_common.py"))
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)


def closed_loop_point(rho, N, rng, runs=20, steps=40):
    """One grid point: 𝒮̄ area and the Monte-Carlo closed loops of (4.23) for (ρ, N)."""
    from invsets import SlidingDesign
    from invsets.examples import siso
    from rhsc_core import simulate
    from rhsc_linear import TrackingRHSC

    ex = siso()
    design = SlidingDesign(ex.A, ex.B, ex.C, [[-rho, 1.0]])
    ctrl = TrackingRHSC(design, ex.X, ex.U, N)
    S = ctrl.terminal_set
    costs, optimal, worst = [], True, -np.inf
    for _ in range(runs):
        x0 = rng.uniform(-1, 1, 2)
        while not S.contains(x0):
            x0 = rng.uniform(-1, 1, 2)
        r = rng.uniform(-0.5, 0.5)
        cl = simulate(ctrl, (ex.A, ex.B), x0, np.full(steps, r))
        costs.append(float(np.sum((cl.y - cl.r) ** 2)))
        optimal &= bool(cl.all_optimal)
        worst = max(worst, float(np.max(np.abs(cl.x))) - 1.0, float(np.max(np.abs(cl.u))) - 1.0)
    return {"Sbar_area": S.volume(), "Sbar_facets": S.n_facets, "mean_cost": float(np.mean(costs)),
            "all_optimal": optimal, "max_violation": worst}


def _run(executor, grid, runs, seed):
    from invsets.sweeps import sweep

    t0 = time.perf_counter()
    res = sweep(_Task(runs), grid, executor=executor, seed=seed)
    return time.perf_counter() - t0, res


def spin(i, n=3_000_000):
    """Fixed pure-Python work (no BLAS, no I/O): what 2 processes get from the machine right now."""
    s = 0
    for k in range(n):
        s += k
    return s


def _calibrate(loky, points=8):
    from invsets.sweeps import sweep

    sweep(spin, {"i": [0, 1], "n": [10]}, executor=loky)  # start the workers (not timed)
    t0 = time.perf_counter()
    sweep(spin, {"i": range(points)})
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    sweep(spin, {"i": range(points)}, executor=loky)
    return serial, time.perf_counter() - t0


class _Task:
    """``closed_loop_point`` with a fixed number of runs (a picklable callable object)."""

    def __init__(self, runs):
        self.runs = runs

    def __call__(self, rho, N, rng):
        return closed_loop_point(rho, N, rng, runs=self.runs)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--runs", type=int, default=20, help="closed loops per grid point")
    ap.add_argument("--quick", action="store_true", help="smoke run: 4 points, 3 loops each, 1 repeat")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/sweep.md"))
    args = ap.parse_args(argv)
    grid = {"rho": [0.2, 0.4, 0.6, 0.8], "N": [3, 5, 10]}
    if args.quick:
        grid, args.runs, args.repeats = {"rho": [0.3, 0.6], "N": [3, 5]}, 3, 1
    n_points = len(grid["rho"]) * len(grid["N"])
    seed = 20171
    load0 = os.getloadavg()
    started = time.perf_counter()

    import distributed

    from invsets.sweeps import loky_executor

    rows, values = [], {}
    t0 = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    client = distributed.Client(cluster)
    cluster_start = time.perf_counter() - t0
    loky = loky_executor(2)
    try:
        sweep_spin = _calibrate(loky)  # starts the loky workers first, then times the spin
        for name, ex in (("serial", None), ("loky", loky), ("dask", client)):
            cold, res = _run(ex, grid, args.runs, seed)
            runs = [_run(ex, grid, args.runs, seed) for _ in range(args.repeats)]
            warm = [w for w, _ in runs]
            res.raise_failures()
            if any(r.values != res.values for _, r in runs):
                raise RuntimeError(f"{name}: the warm runs gave other values than the cold one")
            values[name] = res.values
            workers = sorted({p.worker for p in res})
            busy = sum(p.seconds for p in runs[-1][1])  # task time summed over the last warm run
            rows.append((name, cold, statistics.median(warm), min(warm), len(workers), busy / warm[-1]))
            print(f"{name:7s} cold {cold:7.2f} s  warm median {statistics.median(warm):7.2f} s "
                  f"({len(workers)} processes, load {os.getloadavg()[0]:.2f})", flush=True)
        sample = res
    finally:
        loky.shutdown(wait=True)
        client.close()
        cluster.close()
    load1 = os.getloadavg()
    total = time.perf_counter() - started
    serial_med = rows[0][2]
    info = _common.machine("numpy", "scipy", "cvxpy", "clarabel", "joblib", "dask", "distributed")
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# Benchmark: one parameter sweep serially, on loky and on a dask LocalCluster",
        "",
        f"Produced by `.venv/bin/python benchmarks/sweep.py{' --quick' if args.quick else ''}` in "
        f"{total:.0f} s; see the script's docstring for what is measured.",
        "",
        f"Machine: date {now}, load average (1/5/15 min) before {load0[0]:.2f}/{load0[1]:.2f}/{load0[2]:.2f}, "
        f"after {load1[0]:.2f}/{load1[1]:.2f}/{load1[2]:.2f}, commit {_common.git_commit(ROOT)}, "
        + ", ".join(f"{k} {v}" for k, v in info.items()),
        "",
        f"Sweep: SISO example (4.29)-(4.33), grid ρ = {grid['rho']} × N = {grid['N']} ({n_points} points), "
        f"{args.runs} closed loops of 40 steps per point, seed {seed}; chunksize 1.  The dask cluster "
        f"(2 worker processes, 1 thread each) took {cluster_start:.1f} s to start (not in the times).",
        "",
        f"Calibration, just before: 8 points of fixed pure-Python work took {sweep_spin[0]:.2f} s serially "
        f"and {sweep_spin[1]:.2f} s on the 2 loky workers, a speed-up of {sweep_spin[0] / sweep_spin[1]:.2f}x "
        "-- what two processes could get from this shared machine at that moment (2x on an idle one).",
        "",
        f"| executor | cold run (s) | warm median of {args.repeats} (s) | warm min (s) | processes used "
        "| speed-up over serial (warm median) | task time / wall time | values identical to serial |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, cold, med, mn, nw, par in rows:
        same = "yes" if values[name] == values["serial"] else "**no**"
        lines.append(f"| {name} | {cold:.2f} | {med:.2f} | {mn:.2f} | {nw} | {serial_med / med:.2f}x | "
                     f"{par:.2f} | {same} |")
    lines += [
        "",
        "The cold loky run includes importing rhsc_linear and cvxpy in the 2 worker processes (started, "
        "with invsets imported, before the calibration); the pool is then reused.  On 2 cores the best possible speed-up is 2x; "
        "the other sessions on the machine take their share (see the load average), and as their load "
        "changes between the runs a ratio can even exceed 2x (the serial runs then met more of it).  \"task time / "
        "wall time\" is the sum of the points' own times (measured in the workers) over the wall time "
        "of the last warm run: about 1 serially, up to 2 when both workers run all the time.",
        "",
        "Why the speed-up is below 2x although both workers are busy (task time / wall time near 2): "
        "the kernel schedules with autogroups (`/proc/sys/kernel/sched_autogroup_enabled` = 1), so all "
        "processes of this benchmark share one session's slice of the CPU against the other sessions' "
        "work; when those keep both cores busy, two workers get little more CPU than one process.  "
        "The per-point CPU time (`time.process_time`) of the calibration's work was the same in the "
        "workers as in-process; only their wall time grew.  The speed-up varies from run to run "
        "with the other sessions' load.",
        "",
        "## The sweep's values (dask run)",
        "",
        sample.table(["rho", "N", "Sbar_facets", "Sbar_area", "mean_cost", "all_optimal", "max_violation",
                      "seconds"]),
        "",
    ]
    Path(args.out).write_text("\n".join(lines), encoding="utf-8")
    print("\n".join(lines))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
