"""Thesis-vs-computed rows of chapter 5 (HippoCampus AUV, table 5.2) and figures 5.3-5.10.

The closed loops of section 5.4 take minutes (0.5-2 min each on this 2-core machine at 300
samples; 5 nominal + 25 perturbed runs), too long for the main job's 5-minute budget, so
:func:`thesis_rows` reads the runs that ``python -m applications auv --json`` wrote into
``applications/auv/results/`` (``nominal.json`` and every ``perturbed*.json``: the perturbed
row is the mean over the noise seeds 0-4, G5.11; see ``applications/auv/NOTES.md``) and, to show
that the cache is not stale, re-runs the first 3 s of the nominal ρ = 0.9 loop live and
compares its cross-track errors with the cached ones.  Every row says that it is cached.
The studies of ``results/variants/`` (the consistent operator, the roll loop, the "fail"
mechanism) are reported in NOTES.md, and the consistent operator's nominal row here.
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


SEEDS = (0, 1, 2, 3, 4)  # G5.11


def _is_thesis_setup(d: dict, r: dict) -> bool:
    return d.get("operator", "thesis") == "thesis" and not d.get("variant") and not r.get("variant")


def _load():
    """The runs of the thesis' setup: ``nominal.json`` and every ``perturbed*.json``; one run per
    (scenario, ρ, seed) (a duplicate must agree to 1e-12 m, else ``ValueError``)."""
    runs: dict = {}
    files = [RESULTS / "nominal.json"] + sorted(RESULTS.glob("perturbed*.json"))
    for f in files:
        if not f.exists():
            continue
        d = json.loads(f.read_text())
        for r in d["runs"]:
            if not _is_thesis_setup(d, r):
                continue
            key = (r["scenario"], r["rho"], r["seed"])
            if key in runs and abs(runs[key]["rms"] - r["rms"]) > 1e-12:
                raise ValueError(f"{f.name}: run {key} disagrees with an earlier file "
                                 f"({r['rms']} vs {runs[key]['rms']})")
            runs[key] = r
    return list(runs.values())


def _consistent_rows() -> list[Row]:
    """The consistent operator ``(z - ρ)²`` (nominal), beside the thesis' row (a study)."""
    by = {}
    for f in sorted((RESULTS / "variants").glob("consistent_nominal*.json")):
        d = json.loads(f.read_text())
        if d.get("operator") == "consistent":
            by.update({r["rho"]: r for r in d["runs"] if r["scenario"] == "nominal" and not r.get("variant")})
    if not by:
        return []
    rhos = [rho for rho in RHOS if rho in by]
    th = " / ".join(f"{THESIS_TABLE_5_2['nominal'][rho]:.4f}" for rho in rhos)
    comp = " / ".join(f"{by[rho]['rms']:.4f}{'' if by[rho]['reached_DE'] else '*'}" for rho in rhos)
    ok = all(by[rho]["reached_DE"] and abs(by[rho]["rms"] / THESIS_TABLE_5_2["nominal"][rho] - 1) <= 0.25
             for rho in rhos)
    return [Row(f"5.2 nominal with the consistent operator (z-ρ)², ρ = {'/'.join(map(str, rhos))} "
                "(cached study, not the thesis' controller; * = D–E not reached; ±25 %)", th, comp, ok,
                claim=True)]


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
            rows.append(Row(f"5.2 RMS e perturbed ρ={rho} (cached, mean over {which}, b = 10; "
                            "claim: D–E every seed, ≥ nominal - 0.01)",
                            f"{th:.4f}", f"{mean:.4f} {spread}, {tail}; ratio {mean / th:.2f}", ok,
                            claim=True))
        else:
            rows.append(Row(f"5.2 perturbed ρ={rho}: 'fail' (D–E not reached; cached, {which})",
                            "fail", f"{'reproduced' if reached < len(rs) else 'not reproduced'}: {tail}, "
                            f"RMS {mean:.4f} {spread}", reached < len(rs), claim=True))
    rows += _consistent_rows()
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
