"""Chapter 6 benchmark: per-step solve time, step time and iterations of RHSC (6.23) and the
delta-input MPC (6.25) on the cold-start run, the new solver path beside the previous one.

    .venv/bin/python benchmarks/engine.py [--steps K]      # writes benchmarks/results/engine.md

In one process, one after the other, for each controller (stored tuning) over ``K`` steps
(default 1876, the thesis' 30 s):

* "SLSQP (previous)": :data:`applications.engine.scenario.SLSQP_SETTINGS` -- scipy's SLSQP, the
  applied input projected by the application's ``Actuator`` (the set-up of the first full run);
* "SQP/DAQP (new)": :data:`applications.engine.scenario.SETTINGS` -- ``rhsc_nonlinear``'s
  ``solver="sqp"`` (dense QP subproblems solved by DAQP, Gauss-Newton/BFGS Hessian) with
  ``project_inputs=True``.

"solve" is the solver call (``StepResult.solve_time``), "step" the whole ``controller.step``
(warm start, equivalent control, solve, verification, fallback logic), both wall time; "step
CPU" is the thread's CPU time of the step (``time.thread_time``), which the other sessions'
load does not inflate (the code is single-threaded), so it is what the step costs on a quiet
machine up to cache effects.  A fixed reference
computation (the engine model's ``f`` and Jacobians and one dense solve, the kind of work a step
does) is timed before, between and after the runs, to show how steady the load was across the
runs whose ratios are compared.  What the new path would take on the quiet machine is estimated
from the previous path, whose median solve time on the quiet machine is known
(:data:`QUIET_SLSQP_SOLVE_MS`): ``new * quiet_previous / previous``, both measured here in the
same run.  The machine's load average is recorded beside.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or os.getcwd()).resolve() != _HERE]
ROOT = _HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
import importlib.util  # noqa: E402

_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402

from applications.engine import model as M  # noqa: E402
from applications.engine import scenario as S  # noqa: E402
from applications.engine import tuning  # noqa: E402

OUT = _HERE / "results" / "engine.md"
#: median solve time [ms] of the previous path (SLSQP) on the quiet machine: the stored full run
#: of commit aa9549f (applications/engine/results/full_run.json, 1876 steps, 2026-12-17 05:36 UTC,
#: the two controllers in two processes on the two cores, no other session running)
QUIET_SLSQP_SOLVE_MS = {"RHSC": 41.31, "MPC": 39.41}
PATHS = (("SLSQP (previous)", S.SLSQP_SETTINGS), ("SQP/DAQP (new)", S.SETTINGS))


def reference_computation(reps: int = 200) -> float:
    """Milliseconds for a fixed workload: ``reps`` x (engine ``f`` + Jacobians at a fixed point,
    and a 15 x 15 dense solve)."""
    x = np.array(S.X0)
    u = np.array(S.U_PREV)
    A = np.eye(15) * 4 + np.ones((15, 15))
    b = np.arange(15.0)
    t0 = time.perf_counter()
    for _ in range(reps):
        M.f(x, u)
        M.jacobians(x, u)
        np.linalg.solve(A, b)
    return 1e3 * (time.perf_counter() - t0)


class _Timed:
    """The controller with the wall time of each ``step`` recorded."""

    def __init__(self, controller):
        self.controller = controller
        self.settings = controller.settings
        self.n, self.m, self.p = controller.n, controller.m, controller.p
        self.output = controller.output
        self.times: list[float] = []
        self.cpu: list[float] = []

    def step(self, x, r=None, *, u_prev=None, previous=None):
        c0, t0 = time.thread_time(), time.perf_counter()
        res = self.controller.step(x, r, u_prev=u_prev, previous=previous)
        self.times.append(time.perf_counter() - t0)
        self.cpu.append(time.thread_time() - c0)
        return res


def measure(steps: int):
    """Runs of both controllers on both paths, and the reference computation between them."""
    params = {k: v["params"] for k, v in tuning.load().items() if k in ("RHSC", "MPC")}
    refs = [reference_computation()]
    loads = [os.getloadavg()]
    rows = []
    for name in ("RHSC", "MPC"):
        runs = {}
        for label, settings in PATHS:
            timed = _Timed(S.build(name, params[name], settings))
            run = S.run(timed, steps, name=name)
            runs[label] = run
            rows.append((name, label, run, np.array(timed.times), np.array(timed.cpu)))
            refs.append(reference_computation())
            loads.append(os.getloadavg())
            print(f"{name} {label}: median solve {1e3 * np.median(run.solve_times):.2f} ms, "
                  f"mean iterations {run.iterations.mean():.2f}", file=sys.stderr)
    return rows, refs, loads


def _fmt_load(la):
    return " ".join(f"{v:.2f}" for v in la)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=S.STEPS)
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    rows, refs, loads = measure(args.steps)
    wall = time.perf_counter() - t0
    info = _common.machine("numpy", "scipy", "daqp")
    ref_med = float(np.median(refs))
    lines = [
        "# Engine cold start (chapter 6): per-step solve time, step time and iterations",
        "",
        "Produced by `.venv/bin/python benchmarks/engine.py` (see its docstring).  Both solver "
        "paths of both controllers, one after the other in one process, stored tuning, "
        f"{args.steps} steps each; times in ms, sample time 16 ms.",
        "",
        "| machine | |",
        "|---|---|",
        f"| date | {datetime.now(timezone.utc).isoformat(timespec='seconds')} |",
        f"| CPU | {info['cpu']} |",
        f"| nproc | {info['nproc']} |",
        f"| numpy / scipy / daqp | {info['numpy']} / {info['scipy']} / {info['daqp']} |",
        f"| commit | {_common.git_commit(ROOT)} |",
        f"| load average (1/5/15 min) at start, after each run | "
        + "; ".join(_fmt_load(la) for la in loads) + " |",
        f"| reference computation (ms), start and after each run | "
        + ", ".join(f"{r:.1f}" for r in refs) + f" (median {ref_med:.1f}) |",
        f"| wall time | {wall:.0f} s |",
        "",
        "| controller | solver path | steps | solve median | solve p95 | step median | step p95 "
        "| step CPU median | step CPU p95 | iterations median | iterations mean | iterations max "
        "| solved (not fallback) | statuses | step median < 16 ms | step CPU median < 16 ms |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    by = {}
    for name, label, run, st, cpu in rows:
        sv = 1e3 * np.asarray(run.solve_times)
        stp = 1e3 * st
        cp = 1e3 * cpu
        it = run.iterations
        counts = {s: run.statuses.count(s) for s in sorted(set(run.statuses))}
        by[(name, label)] = (run, sv, stp, cp)
        lines.append(
            f"| {name} | {label} | {run.steps} | {np.median(sv):.2f} | "
            f"{np.percentile(sv, 95):.2f} | {np.median(stp):.2f} | {np.percentile(stp, 95):.2f} | "
            f"{np.median(cp):.2f} | {np.percentile(cp, 95):.2f} | "
            f"{np.median(it):.0f} | {it.mean():.2f} | {it.max():.0f} | "
            f"{100 * float(np.mean(run.solved)):.2f} % | "
            + ", ".join(f"{k} {v}" for k, v in counts.items())
            + f" | {'yes' if np.median(stp) < 16 else 'no'} | {'yes' if np.median(cp) < 16 else 'no'} |"
        )
    lines += ["", "Ratios (previous / new, same process and load):", ""]
    lines += ["| controller | solve median | step median | step CPU median | mean iterations "
              "| max \\|u_new - u_prev\\| / range | max \\|y_new - y_prev\\| (omega_e, mdot_f, T_exh) |",
              "|---|---|---|---|---|---|---|"]
    span = np.array(M.U_UP) - np.array(M.U_LOW)
    for name in ("RHSC", "MPC"):
        (ro, so, to, co), (rn, sn, tn, cn) = by[(name, PATHS[0][0])], by[(name, PATHS[1][0])]
        du = float(np.max(np.abs(rn.u - ro.u) / span))
        dy = np.max(np.abs(rn.y - ro.y), axis=0)
        lines.append(
            f"| {name} | {np.median(so) / np.median(sn):.1f} | {np.median(to) / np.median(tn):.1f} "
            f"| {np.median(co) / np.median(cn):.1f} "
            f"| {ro.iterations.mean() / rn.iterations.mean():.2f} | {du:.1e} | "
            + ", ".join(f"{v:.2e}" for v in dy) + " |"
        )
    lines += ["", "Estimate for the quiet machine (median solve time of the new path x quiet / "
              "measured median of the previous path; the step time scaled alike):", "",
              "| controller | previous on the quiet machine | scale factor of this run "
              "| new solve median, quiet (est.) | new step median, quiet (est.) |",
              "|---|---|---|---|---|"]
    for name in ("RHSC", "MPC"):
        (ro, so, to, co), (rn, sn, tn, cn) = by[(name, PATHS[0][0])], by[(name, PATHS[1][0])]
        k = QUIET_SLSQP_SOLVE_MS[name] / float(np.median(so))
        lines.append(f"| {name} | {QUIET_SLSQP_SOLVE_MS[name]:.2f} | {k:.2f} | "
                     f"{k * np.median(sn):.2f} | {k * np.median(tn):.2f} |")
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
