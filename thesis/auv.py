"""Thesis-vs-computed rows of chapter 5 (HippoCampus AUV, table 5.2) and figures 5.3-5.10.

The ten closed loops of section 5.4 take minutes (about 1 min each on this 2-core machine at
300 samples), too long for the main job's 5-minute budget, so :func:`thesis_rows` reads the
runs that ``python -m applications auv --json`` wrote into ``applications/auv/results/``
(``nominal.json``, ``perturbed_seed0.json``; see ``applications/auv/NOTES.md``) and, to show
that the cache is not stale, re-runs the first 3 s of the nominal ρ = 0.9 loop live and
compares its cross-track errors with the cached ones.  Every row says that it is cached.
Figures 5.3-5.10 are drawn from the same cache (no simulation).
"""

from __future__ import annotations

import json
import pathlib

import numpy as np

from applications.auv.experiment import RHOS, THESIS_TABLE_5_2, run

from .report import Row

__all__ = ["thesis_rows", "RESULTS", "LIVE_STEPS"]

RESULTS = pathlib.Path(__file__).resolve().parent.parent / "applications" / "auv" / "results"
LIVE_STEPS = 30


def _load():
    runs = []
    for name in ("nominal.json", "perturbed_seed0.json"):
        f = RESULTS / name
        if f.exists():
            runs += json.loads(f.read_text())["runs"]
    return runs


def thesis_rows(figdir) -> list[Row]:
    """Rows of table 5.2 from the cached runs, one live check, and figures 5.3-5.10 into ``figdir``."""
    runs = _load()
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
        rows.append(Row(f"5.2 RMS e nominal ρ={rho} (cached, ±25 %)", f"{th:.4f}",
                        f"{r['rms']:.4f}{'' if r['reached_DE'] else ' D–E not reached'}",
                        bool(r["reached_DE"] and abs(r["rms"] / th - 1) <= 0.25)))
    if len(nominal) == len(RHOS):
        v = [nominal[r] for r in RHOS]
        rows.append(Row("5.2 nominal RMS strictly decreasing in ρ (cached)", "yes",
                        " > ".join(f"{x:.4f}" for x in v),
                        all(a > b for a, b in zip(v, v[1:], strict=False)), claim=True))
    for rho in RHOS:
        rs = by.get(("perturbed", rho))
        if not rs:
            continue
        th = THESIS_TABLE_5_2["perturbed"][rho]
        mean = float(np.mean([r["rms"] for r in rs]))
        reached = sum(r["reached_DE"] for r in rs)
        seeds = ",".join(str(r["seed"]) for r in rs)
        if th is not None:
            ok = reached == len(rs) and rho in nominal and mean >= nominal[rho] - 0.01
            rows.append(Row(f"5.2 RMS e perturbed ρ={rho} (cached, seed {seeds}, b = 10; check: D–E, "
                            "≥ nominal - 0.01)",
                            f"{th:.4f}", f"{mean:.4f} (D–E {reached}/{len(rs)}; ratio {mean / th:.2f})", ok))
        else:
            rows.append(Row(f"5.2 perturbed ρ={rho}: 'fail' (D–E not reached; cached, seeds {seeds})",
                            "fail", f"{'reproduced' if reached < len(rs) else 'not reproduced'}: D–E "
                            f"{reached}/{len(rs)}, RMS {mean:.4f}", reached < len(rs), claim=True))
    every = [r for r in runs]
    umax_ok = all(np.max(np.abs(r["u"])) <= r["bound"] + 1e-9 for r in every)
    qdev = max(r["quaternion_norm_max_dev"] for r in every)
    rows.append(Row("ch. 5 every run: |u| <= bound + 1e-9, plant |q| in 1 ± 1e-9 (cached)", "yes",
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
