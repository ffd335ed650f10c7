"""Benchmark: nonlinear RHSC (3.22)/(3.25) against the delta-input MPC (2.33), same solver, one run.

Run from the repository root::

    .venv/bin/python benchmarks/rhsc_nonlinear.py

and the Markdown table is written to ``benchmarks/results/rhsc_nonlinear.md``
(``--out`` to change it, ``--quick`` for one repetition).

Plant and controllers: the oscillator of section 3.5 (3.50)-(3.53), N = 4,
analytic Jacobians.  RHSC: rho = 0.8, r = 0.8, terminal set S of figure 3.5
(:func:`rhsc_nonlinear.examples.oscillator_rhsc`).  Delta-input MPC (2.33):
Q = 1, R = 0.1, terminal set X_f = X (the oscillator has no terminal set for
(2.33) in the thesis), same :class:`rhsc_nonlinear.NLPSettings`.

Solvers: scipy's SLSQP (the package's default and reference), trust-constr, and the package's
own SQP with DAQP subproblems (``NLPSettings(solver="sqp")``, Gauss-Newton/BFGS Hessian by
default, "SQP/DAQP BFGS" with ``hessian="bfgs"``), on the same problems in the same run.

Each configuration runs the closed loop for ``STEPS`` steps from each of the
``STARTS`` (all feasible for (3.22)), ``REPS`` times; every step is timed.
"solve" is the wall time of the scipy ``minimize`` call, "step" the whole
``controller.step`` (warm start, solve, verification, fallback logic).
"transient" restricts the statistics to the first 10 steps of each run, where
the state is off the sliding surface; later steps start from an optimal warm
start (remark 3.3) and finish in one iteration.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

# ``benchmarks/invsets.py`` (another benchmark) would shadow the ``invsets`` package when this
# script's folder is sys.path[0]; drop that entry before importing the toolkit.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or os.getcwd()).resolve() != _HERE]
import importlib.util  # noqa: E402

# machine facts shared by the benchmark scripts, loaded by path (this folder is off sys.path)
_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402
import scipy  # noqa: E402

from invsets.examples import oscillator  # noqa: E402
from rhsc_nonlinear import DeltaInputMPC, NLPSettings  # noqa: E402
from rhsc_nonlinear.examples import oscillator_model, oscillator_rhsc  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STEPS = 50
STARTS = ([0.0, 0.0], [0.582, -0.986], [0.319, -0.562], [0.08, 0.659], [0.716, 0.13])
REPS = 3
TRANSIENT = 10


def _cpu_model() -> str:
    return _common.cpu_model()


def _git_commit() -> str:
    return _common.git_commit(ROOT)


def run_loop(ctrl, f, x0, steps, u_prev=None):
    """Closed loop with per-step timing; returns (solve times, step times, iterations, y_end, ok, fallbacks)."""
    x = np.asarray(x0, dtype=float)
    prev, up = None, None if u_prev is None else np.asarray(u_prev, dtype=float)
    solve, step, its, oks, fbs = [], [], [], [], [0, 0]
    for _ in range(steps):
        t0 = time.perf_counter()
        res = ctrl.step(x, u_prev=up, previous=prev)
        step.append(time.perf_counter() - t0)
        solve.append(res.solve_time)
        its.append(res.iterations)
        oks.append(res.admissible)
        if res.fallback:  # [solver failed, solver's point costlier than the shifted plan (3.33)]
            fbs[0 if res.status != "suboptimal" else 1] += 1
        x = f(x, res.u)
        prev, up = res, np.array(res.u)
    return np.array(solve), np.array(step), np.array(its), float(x[0]), all(oks), fbs


def configurations(quick: bool):
    osc = oscillator()
    mdl = oscillator_model(osc)

    def mpc(settings):
        return DeltaInputMPC(
            mdl, osc.X, osc.U, osc.N, Q=[1.0], R=[0.1], reference=[osc.r], settings=settings
        )

    seq, sim = NLPSettings(transcription="sequential"), NLPSettings(transcription="simultaneous")
    tc = NLPSettings(solver="trust-constr", transcription="sequential")
    cold = NLPSettings(transcription="sequential", warm_start=False)
    sqp = NLPSettings(solver="sqp", transcription="sequential")
    sqp_sim = NLPSettings(solver="sqp", transcription="simultaneous")
    sqp_bfgs = NLPSettings(solver="sqp", transcription="sequential", hessian="bfgs")
    reps_tc = 1
    return [
        ("RHSC (3.22) Ψ", "SQP/DAQP", "sequential", oscillator_rhsc(settings=sqp), REPS),
        (
            "RHSC (3.25) D(e)",
            "SQP/DAQP",
            "sequential",
            oscillator_rhsc(formulation="difference", settings=sqp),
            REPS,
        ),
        ("delta-input MPC (2.33)", "SQP/DAQP", "sequential", mpc(sqp), REPS),
        ("RHSC (3.22) Ψ", "SQP/DAQP", "simultaneous", oscillator_rhsc(settings=sqp_sim), REPS),
        ("delta-input MPC (2.33)", "SQP/DAQP", "simultaneous", mpc(sqp_sim), REPS),
        ("RHSC (3.22) Ψ", "SQP/DAQP BFGS", "sequential", oscillator_rhsc(settings=sqp_bfgs), REPS),
        ("delta-input MPC (2.33)", "SQP/DAQP BFGS", "sequential", mpc(sqp_bfgs), REPS),
        ("RHSC (3.22) Ψ", "SLSQP", "sequential", oscillator_rhsc(settings=seq), REPS),
        (
            "RHSC (3.25) D(e)",
            "SLSQP",
            "sequential",
            oscillator_rhsc(formulation="difference", settings=seq),
            REPS,
        ),
        ("delta-input MPC (2.33)", "SLSQP", "sequential", mpc(seq), REPS),
        ("RHSC (3.22) Ψ", "SLSQP", "simultaneous", oscillator_rhsc(settings=sim), REPS),
        (
            "RHSC (3.25) D(e)",
            "SLSQP",
            "simultaneous",
            oscillator_rhsc(formulation="difference", settings=sim),
            REPS,
        ),
        ("delta-input MPC (2.33)", "SLSQP", "simultaneous", mpc(sim), REPS),
        (
            "RHSC (3.22) Ψ, no warm start",
            "SLSQP",
            "sequential",
            oscillator_rhsc(settings=cold),
            REPS,
        ),
        ("RHSC (3.22) Ψ", "trust-constr", "sequential", oscillator_rhsc(settings=tc), reps_tc),
        ("delta-input MPC (2.33)", "trust-constr", "sequential", mpc(tc), reps_tc),
    ]


def _ms(a, q) -> str:
    return f"{1e3 * float(np.percentile(a, q)):.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out", type=Path, default=ROOT / "benchmarks" / "results" / "rhsc_nonlinear.md"
    )
    ap.add_argument("--quick", action="store_true", help="one repetition of every configuration")
    args = ap.parse_args(argv)
    osc = oscillator()
    rows = []
    load0 = " ".join(f"{v:.2f}" for v in os.getloadavg())
    t_all = time.perf_counter()
    for name, solver, transcription, ctrl, reps in configurations(args.quick):
        reps = 1 if args.quick else reps
        run_loop(ctrl, osc.f, STARTS[0], 3, u_prev=[0.0])  # warm-up (imports, caches)
        S, T, ITS, err, ok, fb = [], [], [], [], True, np.zeros(2, dtype=int)
        ST, IT, C0, I0 = [], [], [], []
        for _ in range(reps):
            for x0 in STARTS:
                s, t, it, y_end, ok_run, fbs = run_loop(ctrl, osc.f, x0, STEPS, u_prev=[0.0])
                S.append(s)
                T.append(t)
                ITS.append(it)
                ST.append(s[:TRANSIENT])
                C0.append(s[0])
                I0.append(it[0])
                IT.append(it[:TRANSIENT])
                err.append(abs(y_end - osc.r))
                ok &= ok_run
                fb += np.array(fbs)
        S, T, ITS, ST, IT = (np.concatenate(v) for v in (S, T, ITS, ST, IT))
        rows.append(
            dict(
                name=name,
                solver=solver,
                transcription=transcription,
                n=S.size,
                solve_med=_ms(S, 50),
                solve_p95=_ms(S, 95),
                step_med=_ms(T, 50),
                step_p95=_ms(T, 95),
                tr_med=_ms(ST, 50),
                tr_p95=_ms(ST, 95),
                it_med=f"{np.median(ITS):.0f}",
                it_p95=f"{np.percentile(ITS, 95):.0f}",
                it_tr=f"{np.median(IT):.0f}/{np.max(IT)}",
                cold=f"{1e3 * np.median(C0):.2f} / {np.median(I0):.0f}",
                err=f"{max(err):.1e}",
                ok="yes" if ok else "NO",
                fb=f"{fb[0]} / {fb[1]}",
            )
        )
        print(
            f"{name:32s} {solver:12s} {transcription:12s} solve median {rows[-1]['solve_med']} ms, "
            f"p95 {rows[-1]['solve_p95']} ms, iterations median {rows[-1]['it_med']}, "
            f"max |y - r| at end {rows[-1]['err']}",
            flush=True,
        )
    total = time.perf_counter() - t_all

    lines = [
        "# Nonlinear RHSC vs delta-input MPC: per-step solve time and iterations",
        "",
        "Produced by `.venv/bin/python benchmarks/rhsc_nonlinear.py` (see its docstring for the set-up).",
        "",
        "| machine | |",
        "|---|---|",
        f"| date | {datetime.datetime.now().astimezone().isoformat(timespec='seconds')} |",
        f"| CPU | {_cpu_model()} |",
        f"| nproc | {os.cpu_count()} |",
        f"| Python | {platform.python_version()} ({sys.implementation.name}) |",
        f"| numpy / scipy | {np.__version__} / {scipy.__version__} |",
        f"| platform | {platform.platform()} |",
        f"| commit | {_git_commit()} |",
        f"| load average before / after | {load0} / {' '.join(f'{v:.2f}' for v in os.getloadavg())} |",
        f"| wall time of the run | {total:.1f} s |",
        "",
        f"Oscillator of section 3.5, N = 4, closed loops of {STEPS} steps from {len(STARTS)} feasible "
        f"initial states ({', '.join(str(s) for s in STARTS)}), repeated {1 if args.quick else REPS} times "
        "(trust-constr once); times in milliseconds per step.  'transient' = the first "
        f"{TRANSIENT} steps of each run.  Iterations 'transient' = median/max over those steps.  "
        "'first step (cold)' = median over the initial states of the first step, which has no previous "
        "plan.",
        "",
        "| controller | solver | transcription | steps | solve median | solve p95 | transient solve median "
        "| transient solve p95 | first step (cold): solve / iterations | step median | step p95 | iterations median | iterations p95 "
        "| iterations transient | max \\|y - r\\| at end | all steps feasible "
        "| fallbacks (solver failed / solver point costlier) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['name']} | {r['solver']} | {r['transcription']} | {r['n']} | {r['solve_med']} "
            f"| {r['solve_p95']} | {r['tr_med']} | {r['tr_p95']} | {r['cold']} | {r['step_med']} | {r['step_p95']} "
            f"| {r['it_med']} | {r['it_p95']} | {r['it_tr']} | {r['err']} | {r['ok']} | {r['fb']} |"
        )
    lines += ["", "## Reading", ""] + _notes(rows)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out} ({total:.1f} s)")
    return 0


def _notes(rows) -> list[str]:
    """Observations computed from this run's numbers (no fixed text about who wins)."""
    by = {(r["name"], r["solver"], r["transcription"]): r for r in rows}
    out = []
    a = by[("RHSC (3.22) Ψ", "SLSQP", "sequential")]
    b = by[("delta-input MPC (2.33)", "SLSQP", "sequential")]
    out.append(
        f"- SLSQP, sequential: RHSC (3.22) median solve {a['solve_med']} ms (p95 {a['solve_p95']}), "
        f"delta-input MPC {b['solve_med']} ms (p95 {b['solve_p95']}); median iterations "
        f"{a['it_med']} vs {b['it_med']}.  After its first step the RHSC's shifted plan (3.33) is "
        "already optimal here, so most RHSC steps end after one iteration; the delta-input MPC's "
        "shifted plan (last input held) is not.  The cold first step compares the NLPs "
        f"themselves: {a['cold']} (RHSC) vs {b['cold']} (MPC) ms / iterations."
    )
    c = by[("RHSC (3.22) Ψ, no warm start", "SLSQP", "sequential")]
    out.append(
        f"- Warm start (3.33): median iterations {a['it_med']} with it, {c['it_med']} without; "
        f"median solve {a['solve_med']} vs {c['solve_med']} ms; transient p95 {a['tr_p95']} vs "
        f"{c['tr_p95']} ms.  Without a previous plan the controller starts from the equivalent "
        "control rolled out and saturated into U, which is itself optimal once the state is in S, "
        "so the two differ only off the surface."
    )
    s = by[("RHSC (3.22) Ψ", "SLSQP", "simultaneous")]
    out.append(
        f"- Transcription (RHSC Ψ, SLSQP): sequential {a['solve_med']} ms, simultaneous "
        f"{s['solve_med']} ms median solve; transient {a['tr_med']} vs {s['tr_med']} ms."
    )
    t = by[("RHSC (3.22) Ψ", "trust-constr", "sequential")]
    out.append(
        f"- trust-constr vs SLSQP (RHSC Ψ, sequential): median solve {t['solve_med']} vs "
        f"{a['solve_med']} ms, transient {t['tr_med']} vs {a['tr_med']} ms.  Its fallbacks "
        f"({t['fb']}) are steps where its point, accurate to its gtol only, cost more than the "
        "shifted plan, which the controller then applies (remark 3.4)."
    )
    q = by[("RHSC (3.22) Ψ", "SQP/DAQP", "sequential")]
    qm = by[("delta-input MPC (2.33)", "SQP/DAQP", "sequential")]
    qb = by[("delta-input MPC (2.33)", "SQP/DAQP BFGS", "sequential")]
    ratio = float(a["solve_med"]) / float(q["solve_med"])
    ratio_m = float(b["solve_med"]) / float(qm["solve_med"])
    out.append(
        f"- SQP/DAQP (`solver=\"sqp\"`) vs SLSQP, sequential: RHSC Ψ median solve {q['solve_med']} "
        f"vs {a['solve_med']} ms ({ratio:.1f}x), cold first step {q['cold']} vs {a['cold']}; "
        f"delta-input MPC {qm['solve_med']} vs {b['solve_med']} ms ({ratio_m:.1f}x), median "
        f"iterations {qm['it_med']} vs {b['it_med']} (BFGS Hessian only: {qb['solve_med']} ms, "
        f"{qb['it_med']} iterations).  Same closed loops: max |y - r| at the end "
        f"{q['err']} / {qm['err']} vs {a['err']} / {b['err']}."
    )
    out.append(
        "- The machine is shared (2 cores, other jobs running, see the load average): absolute "
        "times are indicative, the ratios between rows of one run are the result."
    )
    return out


if __name__ == "__main__":
    raise SystemExit(main())
