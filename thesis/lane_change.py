"""Thesis-vs-computed rows of chapter 7 (ISO 3888-2 double lane change, UKF-SLAM), figures 7.5-7.8.

A whole course takes 30-80 s on this shared 2-core machine (82 samples, 0.2-0.5 s per RHSC
step), so :func:`thesis_rows` reads the runs that ``python -m applications lane_change --json``
wrote into ``applications/lane_change/results/`` (``iso3888_2.json``: SLAM in the loop, the
default course; ``variants.json``: the checks of the mirrored course, the 30 m LIDAR range, the
literal rate bound 0.00433 rad/sample and the exact-map loops; see
``applications/lane_change/NOTES.md``) and, to show that the cache is not stale, re-runs the
first ``LIVE_X`` metres live (SLAM in the loop, about 11 samples) and compares steering and
states with the cached ones.  Every row says whether it is cached.  Figures 7.5-7.8 are drawn
from the same cache.

The thesis gives figures only (no table): claims of section 7.5.2 that rest on the substitutes
of ``/work/shared/applications.md`` 3.7 are ``claim=True`` rows; the SLAM and constraint checks
of issue 13 are checks.
"""

from __future__ import annotations

import json
import pathlib

import numpy as np

from .report import Row

__all__ = ["thesis_rows", "RESULTS", "LIVE_X"]

RESULTS = (
    pathlib.Path(__file__).resolve().parent.parent / "applications" / "lane_change" / "results"
)
LIVE_X = 0.5  # the live rerun stops at the first gate: X from -10 m to 0.5 m, 11 samples


def _load(name):
    f = RESULTS / name
    return json.loads(f.read_text()) if f.exists() else None


def thesis_rows(figdir) -> list[Row]:
    run = _load("iso3888_2.json")
    if run is None:
        return [
            Row(
                "ch. 7: cached run applications/lane_change/results/iso3888_2.json",
                "present",
                "missing",
                False,
            )
        ]
    c = run["checks"]
    rows = [
        Row(
            "7.5 SLAM first scan: landmarks / gates / waypoints (cached)",
            "30 / 15 / 15",
            f"{c['landmarks_first_scan']} / {c['gates_first_scan']} / {c['waypoints_first_scan']}",
            (c["landmarks_first_scan"], c["gates_first_scan"], c["waypoints_first_scan"])
            == (30, 15, 15),
        ),
        Row(
            "7.5 SLAM end: landmarks, max |estimate - cone| (cached)",
            "30, <= 0.05 m",
            f"{c['landmarks_final']}, {c['landmark_error_max']:.4f} m",
            c["landmarks_final"] == 30 and c["landmark_error_max"] <= 0.05,
        ),
        Row(
            "7.5 vehicle estimate error, every sample (cached)",
            "<= 0.05 m",
            f"{c['vehicle_error_max']:.4f} m",
            c["vehicle_error_max"] <= 0.05,
        ),
        Row(
            "7.6 |δ| <= 0.4333, |Δδ| <= 0.0433 + 1e-9 rad/sample (cached)",
            "yes",
            f"max {c['max_abs_delta']:.4f}, {c['max_rate']:.6f}",
            c["max_abs_delta"] <= 0.4333 and c["max_rate"] <= 0.0433 + 1e-9,
        ),
        Row(
            "7.4.1 a = 0 once X > 2 m; run reaches X = 65 m (cached)",
            "yes",
            f"{'yes' if c['accel_zero_after_release'] else 'no'}; X = {c['X_final']:.2f} m",
            c["accel_zero_after_release"] and c["X_final"] >= 65.0,
        ),
        Row(
            "7.7 no cone centre inside the car, 10 ms steps (cached)",
            "no collision",
            f"{c['cone_hits']} hits, min clearance {c['min_clearance']:.3f} m",
            c["cone_hits"] == 0,
            claim=True,
        ),
        Row(
            "7.8 RMS e_Y on 0 <= X <= 61 m (cached; issue bar 0.15)",
            "close to zero",
            f"{c['rms_eY']:.4f} m (max {c['max_abs_eY']:.3f})",
            c["rms_eY"] <= 0.15,
            claim=True,
        ),
        Row(
            "7.6 SQP iterations per step (cached; rhsc_nonlinear SQP/DAQP, not NPSOL)",
            "fewer than ten",
            f"median {c['median_iterations']:.1f}, mean {c['mean_iterations']:.1f}, max "
            f"{c['max_iterations']}",
            c["median_iterations"] < 10,
            claim=True,
        ),
        Row(
            "7.6 steering-rate bound active (cached; issue bar 10 %)",
            "frequently",
            f"{100 * c['rate_active_fraction']:.0f} % of {c['steps']} steps",
            c["rate_active_fraction"] >= 0.10,
            claim=True,
        ),
    ]
    var = _load("variants.json") or {}
    for key, label in (
        ("mirrored", "mirrored course (offset lane at -Y)"),
        ("range30", "30 m LIDAR range"),
    ):
        v = var.get(key)
        if v is None:
            rows.append(
                Row(f"7.9-7.11 {label} (cached)", "no collision", "not cached", False, claim=True)
            )
            continue
        rows.append(
            Row(
                f"7.9-7.11 {label}, SLAM (cached)",
                "no collision",
                f"{v['cone_hits']} hits, X = {v['X_final']:.1f} m, RMS e_Y {v['rms_eY']:.3f} m",
                v["cone_hits"] == 0 and v["X_final"] >= 65.0,
                claim=True,
            )
        )
    v = var.get("noise_seed0")
    if v is not None:
        rows.append(
            Row(
                "7.9-7.11 with measurement noise φ ~ N(0, Φ), ω ~ N(0, Ω) (G7.5, seed 0; cached)",
                "no collision",
                f"{v['cone_hits']} hits, RMS e_Y {v['rms_eY']:.3f} m, map error "
                f"{v['landmark_error_max']:.3f} m",
                v["cone_hits"] == 0 and v["X_final"] >= 65.0,
                claim=True,
            )
        )
    rows.append(
        Row(
            "7.5.2 median sample: RHSC step + SLAM + path + 10 ms plant (cached; SQP/DAQP)",
            "real time (NPSOL, Ts = 0.1 s)",
            f"step {c['median_step_ms']:.0f} ms, solve {c['median_solve_ms']:.0f} ms",
            c["median_step_ms"] < 100.0,
            claim=True,
        )
    )
    v = var.get("slsqp")
    if v is not None:
        rows.append(
            Row(
                "7.5.2 same course with scipy's SLSQP instead of the SQP/DAQP default (cached)",
                "same course",
                f"{v['cone_hits']} hits, RMS e_Y {v['rms_eY']:.4f} m, iterations median "
                f"{v['median_iterations']:.0f}, median step {v['median_step_ms']:.0f} ms",
                v["cone_hits"] == 0 and abs(v["rms_eY"] - c["rms_eY"]) < 1e-3,
                claim=True,
            )
        )
    v = var.get("rate00433")
    if v is not None:
        rows.append(
            Row(
                "G7.1 literal rate bound 0.00433 rad/sample fails (cached)",
                "fails (substitute 0.0433)",
                f"{v['cone_hits']} hits, RMS e_Y {v['rms_eY']:.2f} m",
                v["cone_hits"] > 0,
            )
        )
    # live: the first samples against the cache
    from applications.lane_change.experiment import run as run_live

    live = run_live(X_end=LIVE_X)
    k = live.steps
    ref_d = np.asarray(run["delta"][:k])
    ref_x = np.asarray(run["x_true"][: k + 1])
    gap = max(float(np.max(np.abs(live.delta - ref_d))), float(np.max(np.abs(live.x - ref_x))))
    rows.append(
        Row(
            f"ch. 7 live rerun with SLAM, X = -10 .. {LIVE_X} m ({k} samples) vs cache",
            "max gap < 1e-6",
            f"{gap:.1e} (median step {1e3 * np.nanmedian(live.step_times):.0f} ms)",
            k >= 10 and gap < 1e-6,
        )
    )
    from figures import fig_7_5_7_8

    fig_7_5_7_8.make(figdir, data=run)
    return rows
