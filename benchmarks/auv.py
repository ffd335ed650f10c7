"""Benchmark: the chapter-5 AUV RHSC step, analytic Jacobians vs central differences.

Run from the repository root::

    .venv/bin/python benchmarks/auv.py [--steps 60] [--out benchmarks/results/auv.md]

Closed loop of section 5.4 (nominal, ρ = 0.9 and 0.6, N = 8, D(e) form, SLSQP), the first
``--steps`` controller samples (the turn onto segment A–B, the hardest part: the rest of the run
is cheaper).  "step" is the wall time of one ``controller.step`` (warm start, solve,
verification), "solve" the solver call; iterations are the solver's.  Baseline: the same
controller with the model's Jacobians left to rhsc_nonlinear's central differences.  A third row
per ρ runs the analytic model with ``NLPSettings(solver="sqp")`` (rhsc_nonlinear's SQP with DAQP
subproblems and a Gauss-Newton Hessian) instead of SLSQP, with the RMS gap of its cross-track
errors to the SLSQP run over the same samples.  The load average of the machine is recorded:
the 2 cores were shared with other jobs.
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

from applications.auv.experiment import run  # noqa: E402
from rhsc_nonlinear import NLPSettings  # noqa: E402

CONFIGS = (  # (label, analytic Jacobians, solver)
    ("analytic, SLSQP (toolkit)", True, "slsqp"),
    ("analytic, SQP/DAQP (toolkit)", True, "sqp"),
    ("central differences, SLSQP (baseline)", False, "slsqp"),
)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--out", default=str(_HERE / "results" / "auv.md"))
    args = ap.parse_args(argv)
    rows = []
    for rho in (0.9, 0.6):
        ref = None
        for label, analytic, solver in CONFIGS:
            load0 = os.getloadavg()[0]
            settings = NLPSettings(max_iterations=100, tol=1e-8, solver=solver)
            r = run(rho, "nominal", steps=args.steps, analytic=analytic, settings=settings)
            if ref is None:
                ref = r.cross_track
            gap = float(np.max(np.abs(r.cross_track - ref)))
            rows.append((rho, label, 1e3 * np.median(r.step_times), 1e3 * np.median(r.solve_times),
                         np.percentile(1e3 * r.step_times, 90), np.mean(r.iterations),
                         np.median(r.iterations), r.n_fallbacks, gap, load0, os.getloadavg()[0]))
            print(rows[-1], flush=True)
    info = _common.machine("numpy", "scipy")
    lines = [
        "# Chapter-5 AUV RHSC step time (benchmarks/auv.py)",
        "",
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit "
        f"{_common.git_commit(_HERE.parent)}; {info['nproc']} cores, {info['cpu']}, {info['platform']}, "
        f"Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}.",
        f"Closed loop of section 5.4, nominal scenario, first {args.steps} samples (the turn onto A–B), "
        "N = 8, D(e) form, tol 1e-8, at most 100 iterations, bound 25 rad/s². "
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
                lines.append(f"\nρ = {rho}: {r[1]} median step {r[2]:.1f} ms = baseline / {base[2] / r[2]:.1f}.")
    lines += ["", "The load average shows how busy the 2 cores were (other jobs, including this session's own, ran at the same "
              "time): times on an idle machine are lower."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
