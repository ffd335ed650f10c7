"""``python -m applications engine [--json PATH] [--retune] [--steps K]``: tables 6.1 and 6.2.

Runs RHSC (6.23) and the delta-input MPC (6.25) for 1876 steps (30 s at 16 ms) of the cold-start
scenario with the stored tuning (``applications/engine/tuning.json``; ``--retune`` reruns the
tuning procedure of :mod:`applications.engine.tuning` with a progress display and stores it),
prints both tables beside the thesis' values, the thesis' claims row by row and the checks of
issue 12, and with ``--json`` writes per controller the tuned parameters, applied inputs,
outputs, references, per-step iterations, solve times and statuses.

Exit status 0 when every check holds, 1 otherwise (the claims are reported, not checked).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from . import scenario as S
from . import scoring, tuning

__all__ = ["add_arguments", "run", "checks", "compute"]


def add_arguments(parser) -> None:
    parser.add_argument("--json", metavar="PATH", help="write the runs and tables as JSON")
    parser.add_argument("--retune", action="store_true",
                        help="rerun the tuning procedure (minutes) and store it in tuning.json")
    parser.add_argument("--steps", type=int, default=S.STEPS,
                        help=f"closed-loop steps (default {S.STEPS}, the thesis' 30 s)")
    parser.add_argument("--workers", type=int, default=1, choices=(1, 2),
                        help="1 (default): the closed loops one after the other, each controller "
                             "alone; 2: two processes at once (half the wall time, but each loop's "
                             "solve times disturbed by the other)")
    parser.add_argument("--repeats", type=int, default=3,
                        help="with --workers 1: closed loops per controller in alternating order, "
                             "each step's solve time the median over them (default 3)")


def checks(runs: dict, t1: dict, t2: dict, steps: int = S.STEPS) -> list[tuple[str, bool, str]]:
    """The "Done when" checks of issue 12: ``(check, holds, detail)``; ``steps`` is the length
    the runs must have (the thesis' 1876 by default)."""
    out = []
    for name, r in runs.items():
        vb, vr = r.bound_violations()
        out.append((f"{name}: {steps} steps run", r.steps == steps, f"{r.steps}"))
        proj = " (inputs projected by rhsc_nonlinear, project_inputs)" if r.projection is None \
            else (f" (the actuator moved the controller's u by at most "
                  f"{float(np.max(r.projection)):.1e})")
        out.append((f"{name}: bounds (6.15) and rate bounds (6.16) to 1e-9", max(vb, vr) <= 1e-9,
                    f"worst violation {max(vb, vr):.1e}{proj}"))
        frac = float(np.mean(r.solved))
        out.append((f"{name}: >= 99 % of steps solved (not fallback)", frac >= 0.99,
                    f"{100 * frac:.2f} %"))
    worst = 0.0
    for tab in (t1, t2):
        for st in tab.values():
            worst = max(worst, abs(st.cumulative - st.samples * st.average)
                        / max(abs(st.cumulative), 1e-300))
    out.append(("cumulative = steps x average (rel 1e-9)", worst <= 1e-9, f"worst {worst:.1e}"))
    return out


def compute(params: dict, steps: int = S.STEPS, workers: int = 1, repeats: int = 3):
    runs = S.run_both(params, steps, workers=workers, repeats=repeats)
    return runs, scoring.table_6_1(runs), scoring.table_6_2(runs)


def run(args) -> int:
    if args.retune:
        print("retuning both controllers (same procedure, seed and budget) ...", file=sys.stderr)
        rec = tuning.tune_both(progress=tuning.print_progress)
        tuning.save(rec)
        print(f"stored {tuning.STORED}", file=sys.stderr)
    rec = tuning.load()
    params = {k: rec[k]["params"] for k in ("RHSC", "MPC")}
    if args.repeats < 1:
        print(f"--repeats must be at least 1, got {args.repeats}", file=sys.stderr)
        return 2
    runs, t1, t2 = compute(params, args.steps, args.workers, args.repeats)
    print(f"engine cold start, {args.steps} steps of {S.M.TS * 1e3:.0f} ms, N = {S.N}, "
          f"solver {S.SETTINGS.solver!r} (max {S.SETTINGS.max_iterations} iterations, tol "
          f"{S.SETTINGS.tol:g}) for both")
    for k in ("RHSC", "MPC"):
        print(f"  {k}: {params[k]}  (tuning index J = {rec[k]['J']:.4f}, "
              f"{rec[k]['evaluations']} evaluations, seed {rec[k]['seed']})")
    print()
    print(scoring.format_tables(t1, t2))
    print("claims of the thesis (ratio RHSC / MPC):")
    for claim, th, ours, ok in scoring.claims(t1, t2):
        print(f"  {claim:45} thesis {th:.3f}  here {ours:.3f}  "
              f"{'reproduced' if ok else 'not reproduced'}")
    print("\nmedian step time: " + ", ".join(
        f"{k} {1e3 * float(np.median(r.solve_times)):.1f} ms ({float(np.median(r.iterations)):.0f} "
        f"iterations)" for k, r in runs.items()) + f"; sample time {S.M.TS * 1e3:.0f} ms")
    print("\nchecks:")
    cks = checks(runs, t1, t2)
    for c, ok, detail in cks:
        print(f"  {'✓' if ok else '✗'} {c}: {detail}")
    if args.json:
        out = {"tuning": {k: {kk: vv for kk, vv in v.items() if kk != "log"} if isinstance(v, dict)
                          else v for k, v in rec.items()},
               "runs": {k: r.to_json() for k, r in runs.items()},
               "table_6_1": {f"{a} / {b}": vars(s) for (a, b), s in t1.items()},
               "table_6_2": {f"{a} / {b}": vars(s) for (a, b), s in t2.items()},
               "checks": [{"check": c, "holds": ok, "detail": d} for c, ok, d in cks]}
        Path(args.json).write_text(json.dumps(out))
        print(f"\nwrote {args.json}")
    return 0 if all(ok for _, ok, _ in cks) else 1
