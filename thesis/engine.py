"""Thesis-vs-computed rows of chapter 6 (engine cold start, RHSC against delta-input MPC) and
figures 6.2-6.4.

:func:`thesis_rows` runs both closed loops of :mod:`applications.engine` with the stored tuning
(each alone, five times in alternating order, for solve times that compare) for the first ``HARNESS_STEPS = 250`` of the thesis' 1876 steps (4 of 30 s:
the transient, where nearly all of the error is; the full run takes about a minute of wall time
on the 2 loaded cores with the sqp solver, several with SLSQP, and is taken from the stored run) and returns rows for the checks of issue 12 and the
thesis' claims (RHSC/MPC ratios of tables 6.1/6.2) on it; the claims on the full run and
``fig_6_2.png`` .. ``fig_6_4.png`` come from the stored full run
(``applications/engine/results/full_run.json``, written by ``python -m applications engine
--json``), so the main job redraws the committed figures exactly.  A claim row is ✓ when the claim is reproduced with the
substitute scenario (``applications/engine/NOTES.md``), ✗ when not.  The full 1876-step tables
are printed by ``python -m applications engine``.
"""

from __future__ import annotations

import pathlib

from applications.engine import cli, scenario, scoring
from figures import fig_6_2, fig_6_3, fig_6_4

from .report import Row

__all__ = ["thesis_rows", "HARNESS_STEPS"]

HARNESS_STEPS = 250


#: the full 1876-step run of ``python -m applications engine --json`` with the stored tuning
FULL_RUN = pathlib.Path(__file__).resolve().parents[1] / "applications/engine/results/full_run.json"


def thesis_rows(figdir, steps: int = HARNESS_STEPS) -> list[Row]:
    """Run both closed loops for ``steps`` steps (the checks and claims on them), write figures
    6.2-6.4 of the stored full run (:data:`FULL_RUN`, the 30 s of the thesis' figures; the live
    run's when it is missing) into ``figdir``, and return the table rows, with the claims of
    tables 6.1/6.2 on the full run."""
    figdir = pathlib.Path(figdir)
    figdir.mkdir(parents=True, exist_ok=True)
    runs = fig_6_2.run(steps)
    full = scenario.load_runs(FULL_RUN) if FULL_RUN.is_file() else None
    for mod in (fig_6_2, fig_6_3, fig_6_4):
        mod.make(figdir, runs if full is None else full)
    t1, t2 = scoring.table_6_1(runs), scoring.table_6_2(runs)
    rows = []
    thesis = {"steps run": f"1876 samples (here the first {steps})",
              "bounds": "u_l <= u <= u_u, |du| <= u_r",
              "solved": "flag 0 except a few flag-4 steps",
              "cumulative": "cumulative = 1876 x average"}
    for check, ok, detail in cli.checks(runs, t1, t2, steps):
        key = next(k for k in thesis if k in check)
        rows.append(Row(f"6 {check}", thesis[key], detail, bool(ok)))
    for claim, th, ours, ok in scoring.claims(t1, t2):
        rows.append(Row(f"6 claim, first {steps} steps: {claim} (RHSC/MPC)", f"{th:.3f}",
                        f"{ours:.3f}", bool(ok), claim=True))
    if full is not None:
        f1, f2 = scoring.table_6_1(full), scoring.table_6_2(full)
        n = full["RHSC"].u.shape[0]
        for claim, th, ours, ok in scoring.claims(f1, f2):
            rows.append(Row(f"6 claim, stored full run ({n} steps): {claim} (RHSC/MPC)",
                            f"{th:.3f}", f"{ours:.3f}", bool(ok), claim=True))
    return rows
