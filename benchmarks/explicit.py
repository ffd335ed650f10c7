"""Benchmark: explicit RHSC (4.23) against explicit tracking MPC (2.27) (thesis section 8.3).

Run from the repository root::

    .venv/bin/python benchmarks/explicit.py

and the Markdown report is written to ``benchmarks/results/explicit.md`` (``--out`` to change
it; ``--quick`` for a smoke run with short horizons).

What is measured:

1. the mpQP solver (:func:`invsets.parametric.solve_mpqp`) on the condensed double integrator of
   issue 15 (``A = [[1, 1], [0, 1]]``, ``B = [0.5; 1]``, ``Q = I``, ``R = 1``, ``|x_i| <= 10``,
   ``|u_i| <= 1``, ``θ = x_0 ∈ [-10, 10]²``; also ``N = 5`` and ``|x| <= 5`` with
   ``B = [1; 0.5]``): regions, LPs/QPs, time (best of 3 runs, at the normal priority; the
   script lowers its own priority with ``os.nice(10)`` before part 2), and the PPOPT 1.6 figures of the
   issue (measured earlier on this machine, PPOPT is not a dependency); when a PPOPT
   installation is found in ``/tmp/ppvenv`` it is also run side by side (subprocess);
2. explicit (4.23) and explicit (2.27) (``Q = I, R = I, T = 100``) on the SISO (4.4.1) and
   MIMO (4.4.2) examples for growing ``N``: regions, stored facets, mpQP status and time,
   the median time of ``ExplicitController.evaluate`` (point location + affine law) on the
   states of a closed loop (figure 4.3 / 4.6 references), of the online lean DAQP evaluator
   ``controller.compile()`` and of the online ``step()`` (Clarabel) on the same instances, and
   the validation against the online QP (``validate``: largest input difference, uncovered
   feasible samples).  Each mpQP has a time limit (``--time-limit``, default 60 s) and a
   region limit (5000); a limited run is marked.  Horizons: SISO 1-6 and 8, MIMO 1-3 (the
   MIMO parameter is 5-dimensional and its partitions grow fastest).
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import os
import subprocess
import sys
import time
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import importlib.util  # noqa: E402

_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402

from invsets import Polytope, examples  # noqa: E402
from invsets.parametric import MPQP, solve_mpqp  # noqa: E402
from rhsc_linear import TrackingMPC, TrackingRHSC, simulate  # noqa: E402
from rhsc_linear.explicit import explicit  # noqa: E402

ROOT = _HERE.parent
PPOPT_ISSUE = {"N10": (83, 2.33, 25.6)}  # regions, geometric s, graph s (issue 15)
HORIZONS = {"SISO": (1, 2, 3, 4, 5, 6, 8), "MIMO": (1, 2, 3)}
QUICK = {"SISO": (1, 2, 3), "MIMO": (1, 2)}


def double_integrator(N, xmax=10.0, B=(0.5, 1.0)):
    """The condensed double integrator mpQP of issue 15 (θ = x_0)."""
    A = np.array([[1.0, 1.0], [0.0, 1.0]])
    B = np.array(B, dtype=float).reshape(2, 1)
    Phi = np.vstack([np.linalg.matrix_power(A, i) for i in range(1, N + 1)])
    Gam = np.zeros((2 * N, N))
    for i in range(1, N + 1):
        for j in range(i):
            Gam[2 * (i - 1) : 2 * i, j : j + 1] = np.linalg.matrix_power(A, i - 1 - j) @ B
    H = 2 * (Gam.T @ Gam + np.eye(N))
    F = 2 * Gam.T @ Phi
    G = np.vstack([np.eye(N), -np.eye(N), Gam, -Gam])
    w = np.concatenate([np.ones(2 * N), np.full(4 * N, xmax)])
    E = np.vstack([np.zeros((2 * N, 2)), -Phi, Phi])
    return MPQP(H, F, np.zeros(N), G, w, E, Polytope.box([-xmax] * 2, [xmax] * 2)), (H, F, G, w, E)


_PPOPT_SCRIPT = r"""
import json, sys, time, numpy as np
from ppopt.mpqp_program import MPQP_Program
from ppopt.mp_solvers.solve_mpqp import solve_mpqp, mpqp_algorithm
d = json.loads(sys.stdin.read())
H, F, G, w, E = (np.array(d[k]) for k in ("H", "F", "G", "w", "E"))
xmax = d["xmax"]
A_t = np.vstack([np.eye(2), -np.eye(2)]); b_t = np.full((4, 1), xmax)
prog = MPQP_Program(G, w.reshape(-1, 1), np.zeros((H.shape[0], 1)), F, H, A_t, b_t, E)
out = {}
for alg in ("geometric",):
    t0 = time.perf_counter()
    sol = solve_mpqp(prog, getattr(mpqp_algorithm, alg))
    out[alg] = [len(sol.critical_regions), time.perf_counter() - t0]
print(json.dumps(out))
"""


def _ppopt(data, xmax):
    py = Path("/tmp/ppvenv/bin/python")
    if not py.exists():
        return None
    payload = {k: np.asarray(v).tolist() for k, v in zip(("H", "F", "G", "w", "E"), data)}
    payload["xmax"] = xmax
    try:
        res = subprocess.run([str(py), "-c", _PPOPT_SCRIPT], input=json.dumps(payload),
                             capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if res.returncode != 0:
        return {"error": res.stderr.strip().splitlines()[-1] if res.stderr else "failed"}
    return json.loads(res.stdout.strip().splitlines()[-1])


def part_mpqp():
    rows = []
    for label, args in (("N10", (10,)), ("N5", (5,)), ("x5_B1_0.5 (N10)", (10, 5.0, (1.0, 0.5)))):
        prob, data = double_integrator(*args)
        best, sol = np.inf, None
        for _ in range(3):
            s = solve_mpqp(prob)
            if s.solve_time < best:
                best, sol = s.solve_time, s
        pp = _ppopt(data, args[1] if len(args) > 1 else 10.0)
        rows.append(dict(case=label, regions=len(sol), time=best, n_lp=sol.n_lp, n_qp=sol.n_qp,
                         status=sol.status, ppopt=pp))
        print(f"mpQP {label}: {sol.summary()} (best {best:.3f} s); PPOPT here: {pp}", flush=True)
    return rows


def _references():
    siso_r = np.concatenate([np.full(25, 0.5), np.full(25, -0.5), np.full(25, 0.0)])[:, None]
    mimo_r = np.vstack(
        [np.tile(v, (25, 1)) for v in ([0.4, -0.5], [-0.3, 0.6], [0.8, 0.3], [0.0, 0.0])]
    )
    return {"SISO": (examples.siso(), siso_r), "MIMO": (examples.mimo(), mimo_r)}


def _median_time(fn, xs, rs, repeats=3):
    best = np.full(len(xs), np.inf)
    gc.collect()
    gc.disable()
    try:
        for _ in range(repeats):
            for k in range(len(xs)):
                x, r = xs[k], rs[k]
                t0 = time.perf_counter()
                fn(x, r)
                best[k] = min(best[k], time.perf_counter() - t0)
    finally:
        gc.enable()
    return float(np.median(best))


def part_explicit(horizons, time_limit):
    rows = []
    for name, (ex, r_full) in _references().items():
        n, m = ex.B.shape
        base_r = TrackingRHSC(ex.design, ex.X, ex.U, 1)
        base_m = TrackingMPC(ex.A, ex.B, ex.C, ex.X, ex.U, 1, np.eye(n), np.eye(m), 100.0)
        for N in horizons[name]:
            for problem in ("(4.23)", "(2.27)"):
                if problem == "(4.23)":
                    ctrl = TrackingRHSC(ex.design, ex.X, ex.U, N, terminal_set=base_r.terminal_set)
                else:
                    ctrl = TrackingMPC(ex.A, ex.B, ex.C, ex.X, ex.U, N, np.eye(n), np.eye(m),
                                       100.0, terminal_set=base_m.terminal_set)
                e = explicit(ctrl, time_limit=time_limit, max_regions=5000)
                cl = simulate(ctrl, (ex.A, ex.B), np.zeros(n), r_full)
                xs = np.ascontiguousarray(cl.x[:-1])
                rs = np.ascontiguousarray(cl.r, dtype=float)
                f = ctrl.compile()
                t_exp = _median_time(e.evaluate, xs, rs)
                t_daqp = _median_time(f, xs, rs)
                t_step = _median_time(ctrl.step, xs, rs, repeats=1)
                val = e.validate(300, seed=1)
                noop = _median_time(lambda x, r: None, xs, rs)
                row = dict(example=name, N=N, problem=problem, theta_dim=e.problem.d,
                           qp=f"{ctrl.condensed_qp.nv} / {ctrl.condensed_qp.G.shape[0]}",
                           regions=e.n_regions, facets=e.n_facets, status=e.status,
                           time=e.solve_time, n_lp=e.solution.n_lp, evaluate=t_exp,
                           compiled=t_daqp, step=t_step, max_du=val["max_abs_du"],
                           uncovered=val["uncovered"], feasible=val["feasible"], noop=noop)
                rows.append(row)
                print(f"{name} N={N} {problem}: {e.n_regions} regions ({e.status}) in "
                      f"{e.solve_time:.2f} s; evaluate {1e6 * t_exp:.1f} µs, DAQP "
                      f"{1e6 * t_daqp:.1f} µs, step {1e6 * t_step:.0f} µs; max du "
                      f"{val['max_abs_du']:.1e}, uncovered {val['uncovered']}", flush=True)
    return rows


def _row(*cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def report(mp_rows, ex_rows, total, quick, load_start) -> str:
    mach = _common.machine("numpy", "scipy", "daqp", "clarabel")
    L = ["# Benchmark: explicit RHSC (4.23) against explicit tracking MPC (2.27)", ""]
    L += [
        f"Produced by `.venv/bin/python benchmarks/explicit.py`"
        f"{' --quick' if quick else ''} in {total:.0f} s; see the script's docstring.",
        "",
        f"Machine: date {datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z}, load average "
        f"(1 min) at the start {load_start:.2f}, at the end {os.getloadavg()[0]:.2f}, commit "
        f"{_common.git_commit(ROOT)}, " + ", ".join(f"{k} {v}" for k, v in mach.items()),
        "",
        "The machine is shared (2 cores, 4-5 sessions): times are pessimistic.  The `no-op` "
        "column is the median of an empty Python call timed the same way (the load's inflation "
        "of a ~0.05 µs call).",
        "",
        "## 1. The mpQP solver on the double integrator of issue 15",
        "",
        "| case | regions | status | time (best of 3) | LPs / QPs | PPOPT 1.6 (issue: 83 regions, "
        "geometric 2.33 s, graph 25.6 s, combinatorial > 400 s) | PPOPT side by side |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in mp_rows:
        pp = r["ppopt"]
        side = "not installed" if pp is None else (
            pp.get("error") if "error" in pp else
            ", ".join(f"{k}: {v[0]} regions, {v[1]:.2f} s" for k, v in pp.items()))
        issue = "83 regions, 2.33 s" if r["case"] == "N10" else "–"
        L.append(_row(r["case"], r["regions"], r["status"], f"{r['time']:.3f} s",
                      f"{r['n_lp']} / {r['n_qp']}", issue, side))
    L += [
        "",
        "## 2. Explicit (4.23) and explicit (2.27) against N",
        "",
        "θ = [x; c] (c = T r clipped, (4.23); c = T θ_r, (2.27)); `QP` = condensed variables / "
        "rows; `facets` = rows stored for point location; `evaluate` = "
        "`ExplicitController.evaluate(x, r)`, `DAQP` = online lean evaluator "
        "`controller.compile()`, `step` = online `controller.step` (Clarabel), medians over the "
        "closed-loop states; `max |Δu|` and `uncovered` from `validate(300)` (feasible samples "
        "in brackets).",
        "",
        _row("example", "N", "problem", "dim θ", "QP", "regions", "facets", "mpQP status",
             "mpQP time", "evaluate", "DAQP online", "step online", "max \\|Δu\\|",
             "uncovered (feasible)", "no-op"),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in ex_rows:
        L.append(_row(r["example"], r["N"], r["problem"], r["theta_dim"], r["qp"], r["regions"],
                      r["facets"], r["status"], f"{r['time']:.2f} s",
                      f"{1e6 * r['evaluate']:.1f} µs", f"{1e6 * r['compiled']:.1f} µs",
                      f"{1e6 * r['step']:.0f} µs", f"{r['max_du']:.0e}",
                      f"{r['uncovered']} ({r['feasible']})", f"{1e6 * r['noop']:.2f} µs"))
    L.append("")
    return "\n".join(L)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "explicit.md"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--skip-mpqp", action="store_true", help="skip part 1")
    args = ap.parse_args(argv)
    load_start = os.getloadavg()[0]
    t0 = time.perf_counter()
    mp_rows = [] if args.skip_mpqp else part_mpqp()
    # part 1 is short and timed at the normal priority; the long part 2 yields to other work
    if hasattr(os, "nice"):
        os.nice(10)
    ex_rows = part_explicit(QUICK if args.quick else HORIZONS, args.time_limit)
    text = report(mp_rows, ex_rows, time.perf_counter() - t0, args.quick, load_start)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
