"""Benchmark: per-step time and QP size of (4.23), (4.22), (2.27); QP built once vs each step.

Run from the repository root::

    .venv/bin/python benchmarks/rhsc_linear.py

and the Markdown report is written to ``benchmarks/results/rhsc_linear.md``
(``--out`` to change it; ``--quick`` for a smoke run with fewer steps).

What is measured, for both thesis examples (SISO 4.4.1, MIMO 4.4.2) and
N = 5, 10, 20, 40:

* problems: (4.23) ``TrackingRHSC(formulation="reduced")``, (4.22)
  ``TrackingRHSC(formulation="augmented")``, (2.27) ``TrackingMPC`` with
  ``Q = I, R = I, T = 100 I``.  Terminal sets are computed once per example
  (they do not depend on N) and passed in with ``terminal_set=``.
* problem instances: the states of a closed loop of (4.23) with the direct
  back end, driven by the reference of figure 4.3 (SISO, 75 steps) or 4.6
  (MIMO, 100 steps) from ``x(0) = 0``.  Every back end and problem is timed
  on the same (state, reference) pairs, one ``step`` call each; the
  "rebuild" baseline on an evenly spaced subset of them (it is slow).
* back ends (``SolverSettings.backend``):
  ``clarabel`` -- the QP assembled once, ``q``/``b`` updated in a persistent
  ``clarabel.DefaultSolver`` per step (the default);
  ``daqp`` -- the QP condensed once (states eliminated, inputs pre-stabilised
  by the terminal gain), the vectors ``f``/``b`` updated in a persistent
  ``daqp.Model`` per step (issue 15);
  ``compiled`` -- not a back end but the lean evaluator ``ctrl.compile()``:
  ``u = f(x, r)`` on the same condensed QP and DAQP, without argument checks
  and without building a ``StepResult``;
  ``cvxpy`` -- the same QP written with cvxpy Parameters (DPP), built once,
  re-solved through cvxpy with Clarabel;
  ``cvxpy-rebuild`` -- the naive baseline: a new cvxpy problem with the data
  as constants, built and solved every step.
* times: "step" is the wall-clock time of ``controller.step(x, r)`` (input
  checks, data update, solve, unpacking, fallback bookkeeping, result
  object); "Clarabel" is Clarabel's own ``solve_time`` as reported in the
  solution (for the cvxpy back ends this is cvxpy's
  ``solver_stats.solve_time``, the same number).  Clarabel's ``solve_time``
  includes its setup phase (equilibration, KKT factorisation set-up); for
  the persistent solver that set-up happened once, at construction, but is
  still included in the reported number.  "raw solve()" is therefore also
  given: the wall time of the bare ``DefaultSolver.solve()`` call after the
  data update, measured for the direct back end on the same instances.
* noise: the machine is shared, so the fast back ends make 3 passes over the
  instances and keep, per instance, the fastest pass (a pass that was
  descheduled by the OS costs a few ms and would otherwise dominate the p95);
  the garbage collector is off inside the timed loops.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import os
import platform
import sys
import time
from pathlib import Path

# This file is called rhsc_linear.py (and benchmarks/ holds an invsets.py): drop its own directory
# from the import path, or ``import rhsc_linear`` / ``import invsets`` would import the scripts.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
import importlib.util  # noqa: E402

# machine facts shared by the benchmark scripts, loaded by path (this folder is off sys.path)
_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402

from invsets import examples, invariant_sliding_domain, reduced_invariant_sliding_domain  # noqa: E402
from rhsc_linear import SolverSettings, TrackingMPC, TrackingRHSC, simulate  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
HORIZONS = (5, 10, 20, 40)
PROBLEMS = ("(4.23)", "(4.22)", "(2.27)")
BACKENDS = ("clarabel", "daqp", "compiled", "cvxpy", "cvxpy-rebuild")
REBUILD_SAMPLES = 15
_DEFAULT_OUT = str(ROOT / "benchmarks" / "results" / "rhsc_linear.md")
REPEATS = 3  # passes over the instances (fast back ends); per instance the fastest pass is kept


def _references():
    siso_r = np.concatenate([np.full(25, 0.5), np.full(25, -0.5), np.full(25, 0.0)])[:, None]
    mimo_r = np.vstack(
        [np.tile(v, (25, 1)) for v in ([0.4, -0.5], [-0.3, 0.6], [0.8, 0.3], [0.0, 0.0])]
    )
    return {"SISO": (examples.siso(), siso_r), "MIMO": (examples.mimo(), mimo_r)}


def _controller(problem, ex, N, sets, backend):
    s = SolverSettings(backend=backend)
    n, m = ex.B.shape
    if problem == "(4.23)":
        return TrackingRHSC(
            ex.design, ex.X, ex.U, N, "reduced", terminal_set=sets["Sbar"], settings=s
        )
    if problem == "(4.22)":
        return TrackingRHSC(
            ex.design, ex.X, ex.U, N, "augmented", terminal_set=sets["T"], settings=s
        )
    return TrackingMPC(
        ex.A,
        ex.B,
        ex.C,
        ex.X,
        ex.U,
        N,
        np.eye(n),
        np.eye(m),
        100.0,
        terminal_set=sets["T_mpc"],
        settings=s,
    )


def _time_compiled(f, xs, rs, idx):
    """Time the lean evaluator f(x, r) on instances idx (same tuple as _time_steps)."""
    wall, us = [], []
    gc.collect()
    gc.disable()
    try:
        for k in idx:
            x, r = xs[k], rs[k]
            t0 = time.perf_counter()
            u = f(x, r)
            wall.append(time.perf_counter() - t0)
            us.append(u)
    finally:
        gc.enable()
    n = len(wall)
    return np.array(wall), np.full(n, np.nan), np.full(n, -1), np.array(us), n - f.n_fallbacks


def _time_steps(ctrl, xs, rs, idx):
    """Time ctrl.step on instances idx: (times, Clarabel times, iterations, inputs, n_optimal)."""
    if not hasattr(ctrl, "step"):
        return _time_compiled(ctrl, xs, rs, idx)
    wall, solver, iters, us, n_opt = [], [], [], [], 0
    gc.collect()
    gc.disable()  # no collector pauses inside the timed calls
    try:
        for k in idx:
            t0 = time.perf_counter()
            res = ctrl.step(xs[k], rs[k])
            wall.append(time.perf_counter() - t0)
            solver.append(res.solver_time)
            iters.append(res.iterations)
            us.append(res.u)
            n_opt += res.optimal
    finally:
        gc.enable()
    return np.array(wall), np.array(solver), np.array(iters), np.array(us), n_opt


def _raw_solve_times(ctrl, xs, rs):
    """Wall time of the bare DefaultSolver.solve() call (after the data update), direct back end."""
    qp, solver = ctrl._qp, ctrl._clarabel._solver
    best = np.full(len(xs), np.inf)
    gc.disable()
    try:
        for _ in range(REPEATS):
            for k, (x, r) in enumerate(zip(xs, rs, strict=True)):
                p = ctrl._param(x, r)
                solver.update(q=qp.q(p), b=qp.b(p))
                t0 = time.perf_counter()
                solver.solve()
                best[k] = min(best[k], time.perf_counter() - t0)
    finally:
        gc.enable()
    return best


def _ms(v):
    return f"{1e3 * v:.3f}" if v < 0.01 else f"{1e3 * v:.2f}" if v < 1 else f"{1e3 * v:.0f}"


def _machine():
    cpu = _common.cpu_model()
    import clarabel
    import cvxpy
    import scipy

    commit = _common.git_commit(ROOT)
    return {
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "load average (1 min) at the end": f"{os.getloadavg()[0]:.2f}",
        "commit": commit,
        "nproc": os.cpu_count(),
        "cpu": cpu,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "cvxpy": cvxpy.__version__,
        "clarabel": clarabel.__version__,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=_DEFAULT_OUT)
    ap.add_argument("--quick", action="store_true", help="smoke run: N = 5, 10 and fewer instances")
    ap.add_argument(
        "--headline",
        action="store_true",
        help="only the issue-15 headline ((4.23), SISO, N = 5: clarabel, daqp, lean compile(), "
        "explicit evaluate), --runs runs of 15 passes, wall and CPU time; default output "
        "benchmarks/results/rhsc_linear_headline.md",
    )
    ap.add_argument("--runs", type=int, default=5, help="--headline: whole repetitions")
    args = ap.parse_args(argv)
    if args.headline:
        return _headline(args)
    horizons = HORIZONS[:2] if args.quick else HORIZONS
    t_start = time.perf_counter()
    rows, sizes = [], []
    headline = {}
    for name, (ex, r_full) in _references().items():
        t0 = time.perf_counter()
        n, m = ex.B.shape
        sets = {
            "Sbar": reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, warn=False),
            "T": invariant_sliding_domain(ex.design, ex.X, ex.U, warn=False),
        }
        sets["T_mpc"] = TrackingMPC(
            ex.A, ex.B, ex.C, ex.X, ex.U, 1, np.eye(n), np.eye(m), 100.0
        ).terminal_set
        print(
            f"{name}: terminal sets {time.perf_counter() - t0:.2f} s "
            f"(𝒮̄ {sets['Sbar'].n_facets}, 𝒯 {sets['T'].n_facets}, "
            f"(2.26) {sets['T_mpc'].n_facets} facets)",
            flush=True,
        )
        r = r_full[:30] if args.quick else r_full
        for N in horizons:
            ref = _controller("(4.23)", ex, N, sets, "clarabel")
            cl = simulate(ref, (ex.A, ex.B), np.zeros(n), r)
            xs, rs = np.ascontiguousarray(cl.x[:-1]), np.ascontiguousarray(cl.r, dtype=float)
            steps = len(rs)
            sample = np.unique(
                np.linspace(0, steps - 1, REBUILD_SAMPLES if not args.quick else 4).astype(int)
            )
            size_row = {"example": name, "N": N}
            for problem in PROBLEMS:
                per_backend = {}
                for backend in BACKENDS:
                    tb = time.perf_counter()
                    if backend == "compiled":
                        ctrl = _controller(problem, ex, N, sets, "clarabel").compile()
                    else:
                        ctrl = _controller(problem, ex, N, sets, backend)
                    t_build = time.perf_counter() - tb
                    first = None
                    if (
                        backend == "cvxpy"
                    ):  # the first solve compiles the DPP problem: time it separately
                        tf = time.perf_counter()
                        ctrl.step(xs[0], rs[0])
                        first = time.perf_counter() - tf
                    idx = sample if backend == "cvxpy-rebuild" else np.arange(steps)
                    wall, solver, iters, us, n_opt = _time_steps(ctrl, xs, rs, idx)
                    for _ in range(REPEATS - 1 if backend != "cvxpy-rebuild" else 0):
                        w2, s2, *_ = _time_steps(ctrl, xs, rs, idx)
                        wall, solver = np.minimum(wall, w2), np.minimum(solver, s2)
                    raw = _raw_solve_times(ctrl, xs, rs) if backend == "clarabel" else None
                    per_backend[backend] = (wall, us, idx)
                    row = {
                        "example": name,
                        "N": N,
                        "problem": problem,
                        "backend": backend,
                        "instances": len(idx),
                        "optimal": n_opt,
                        "median": float(np.median(wall)),
                        "p95": float(np.percentile(wall, 95)),
                        "clarabel": (
                            float(np.nanmedian(solver)) if np.any(np.isfinite(solver))
                            else float("nan")
                        ),
                        "raw": float(np.median(raw)) if raw is not None else float("nan"),
                        "iters": float(np.median(iters)),
                        "build": t_build,
                        "first": first,
                    }
                    rows.append(row)
                    if backend == "clarabel":
                        size_row[problem] = ctrl.qp_size
                        cq = ctrl.condensed_qp
                        size_row[problem + " condensed"] = (cq.nv, cq.G.shape[0])
                # the back ends solve the same problems: compare their inputs
                base_w, base_u, _ = per_backend["clarabel"]
                for backend in ("daqp", "compiled", "cvxpy", "cvxpy-rebuild"):
                    w, u, idx = per_backend[backend]
                    du = float(np.max(np.abs(u - base_u[idx])))
                    speed = float(np.median(w)) / float(np.median(base_w))
                    for row in rows[-len(BACKENDS):]:
                        if row["backend"] == backend:
                            row["max_du"], row["slower"] = du, speed
                print(
                    f"  {name} N={N:2d} {problem}: step {_ms(np.median(base_w))} ms (direct), "
                    f"{_ms(np.median(per_backend['daqp'][0]))} ms (daqp), "
                    f"{_ms(np.median(per_backend['compiled'][0]))} ms (compiled), "
                    f"{_ms(np.median(per_backend['cvxpy'][0]))} ms (cvxpy DPP), "
                    f"{_ms(np.median(per_backend['cvxpy-rebuild'][0]))} ms (rebuild)",
                    flush=True,
                )
            sizes.append(size_row)
    total = time.perf_counter() - t_start
    for row in rows:
        if row["example"] == "SISO" and row["N"] == 5 and row["problem"] == "(4.23)":
            headline[row["backend"]] = row
    report = _report(rows, sizes, headline, _machine(), total, args.quick)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(report)
    print(report)
    print(f"wrote {out} ({total:.0f} s)")
    h = headline["clarabel"]
    ok = (
        h["median"] <= 3 * h["clarabel"]
        and h["median"] >= 5 * headline["compiled"]["median"]
        and headline["cvxpy-rebuild"]["median"] >= 30 * h["median"]
        and all(
            s["(4.23)"].variables < s["(2.27)"].variables
            and s["(4.23)"].constraints < s["(2.27)"].constraints
            for s in sizes
        )
    )
    return 0 if ok else 1


HEADLINE_PASSES = 15


def _headline(args) -> int:
    """(4.23), SISO, N = 5 on the closed-loop instances of the full run: the direct Clarabel
    ``step()``, the ``daqp`` ``step()``, the lean ``compile()`` call and the explicit law's
    ``evaluate`` (``rhsc_linear.explicit``), each instance timed in
    ``HEADLINE_PASSES`` interleaved passes (the fastest kept, as in the full run), plus the CPU
    time of each whole pass (``time.process_time``), which the load of a shared machine
    inflates much less than the wall time."""
    t_start = time.perf_counter()
    load0 = os.getloadavg()[0]
    ex, r_full = _references()["SISO"]
    sets = {"Sbar": reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, warn=False)}
    ref = _controller("(4.23)", ex, 5, sets, "clarabel")
    cl = simulate(ref, (ex.A, ex.B), np.zeros(2), r_full)
    xs, rs = np.ascontiguousarray(cl.x[:-1]), np.ascontiguousarray(cl.r, dtype=float)
    idx = np.arange(len(rs))
    from rhsc_linear.explicit import explicit

    e = explicit(ref)

    class _Evaluate:  # ExplicitController.evaluate as a lean callable (it has a step() too)
        n_fallbacks = 0

        def __call__(self, x, r):
            return e.evaluate(x, r)

    ctrls = {
        "clarabel": ref,
        "daqp": _controller("(4.23)", ex, 5, sets, "daqp"),
        "compiled": ref.compile(),
        "explicit": _Evaluate(),
    }
    runs = {k: [] for k in ctrls}
    cpu = {k: [] for k in ctrls}
    inputs, solver = {}, {}
    for _ in range(args.runs):  # whole repetitions: the VM's speed drifts by ~40 % over minutes
        best = {k: np.full(len(idx), np.inf) for k in ctrls}
        for _ in range(HEADLINE_PASSES):
            for k, c in ctrls.items():  # interleaved: a slow moment hits all four
                wall, st, _, us, _ = _time_steps(c, xs, rs, idx)
                best[k] = np.minimum(best[k], wall)
                inputs[k], solver[k] = us, st
                call = c.step if hasattr(c, "step") else c
                gc.collect()
                gc.disable()
                try:
                    c0 = time.process_time()
                    for i in idx:
                        call(xs[i], rs[i])
                    cpu[k].append((time.process_time() - c0) / len(idx))
                finally:
                    gc.enable()
        for k in ctrls:
            runs[k].append(float(np.median(best[k])))
    load1 = os.getloadavg()[0]
    med = {k: float(np.median(v)) for k, v in runs.items()}
    cpu_med = {k: float(np.median(v)) for k, v in cpu.items()}
    du = {k: float(np.max(np.abs(inputs[k] - inputs["clarabel"])))
          for k in ("daqp", "compiled", "explicit")}
    us = lambda v: f"{1e6 * v:.1f} µs"  # noqa: E731
    ok = (med["compiled"] <= 30e-6 and med["clarabel"] >= 5 * med["compiled"]
          and med["explicit"] <= 10e-6)
    L = [
        "# Benchmark: issue 15's headline ((4.23), SISO, N = 5): condensed QP and explicit law",
        "",
        f"Produced by `.venv/bin/python benchmarks/rhsc_linear.py --headline` in "
        f"{time.perf_counter() - t_start:.0f} s: {len(idx)} closed-loop instances (the states "
        f"of figure 4.3's reference from x = 0, as in the full run), {args.runs} runs of "
        f"{HEADLINE_PASSES} interleaved passes; per run and instance the fastest pass is kept "
        "and the run's value is the median over the instances; the table gives the median of "
        "the runs (each run below it); CPU = `time.process_time` of a whole pass / instances, "
        "median over all passes.",
        "",
        "Machine: " + ", ".join(f"{k} {v}" for k, v in _machine().items())
        + f", load average (1 min) at the start {load0:.2f}, at the end {load1:.2f}",
        "",
        "| path | median wall (fastest of the passes per instance) | CPU per call (median pass) | speed-up over Clarabel `step()` (wall) "
        "| largest input difference from Clarabel |",
        "|---|---|---|---|---|",
        _row("`step()`, direct Clarabel (default)", us(med["clarabel"]), us(cpu_med["clarabel"]),
             "1.0x", "–"),
        _row("`step()`, back end `daqp`", us(med["daqp"]), us(cpu_med["daqp"]),
             f"{med['clarabel'] / med['daqp']:.1f}x", f"{du['daqp']:.1e}"),
        _row("lean `compile()(x, r)`", us(med["compiled"]), us(cpu_med["compiled"]),
             f"{med['clarabel'] / med['compiled']:.1f}x", f"{du['compiled']:.1e}"),
        _row(f"explicit `evaluate(x, r)` ({e.n_regions} regions, `rhsc_linear.explicit`)",
             us(med["explicit"]), us(cpu_med["explicit"]),
             f"{med['clarabel'] / med['explicit']:.1f}x", f"{du['explicit']:.1e}"),
        "",
        "Runs (median wall per call): " + "; ".join(
            f"{k} " + " / ".join(f"{1e6 * v:.1f}" for v in runs[k]) + " µs" for k in ctrls),
        "",
        f"DAQP's own solve time inside `step()` (median): {us(float(np.nanmedian(solver['daqp'])))}.",
        "",
        "Bars of issue 15: lean evaluator <= 30 µs: "
        + ("holds" if med["compiled"] <= 30e-6 else "NOT MET")
        + "; at least 5x faster than the direct Clarabel back end: "
        + ("holds" if med["clarabel"] >= 5 * med["compiled"] else "NOT MET")
        + "; explicit `evaluate` <= 10 µs: "
        + ("holds" if med["explicit"] <= 10e-6 else "NOT MET")
        + ".  The input differences are Clarabel's own tolerance (1e-8 on its gap: up to "
        "~1e-6 on the input, tests/rhsc_linear/test_linear_condensed.py).",
    ]
    out = Path(args.out if args.out != _DEFAULT_OUT else
               ROOT / "benchmarks" / "results" / "rhsc_linear_headline.md")
    out.write_text("\n".join(L) + "\n")
    print("\n".join(L))
    print(f"wrote {out}")
    return 0 if ok else 1


def _row(*cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _report(rows, sizes, headline, machine, total, quick) -> str:
    h, d, b = headline["clarabel"], headline["cvxpy"], headline["cvxpy-rebuild"]
    q, c = headline["daqp"], headline["compiled"]
    us = lambda v: f"{1e6 * v:.1f} µs"  # noqa: E731
    ms = lambda v: f"{_ms(v)} ms"  # noqa: E731
    L = ["# Benchmark: linear tracking RHSC (4.23), (4.22) and tracking MPC (2.27)", ""]
    L += [
        f"Produced by `.venv/bin/python benchmarks/rhsc_linear.py`{' --quick' if quick else ''} "
        f"in {total:.0f} s; see the script's docstring for what is measured.",
        "",
        "Machine: " + ", ".join(f"{k} {v}" for k, v in machine.items()),
        "",
        "Times are wall-clock on a shared 2-core machine; for the direct and DPP back ends each "
        f"instance is timed in {REPEATS} passes and the fastest kept (descheduling by the OS costs "
        "a few ms), the rebuild baseline is timed once per instance.",
        "",
        "## Headline: (4.23), SISO example, N = 5",
        "",
        "| quantity | value |",
        "|---|---|",
        _row(
            "median step time, QP built once, direct Clarabel (p95)",
            f"{ms(h['median'])} ({ms(h['p95'])})",
        ),
        _row("Clarabel's own solve_time (median; includes its set-up phase)", ms(h["clarabel"])),
        _row("raw `DefaultSolver.solve()` call (median)", ms(h["raw"])),
        _row("step time / Clarabel solve_time (bar: <= 3)", f"{h['median'] / h['clarabel']:.2f}"),
        _row("step time / raw solve() call", f"{h['median'] / h['raw']:.2f}"),
        _row(
            "median step time, cvxpy DPP re-solve (Clarabel solve_time)",
            f"{ms(d['median'])} ({ms(d['clarabel'])})",
        ),
        _row(
            "median step time, rebuild the cvxpy problem each step (Clarabel solve_time)",
            f"{ms(b['median'])} ({ms(b['clarabel'])})",
        ),
        _row(
            "speed-up of the direct QP over the rebuild baseline (bar: >= 30)",
            f"{b['median'] / h['median']:.0f}x",
        ),
        _row(
            "speed-up of the direct QP over the cvxpy DPP re-solve",
            f"{d['median'] / h['median']:.0f}x",
        ),
        "",
        "",
        "### Condensed back end (issue 15)",
        "",
        "| quantity | value |",
        "|---|---|",
        _row("median `step()`, back end `daqp` (p95)", f"{us(q['median'])} ({us(q['p95'])})"),
        _row("median DAQP solve time inside it (DAQP's own)", us(q["clarabel"])),
        _row(
            "median lean evaluator `compile()(x, r)` (p95)",
            f"{us(c['median'])} ({us(c['p95'])})",
        ),
        _row("bar: lean evaluator <= 30 µs", "holds" if c["median"] <= 30e-6 else "NOT MET"),
        _row(
            "speed-up of `step()` daqp over `step()` clarabel",
            f"{h['median'] / q['median']:.1f}x",
        ),
        _row(
            "speed-up of the lean evaluator over `step()` clarabel (bar: >= 5)",
            f"{h['median'] / c['median']:.1f}x",
        ),
        _row(
            "speed-up of the lean evaluator over the raw Clarabel `solve()` call",
            f"{h['raw'] / c['median']:.1f}x",
        ),
        _row(
            "largest input difference from the Clarabel back end (daqp / lean)",
            f"{q['max_du']:.1e} / {c['max_du']:.1e}",
        ),
        "",
        "## QP sizes (variables / constraints = equalities + inequalities, as handed to Clarabel)",
        "",
        "The measured state is data, not a variable; the 1-norm of (4.22)/(4.23) costs m auxiliary "
        "variables and 2m rows, the ∞-norm of (2.27) one variable and 2l rows.",
        "",
        "| example | N | (4.23) | (4.22) | (2.27) | (4.23) smaller than (2.27) "
        "| condensed (4.23) / (4.22) / (2.27): variables / rows |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in sizes:
        a, c, m = s["(4.23)"], s["(4.22)"], s["(2.27)"]
        smaller = a.variables < m.variables and a.constraints < m.constraints
        cond = " ; ".join(
            "{} / {}".format(*s[k + " condensed"]) for k in ("(4.23)", "(4.22)", "(2.27)")
        )
        L.append(
            _row(
                s["example"],
                s["N"],
                f"{a.variables} / {a.constraints}",
                f"{c.variables} / {c.constraints}",
                f"{m.variables} / {m.constraints}",
                "yes" if smaller else "NO",
                cond,
            )
        )
    L += [
        "",
        "## Per-step times [ms]",
        "",
        "`step` = wall time of `controller.step(x, r)` (for `compiled`: of the lean call "
        "`f(x, r)`); `Clarabel` = the solver's reported solve_time (DAQP's for `daqp`); `raw` = bare `solve()` call (direct back end only); `x slower` = median step "
        "time relative to the direct back end on the same instances; `max |Δu|` = largest "
        "difference of the applied input from the direct back end's.  `build` = constructor time "
        "(terminal set passed in); for the cvxpy back end `first` = the first step, which compiles "
        "the DPP problem.",
        "",
        _row(
            "example",
            "N",
            "problem",
            "backend",
            "instances (optimal)",
            "step median",
            "step p95",
            "Clarabel",
            "raw",
            "iterations",
            "x slower",
            "max \\|Δu\\|",
            "build / first",
        ),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        raw = _ms(r["raw"]) if np.isfinite(r["raw"]) else "–"
        slower = f"{r['slower']:.0f}" if "slower" in r else "1"
        du = f"{r['max_du']:.0e}" if "max_du" in r else "–"
        bf = _ms(r["build"]) + (f" / {_ms(r['first'])}" if r["first"] is not None else "")
        L.append(
            _row(
                r["example"],
                r["N"],
                r["problem"],
                r["backend"],
                f"{r['instances']} ({r['optimal']})",
                _ms(r["median"]),
                _ms(r["p95"]),
                _ms(r["clarabel"]),
                raw,
                f"{r['iters']:.0f}",
                slower,
                du,
                bf,
            )
        )
    L.append("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
