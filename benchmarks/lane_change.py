"""Benchmark: the chapter-7 RHSC step and one UKF-SLAM pass (algorithm 5) on ISO 3888-2.

Run from the repository root::

    .venv/bin/python benchmarks/lane_change.py [--x-end 30] [--out benchmarks/results/X.md]

The closed loop of section 7.5.2 from X = -10 m to ``--x-end`` (the entry and the first lane
change, where the solver works hardest).  "step" is the wall time of one ``controller.step``
(warm start, solve, verification), "solve" the solver call inside it; iterations are the
solver's.  RHSC rows: the toolkit set-up of ``applications/lane_change`` (analytic Jacobians,
𝒳 = {ẋ >= 1}, the ``rhsc_nonlinear`` SQP solver with DAQP subproblems, its default since
2026-12-17) against the baselines scipy's SLSQP (the previous default) with analytic Jacobians,
SLSQP with central-difference Jacobians, and SLSQP with the wide 𝒳 box (192 state rows).
SLAM rows: one pass of algorithm 5 with the 30-landmark map (prediction, vehicle update, 30
LIDAR returns each a full-state UKF update of dimension 66) with the linearised and the thesis'
cross-covariance (7.43).  The load average is recorded: the 2 cores are shared with other jobs.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or os.getcwd()).resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))
import importlib.util  # noqa: E402

_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402

from applications.lane_change import controller as C  # noqa: E402
from applications.lane_change.experiment import LaneChangeLoop  # noqa: E402
from rhsc_nonlinear import NLPSettings  # noqa: E402


class _Timed:
    """The controller with ``step`` timed (what :func:`rhsc_core.simulate` calls)."""

    def __init__(self, ctrl):
        self.ctrl, self.times, self.cpu = ctrl, [], []
        self.n, self.m, self.p = ctrl.n, ctrl.m, ctrl.p
        self.output = ctrl.output
        self.reference = getattr(ctrl, "reference", None)

    def step(self, *a, **kw):
        t, c = time.perf_counter(), time.process_time()
        res = self.ctrl.step(*a, **kw)
        self.times.append(time.perf_counter() - t)
        self.cpu.append(time.process_time() - c)
        return res


def _rhsc(label, x_end, *, analytic=True, states="speed", solver="sqp"):
    load0 = os.getloadavg()[0]
    loop = LaneChangeLoop(estimator="exact", X_end=x_end)
    loop.ctrl = _Timed(
        C.build_controller(
            loop.speed,
            loop.prm,
            analytic=analytic,
            states=states,
            settings=NLPSettings(max_iterations=100, tol=1e-8, solver=solver),
        )
    )
    r = loop.run()
    st = 1e3 * np.array(loop.ctrl.times)
    return dict(
        label=label,
        steps=r.steps,
        step=np.median(st),
        cpu=1e3 * np.median(loop.ctrl.cpu),
        p90=np.percentile(st, 90),
        solve=1e3 * np.median(r.solve_times),
        it=np.mean(r.iterations),
        itmed=np.median(r.iterations),
        fb=int(np.sum(r.fallbacks)),
        hits=r.checks()["cone_hits"],
        load=(load0, os.getloadavg()[0]),
    )


def _slam(label, x_end, cross):
    load0 = os.getloadavg()[0]
    loop = LaneChangeLoop(estimator="slam", X_end=x_end, cross=cross)
    r = loop.run()
    t = 1e3 * np.array(r.extra["slam_times"][1:])  # after the first scan: 30 landmarks, 30 updates
    return dict(
        label=label,
        steps=len(t),
        median=np.median(t),
        p90=np.percentile(t, 90),
        err=r.checks()["vehicle_error_max"],
        load=(load0, os.getloadavg()[0]),
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--x-end", type=float, default=30.0)
    ap.add_argument("--out", default=str(_HERE / "results" / "lane_change.md"))
    args = ap.parse_args(argv)
    rh = [
        _rhsc("analytic, 𝒳 = {ẋ ≥ 1}, SQP/DAQP (toolkit default)", args.x_end),
        _rhsc("analytic, 𝒳 = {ẋ ≥ 1}, SLSQP (baseline)", args.x_end, solver="slsqp"),
        _rhsc("central differences, 𝒳 = {ẋ ≥ 1}, SLSQP (baseline)", args.x_end, analytic=False,
              solver="slsqp"),
        _rhsc("analytic, wide 𝒳 box, SLSQP (baseline)", args.x_end, states="box", solver="slsqp"),
    ]
    for r in rh:
        print(r, flush=True)
    sl = [
        _slam("cross-covariance linearised (default)", args.x_end, "linearised"),
        _slam("cross-covariance kept at k-1 (7.43)", args.x_end, "thesis"),
    ]
    for r in sl:
        print(r, flush=True)
    base, base_cpu = rh[0]["step"], rh[0]["cpu"]
    info = _common.machine("numpy", "scipy")
    lines = [
        "# Chapter-7 lane change: RHSC step and UKF-SLAM pass (benchmarks/lane_change.py)",
        "",
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit "
        f"{_common.git_commit(_HERE.parent)}; {info['nproc']} cores, {info['cpu']}, "
        f"{info['platform']}, "
        f"Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}.",
        f"Closed loop of section 7.5.2 on ISO 3888-2, X = -10 m .. {args.x_end:g} m (entry and "
        "first lane "
        "change), N = 15, D(e) form (7.25), rate bound 0.0433 rad/sample, tol 1e-8, at most 100 "
        "iterations. "
        "Real time at Ts = 0.1 s means RHSC step + SLAM pass + path generation of at most 100 ms.",
        "",
        "| RHSC | steps | median step (ms) | ratio to default | median step CPU time (ms) | "
        "CPU ratio to default | p90 step (ms) | median solve (ms) "
        "| mean / median iterations | fallbacks | cone hits | load avg before/after |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rh:
        lines.append(
            f"| {r['label']} | {r['steps']} | {r['step']:.1f} | {r['step'] / base:.2f} | "
            f"{r['cpu']:.1f} | {r['cpu'] / base_cpu:.2f} | {r['p90']:.1f} "
            f"| {r['solve']:.1f} | {r['it']:.1f} / {r['itmed']:.0f} | {r['fb']} | {r['hits']} "
            f"| {r['load'][0]:.1f} / {r['load'][1]:.1f} |"
        )
    lines += [
        "",
        "| UKF-SLAM pass (30 landmarks, n̄ = 66) | passes | median (ms) | p90 (ms) | max vehicle "
        "error (m) "
        "| load avg before/after |",
        "|---|---|---|---|---|---|",
    ]
    for r in sl:
        lines.append(
            f"| {r['label']} | {r['steps']} | {r['median']:.1f} | {r['p90']:.1f} | {r['err']:.4f} "
            f"| {r['load'][0]:.1f} / {r['load'][1]:.1f} |"
        )
    lines += [
        "",
        "The load average shows how busy the 2 cores were (other sessions' jobs ran at the same "
        "time): "
        "wall times on an idle machine are lower.  The CPU time (`time.process_time` of this "
        "process around each step) is much less sensitive to the load and is the better "
        "estimate of an idle machine's step time when the load average is above 2.",
    ]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
