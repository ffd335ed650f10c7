"""Thesis-vs-computed rows of chapter 5 (HippoCampus AUV, table 5.2) and figures 5.3-5.10.

The closed loops of section 5.4 take 15 s to 2 min each on this 2-core machine (300 samples; 5
nominal + 25 perturbed runs), too long for the main job's 5-minute budget, so :func:`thesis_rows`
reads the runs that ``python -m applications auv --json`` wrote into ``applications/auv/results/``
(:mod:`applications.auv.cache`: ``nominal.json`` and every ``perturbed*.json`` with the default
solver SQP/DAQP, G5.16; the perturbed row is the mean over the noise seeds 0-4, G5.11; see
``applications/auv/NOTES.md``) and, to show that the cache is not stale, re-runs the first 3 s
of the nominal ρ = 0.9 loop live and compares its cross-track errors with the cached ones.
Every row says that it is cached.  Beside the table: the same rows with scipy's SLSQP
(``results/slsqp/``, sessions 1-2) and the studies of ``results/variants/`` (the consistent
operator, the roll loop on ``cos θ · φ``, other readings of the bounds G5.4 and of the D_A error
G5.6, and how often ρ = 0.975 reaches D–E over every cached noise seed).  Figures 5.3-5.10 are drawn from the same cache (no
simulation).
"""

from __future__ import annotations

import json

import numpy as np

from applications.auv.cache import RESULTS, SLSQP_RESULTS, VARIANTS, load_runs
from applications.auv.experiment import RHOS, THESIS_TABLE_5_2, run

from .report import Row

__all__ = ["thesis_rows", "RESULTS", "SLSQP_RESULTS", "SOLVER", "LIVE_STEPS"]

SOLVER = "sqp"  #: the solver of table 5.2 (applications.auv.experiment.SETTINGS, G5.16)
LIVE_STEPS = 30


SEEDS = (0, 1, 2, 3, 4)  # G5.11


def _row_values(runs) -> dict:
    """``{(scenario, ρ): (mean RMS, D–E reached, runs)}`` of a list of cached runs."""
    by: dict = {}
    for r in runs:
        by.setdefault((r["scenario"], r["rho"]), []).append(r)
    return {k: (float(np.mean([r["rms"] for r in rs])), sum(bool(r["reached_DE"]) for r in rs), len(rs))
            for k, rs in by.items()}


def _study_row(label: str, pattern: str, scenario: str = "nominal", solver: str = SOLVER,
               operator: str = "thesis", variant: dict | None = None) -> list[Row]:
    """One row of a cached study of ``results/variants/`` (files ``pattern``) beside the thesis'
    row: the RMS per ρ (mean over seeds), ``*`` = D–E not reached in some run; ok = every run
    reaches D–E and lies within ±25 % of the thesis' value, and where the thesis has "fail" some
    run misses D–E."""
    runs = [r for r in load_runs(VARIANTS, solver, operator=operator, variant=variant, pattern=pattern)
            if r["scenario"] == scenario]
    vals = _row_values(runs)
    rhos = [rho for rho in RHOS if (scenario, rho) in vals]
    if not rhos:
        return []
    ths = [THESIS_TABLE_5_2[scenario][rho] for rho in rhos]
    th = " / ".join("fail" if t is None else f"{t:.4f}" for t in ths)
    comp = " / ".join(f"{vals[(scenario, rho)][0]:.4f}"
                      f"{'' if vals[(scenario, rho)][1] == vals[(scenario, rho)][2] else '*'}" for rho in rhos)
    ok = all((vals[(scenario, rho)][1] < vals[(scenario, rho)][2]) if t is None else
             (vals[(scenario, rho)][1] == vals[(scenario, rho)][2] and abs(vals[(scenario, rho)][0] / t - 1) <= 0.25)
             for rho, t in zip(rhos, ths, strict=True))
    seeds = sorted({r["seed"] for r in runs if r["seed"] is not None})
    which = f", mean of seeds {','.join(map(str, seeds))}" if seeds else ""
    return [Row(f"5.2 {scenario} {label}, ρ = {'/'.join(map(str, rhos))} (cached study, {solver}{which}; "
                "* = D–E missed; ±25 %, 'fail' = some seed misses D–E)", th, comp, ok, claim=True)]


def _de_rate_row(by: dict, rho: float = 0.975, *, label: str = "table set-up",
                 patterns=("perturbed_*seeds*_sqp.json",), variant: dict | None = None) -> list[Row]:
    """How often the perturbed ``ρ`` loop reaches D–E over every cached noise seed: the runs
    ``by`` (the table's seeds 0-4, or a study's) and the extra seeds of ``results/variants/``
    files ``patterns`` with ``variant``.  The thesis' runs all reach it."""
    runs = {r["seed"]: r for r in by.get(("perturbed", rho), [])}
    for pattern in patterns:
        for r in load_runs(VARIANTS, SOLVER, pattern=pattern, variant=variant):
            if r["scenario"] == "perturbed" and r["rho"] == rho:
                runs.setdefault(r["seed"], r)
    if not runs:
        return []
    missed = sorted(s for s, r in runs.items() if not r["reached_DE"])
    n = len(runs)
    return [Row(f"5.2 perturbed ρ={rho}: D–E reached over every cached seed ({min(runs)}-{max(runs)}, "
                f"{label}, {SOLVER})", "every seed",
                f"{n - len(missed)}/{n}" + (f" (missed: seed {','.join(map(str, missed))})" if missed else ""),
                not missed, claim=True)]


def _slsqp_rows() -> list[Row]:
    """Table 5.2 with scipy's SLSQP (the runs of sessions 1-2, ``results/slsqp/``) beside the
    thesis: nominal per ρ, perturbed mean over seeds 0-4 (``*`` = a seed misses D–E)."""
    vals = _row_values(load_runs(SLSQP_RESULTS, "slsqp"))
    rows = []
    for sc in ("nominal", "perturbed"):
        rhos = [rho for rho in RHOS if (sc, rho) in vals]
        if not rhos:
            continue
        th = " / ".join("fail" if THESIS_TABLE_5_2[sc][r] is None else f"{THESIS_TABLE_5_2[sc][r]:.4f}"
                        for r in rhos)
        comp = " / ".join(f"{vals[(sc, r)][0]:.4f}{'' if vals[(sc, r)][1] == vals[(sc, r)][2] else '*'}"
                          for r in rhos)
        if sc == "nominal":
            v = [vals[(sc, r)][0] for r in rhos]
            ok = (all(vals[(sc, r)][1] == 1 and abs(vals[(sc, r)][0] / THESIS_TABLE_5_2[sc][r] - 1) <= 0.25
                      for r in rhos) and all(a > b for a, b in zip(v, v[1:], strict=False)))
            claim = "D–E, ±25 %, strictly decreasing"
        else:
            ok = all((vals[(sc, r)][1] == vals[(sc, r)][2]) == (THESIS_TABLE_5_2[sc][r] is not None)
                     for r in rhos)
            claim = "D–E in every seed exactly where the thesis has a value"
        which = "; mean of seeds 0-4" if sc == "perturbed" else ""
        rows.append(Row(f"5.2 {sc} with SLSQP (cached, sessions 1-2{which}; "
                        f"* = D–E missed; claim: {claim})", th, comp, ok, claim=True))
    return rows


def thesis_rows(figdir) -> list[Row]:
    """Rows of table 5.2 from the cached runs, one live check, and figures 5.3-5.10 into ``figdir``."""
    runs = load_runs(RESULTS, SOLVER)
    rows: list[Row] = []
    by = {}
    for r in runs:
        by.setdefault((r["scenario"], r["rho"]), []).append(r)
    if not runs:
        return [Row("ch. 5: cached runs of applications/auv/results/", "present", "missing", False)]
    nominal = {}
    for rho in RHOS:
        rs = by.get(("nominal", rho))
        if not rs:
            continue
        r = rs[0]
        th = THESIS_TABLE_5_2["nominal"][rho]
        nominal[rho] = r["rms"]
        rows.append(Row(f"5.2 RMS e nominal ρ={rho} (cached, {SOLVER}, ±25 %)", f"{th:.4f}",
                        f"{r['rms']:.4f}{'' if r['reached_DE'] else ' D–E not reached'}",
                        bool(r["reached_DE"] and abs(r["rms"] / th - 1) <= 0.25)))
    if len(nominal) == len(RHOS):
        v = [nominal[r] for r in RHOS]
        rows.append(Row(f"5.2 nominal RMS strictly decreasing in ρ (cached, {SOLVER})", "yes",
                        " > ".join(f"{x:.4f}" for x in v),
                        all(a > b for a, b in zip(v, v[1:], strict=False)), claim=True))
    for rho in RHOS:
        rs = sorted(by.get(("perturbed", rho), []), key=lambda r: r["seed"])
        if not rs:
            continue
        th = THESIS_TABLE_5_2["perturbed"][rho]
        each = np.array([r["rms"] for r in rs])
        mean = float(np.mean(each))
        reached = sum(r["reached_DE"] for r in rs)
        seeds = [r["seed"] for r in rs]
        missed = [r["seed"] for r in rs if not r["reached_DE"]]
        spread = f"[{each.min():.4f}, {each.max():.4f}]"
        which = "seeds 0-4" if seeds == list(SEEDS) else f"seeds {','.join(map(str, seeds))} (not 0-4)"
        tail = f"D–E {reached}/{len(rs)}{' (missed: seed ' + ','.join(map(str, missed)) + ')' if missed else ''}"
        if th is not None:
            ok = reached == len(rs) and rho in nominal and mean >= nominal[rho] - 0.01
            rows.append(Row(f"5.2 RMS e perturbed ρ={rho} (cached, {SOLVER}, mean over {which}, b = 10; "
                            "claim: D–E every seed, ≥ nominal - 0.01)",
                            f"{th:.4f}", f"{mean:.4f} {spread}, {tail}; ratio {mean / th:.2f}", ok,
                            claim=True))
        else:
            rows.append(Row(f"5.2 perturbed ρ={rho}: 'fail' (D–E not reached; cached, {SOLVER}, {which})",
                            "fail", f"{'reproduced' if reached < len(rs) else 'not reproduced'}: {tail}, "
                            f"RMS {mean:.4f} {spread}", reached < len(rs), claim=True))
    rows += _slsqp_rows()
    for sc in ("nominal", "perturbed"):
        rows += _study_row("with the consistent operator (z-ρ)² (not the thesis' (5.14))", "consistent_*.json",
                           scenario=sc, operator="consistent")
    rows += _study_row("with the roll loop on cos θ·φ ('tilt', not (5.11))", "roll_tilt_nominal*.json",
                       variant={"roll": "tilt"})
    rows += _study_row("with b = 25 (scenario B of G5.4)", "perturbed_bound25_*.json",
                       scenario="perturbed", variant={"bound": 25.0})
    rows += _study_row("with b = 37.5 (G5.4 read as realistic 15, x2.5)", "nominal_bound37.5_*.json",
                       variant={"bound": 37.5})
    rows += _study_row("with b = 15 (G5.4 read as realistic 15)", "perturbed_bound15_*.json",
                       scenario="perturbed", variant={"bound": 15.0})
    rows += _study_row("with the roll loop on cos θ·φ ('tilt', not (5.11))", "roll_tilt_perturbed*.json",
                       scenario="perturbed", variant={"roll": "tilt"})
    rows += _study_row("with the D_A error read as 0.5 D_A (G5.6 variant)", "perturbed_da0.5_*.json",
                       scenario="perturbed", variant={"da_scale": 0.5})
    rows += _de_rate_row(by)
    rows += _de_rate_row({}, label="b = 15", patterns=("*bound15_*.json",), variant={"bound": 15.0})
    rows += _de_rate_row({}, label="roll loop on cos θ·φ", patterns=("roll_tilt_perturbed*.json",),
                         variant={"roll": "tilt"})
    every = [r for f in sorted(RESULTS.rglob("*.json")) for r in json.loads(f.read_text())["runs"]]
    umax_ok = all(np.max(np.abs(r["u"])) <= r["bound"] + 1e-9 for r in every)
    qdev = max(r["quaternion_norm_max_dev"] for r in every)
    rows.append(Row(f"ch. 5 every cached run ({len(every)}: table, SLSQP, studies): |u| <= bound + 1e-9, "
                    "plant |q| in 1 ± 1e-9", "yes",
                    f"{'yes' if umax_ok else 'no'}, max ||q| - 1| = {qdev:.1e}", umax_ok and qdev <= 1e-9))
    # live: the first 3 s of the nominal ρ = 0.9 loop against the cache
    cached = by.get(("nominal", 0.9))
    live = run(0.9, "nominal", steps=LIVE_STEPS)
    if cached:
        ref = np.array(cached[0]["cross_track"][:LIVE_STEPS])
        gap = float(np.max(np.abs(live.cross_track - ref)))
        rows.append(Row(f"ch. 5 live rerun of nominal ρ=0.9, first {LIVE_STEPS} samples vs cache",
                        "max gap < 1e-6 m", f"{gap:.1e} m (median step {1e3 * np.median(live.step_times):.0f} ms)",
                        gap < 1e-6))
    from figures import fig_5_3_5_10

    fig_5_3_5_10.make(figdir, live=False)
    return rows
