"""Benchmark: the chapter-5 AUV RHSC step, analytic Jacobians vs central differences.

Run from the repository root::

    .venv/bin/python benchmarks/auv.py [--steps 60] [--out benchmarks/results/auv.md]

Closed loop of section 5.4 (nominal, ρ = 0.9 and 0.6, N = 8, D(e) form, SLSQP), the first
``--steps`` controller samples (the turn onto segment A–B, the hardest part: the rest of the run
is cheaper).  "step" is the wall time of one ``controller.step`` (warm start, solve,
verification), "solve" the scipy ``minimize`` call; iterations are SLSQP's.  Baseline: the same
controller with the model's Jacobians left to rhsc_nonlinear's central differences.  The load
average of the machine is recorded: the 2 cores were shared with other jobs.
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--out", default=str(_HERE / "results" / "auv.md"))
    args = ap.parse_args(argv)
    rows = []
    for rho in (0.9, 0.6):
        for analytic in (True, False):
            load0 = os.getloadavg()[0]
            r = run(rho, "nominal", steps=args.steps, analytic=analytic)
            rows.append((rho, "analytic (toolkit)" if analytic else "central differences (baseline)",
                         1e3 * np.median(r.step_times), 1e3 * np.median(r.solve_times),
                         np.percentile(1e3 * r.step_times, 90), np.mean(r.iterations),
                         np.median(r.iterations), r.n_fallbacks, load0, os.getloadavg()[0]))
            print(rows[-1], flush=True)
    info = _common.machine("numpy", "scipy")
    lines = [
        "# Chapter-5 AUV RHSC step time (benchmarks/auv.py)",
        "",
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, commit "
        f"{_common.git_commit(_HERE.parent)}; {info['nproc']} cores, {info['cpu']}, {info['platform']}, "
        f"Python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}.",
        f"Closed loop of section 5.4, nominal scenario, first {args.steps} samples (the turn onto A–B), "
        "N = 8, D(e) form, SLSQP (ftol 1e-8, at most 100 iterations), bound 25 rad/s². "
        "Real time at Ts = 0.1 s means a step of at most 100 ms.",
        "",
        "| ρ | Jacobians | median step (ms) | median solve (ms) | p90 step (ms) | mean iterations "
        "| median iterations | fallbacks | load avg before/after |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for rho, kind, st, so, p90, it, itm, fb, l0, l1 in rows:
        lines.append(f"| {rho} | {kind} | {st:.1f} | {so:.1f} | {p90:.1f} | {it:.1f} | {itm:.0f} | {fb} "
                     f"| {l0:.1f} / {l1:.1f} |")
    lines += ["", "The load average shows how busy the 2 cores were (other jobs, including this session's own, ran at the same "
              "time): times on an idle machine are lower."]
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
