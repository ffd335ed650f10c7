"""Benchmark: the chapter-5 AUV RHSC step, SQP/DAQP vs SLSQP, analytic vs central-difference Jacobians.

Run from the repository root::

    .venv/bin/python benchmarks/auv.py [--steps 60] [--cost-steps 40] [--out benchmarks/results/auv.md]

Closed loop of section 5.4 (nominal, ρ = 0.9 and 0.6, N = 8, D(e) form), the first ``--steps``
controller samples (the turn onto segment A–B, the hardest part: the rest of the run is
cheaper).  "step" is the wall time of one ``controller.step`` (warm start, solve,
verification), "solve" the solver call; iterations are the solver's.  Rows per ρ: the default
:data:`applications.auv.experiment.SETTINGS` (rhsc_nonlinear's SQP with DAQP subproblems and a
Gauss-Newton Hessian, ``solver="sqp"``), the same with scipy's SLSQP
(:data:`~applications.auv.experiment.SLSQP_SETTINGS`, ``--solver slsqp``), and the baseline with
the model's Jacobians left to rhsc_nonlinear's central differences (SQP), each with the largest
gap of its cross-track errors to the first row over the same samples.

A second table compares the optima: along the default closed loop (first ``--cost-steps``
samples), every step is also solved by SLSQP with ftol 1e-12 and up to 500 iterations from the
same state and the same previous plan, and the two costs (5.18) are compared (the NLP of the
thesis' operator has many near-zero-cost minimisers, so the applied inputs may differ while the
costs agree).  The load average of the machine is recorded: the 2 cores were shared with other
jobs.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
from pathlib import Path

_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or os.getcwd()).resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))
import importlib.util  # noqa: E402

_spec = importlib.util.spec_from_file_location("_bench_common", _HERE / "_common.py")
_common = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_common)

import numpy as np  # noqa: E402

from applications.auv.experiment import (  # noqa: E402
    SCENARIOS,
    SETTINGS,
    SLSQP_SETTINGS,
    X0,
    build_controller,
    run,
)
from applications.auv.model import AUVParameters, RK4Plant  # noqa: E402
from rhsc_nonlinear import NLPSettings  # noqa: E402

CONFIGS = (  # (label, analytic Jacobians, settings)
    ("analytic, SQP/DAQP (default)", True, SETTINGS),
    ("analytic, SLSQP (--solver slsqp)", True, SLSQP_SETTINGS),
    ("central differences, SQP/DAQP (baseline)", False, SETTINGS),
)
TIGHT_SLSQP = NLPSettings(solver="slsqp", tol=1e-12, max_iterations=500)


def cost_gap(rho: float, steps: int) -> dict:
    """Along the default closed loop, the cost of the SQP plan vs tight SLSQP's from the same
    state and previous plan (the second table of the module docstring)."""
    sc = SCENARIOS["nominal"]
    a = build_controller(rho, sc, settings=SETTINGS)
    b = build_controller(rho, sc, settings=TIGHT_SLSQP)
    plant = RK4Plant(AUVParameters())
    x, prev, up = np.array(X0, dtype=float), None, np.zeros(2)
    ja, jb, du, ita, itb = [], [], [], [], []
    for _ in range(steps):
        ra = a.step(x, None, u_prev=up, previous=prev)
        rb = b.controllers[a.segments[-1]].step(x, None, u_prev=up, previous=prev)
        ja.append(ra.cost), jb.append(rb.cost), du.append(float(np.max(np.abs(ra.u - rb.u))))
        ita.append(ra.iterations), itb.append(rb.iterations)
        prev, up, x = ra, ra.u, plant(x, ra.u)
    ja, jb = np.array(ja), np.array(jb)
    return dict(rho=rho, steps=steps, j_sqp=np.median(ja), j_slsqp=np.median(jb), j_first=(ja[0], jb[0]),
                lower=float(np.mean(ja <= jb * (1 + 1e-6) + 1e-12)), worst=float(np.max(ja - jb)),
                du_med=float(np.median(du)), du_max=float(np.max(du)), it_sqp=float(np.mean(ita)),
                it_slsqp=float(np.mean(itb)))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--cost-steps", type=int, default=40)
    ap.add_argument("--out", default=str(_HERE / "results" / "auv.md"))
    args = ap.parse_args(argv)
    rows = []
    for rho in (0.9, 0.6):
        ref = None
        for label, analytic, settings in CONFIGS:
            load0 = os.getloadavg()[0]
            r = run(rho, "nominal", steps=args.steps, analytic=analytic, settings=settings)
            if ref is None:
                ref = r.cross_track
            gap = float(np.max(np.abs(r.cross_track - ref)))
            rows.append((rho, label, 1e3 * np.median(r.step_times), 1e3 * np.median(r.solve_times),
                         np.percentile(1e3 * r.step_times, 90), np.mean(r.iterations),
                         np.median(r.iterations), r.n_fallbacks, gap, load0, os.getloadavg()[0]))
            print(rows[-1], flush=True)
    gaps = []
    for rho in (0.9, 0.6):
        load0 = os.getloadavg()[0]
        gaps.append((cost_gap(rho, args.cost_steps), load0, os.getloadavg()[0]))
        print(gaps[-1], flush=True)
    info = _common.machine("numpy", "scipy")
    lines = [
        "# Chapter-5 AUV RHSC step time (benchmarks/auv.py)",
        "",
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit "
        f"{_common.git_commit(_HERE.parent)}; {info['nproc']} cores, {info['cpu']}, {info['platform']}, "
        f"Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}.",
        f"Closed loop of section 5.4, nominal scenario, first {args.steps} samples (the turn onto A–B), "
        "N = 8, D(e) form, tol 1e-8, at most 100 iterations, bound 25 rad/s² (SQP rows: applied inputs "
        "projected onto the box, `project_inputs=True`). "
        "Real time at Ts = 0.1 s means a step of at most 100 ms.",
        "",
        "| ρ | Jacobians, solver | median step (ms) | median solve (ms) | p90 step (ms) | mean iterations "
        "| median iterations | fallbacks | max gap of e to row 1 (m) | load avg before/after |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for rho, kind, st, so, p90, it, itm, fb, gap, l0, l1 in rows:
        lines.append(f"| {rho} | {kind} | {st:.1f} | {so:.1f} | {p90:.1f} | {it:.1f} | {itm:.0f} | {fb} "
                     f"| {gap:.1e} | {l0:.1f} / {l1:.1f} |")
    for rho in (0.9, 0.6):
        base = next(r for r in rows if r[0] == rho and r[1].startswith("central"))
        for r in rows:
            if r[0] == rho and not r[1].startswith("central"):
                lines.append(f"\nρ = {rho}: {r[1]} median step {r[2]:.1f} ms = central-difference baseline / "
                             f"{base[2] / r[2]:.1f}.")
    lines += ["", f"Optima along the default closed loop (first {args.cost_steps} samples): the SQP plan's cost "
              "(5.18) vs SLSQP's (ftol 1e-12, at most 500 iterations) from the same state and previous plan.", "",
              "| ρ | median cost SQP / SLSQP | first step SQP / SLSQP | steps with SQP cost ≤ SLSQP's (1e-6 rel.) "
              "| largest cost excess of SQP | median / max abs(u_SQP − u_SLSQP) (rad/s²) | mean iterations SQP / SLSQP "
              "| load avg before/after |",
              "|---|---|---|---|---|---|---|---|"]
    for g, l0, l1 in gaps:
        lines.append(f"| {g['rho']} | {g['j_sqp']:.2e} / {g['j_slsqp']:.2e} | {g['j_first'][0]:.6e} / "
                     f"{g['j_first'][1]:.6e} | {100 * g['lower']:.0f} % | {g['worst']:.1e} | {g['du_med']:.1e} / "
                     f"{g['du_max']:.2f} | {g['it_sqp']:.1f} / {g['it_slsqp']:.1f} | {l0:.1f} / {l1:.1f} |")
    lines += ["", "The load average shows how busy the 2 cores were (other jobs, including this session's own, ran at the same "
              "time): times on an idle machine are lower."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
