"""Figures 5.3-5.10: the AUV on the waypoint path, nominal (5.3-5.6) and perturbed (5.7-5.10).

Curves as in the thesis' captions: ρ = 0.975 blue dashed, 0.9 magenta solid, 0.6 red
dash-dotted; the path black dotted.  5.3/5.7 3-D position, 5.4/5.8 cross-track error,
5.5/5.9 pitch and yaw moments (the RHSC inputs τ_θ̇, τ_ψ̇, body accelerations), 5.6/5.10 roll.
The perturbed figures show noise seed 0.  ``fig_5_7_fail.png`` (not a thesis figure) shows the
perturbed runs of every cached seed that did not reach segment D–E (the "fail" mechanism of
NOTES.md), of table 5.2 and of the scenario-B study (b = 25): 3-D position and the progress along
the path over time.

The runs are read from the cache of table 5.2 (:func:`applications.auv.cache.load_runs`:
``applications/auv/results/nominal.json`` and ``perturbed*.json``, default solver SQP/DAQP,
written by ``python -m applications auv --json``) when present, else simulated (15 s to a minute
per run).  ``.venv/bin/python -m figures.fig_5_3_5_10 [OUTDIR]``.
"""

from __future__ import annotations

import numpy as np

from applications.auv.cache import RESULTS, VARIANTS, load_runs
from applications.auv.experiment import run as run_loop
from applications.auv.path import TABLE_5_1

from figures import _style
from figures._style import BLUE, MAGENTA, RED, plt

__all__ = ["make", "runs", "failed_runs", "RESULTS", "SHOWN"]

SHOWN = {0.975: (BLUE, "--"), 0.9: (MAGENTA, "-"), 0.6: (RED, "-.")}


def runs(scenario: str, live: bool = True) -> dict:
    """``{rho: run dict}`` for the three curves (cached JSON, else simulated if ``live``)."""
    out = {}
    for r in load_runs(RESULTS):
        if r["scenario"] == scenario and r["rho"] in SHOWN and r.get("seed") in (None, 0):
            out[r["rho"]] = r
    for rho in SHOWN:
        if (rho not in out or "roll" not in out[rho]) and live:
            out[rho] = run_loop(rho, scenario, 0).to_json()
    return {rho: out[rho] for rho in SHOWN if rho in out}  # the captions' order


def failed_runs() -> list:
    """The cached perturbed runs (every seed) that did not reach segment D–E: those of table 5.2
    (scenario A) and of the scenario-B study (``results/variants/``, b = 25, labelled ``"B"``)."""
    out = [dict(r, label="A") for r in load_runs(RESULTS) if r["scenario"] == "perturbed" and not r["reached_DE"]]
    out += [dict(r, label="B") for r in load_runs(VARIANTS, variant={"bound": 25.0}, pattern="perturbed_bound25_*.json")
            if r["scenario"] == "perturbed" and not r["reached_DE"]]
    return sorted(out, key=lambda r: (r["label"], -r["rho"], r["seed"]))


def _progress(P, segments) -> np.ndarray:
    """Path coordinate of each position: length of the segments before the closest one plus the
    projection onto it (negative before A, decreasing when the vehicle goes backwards)."""
    W = TABLE_5_1
    lengths = np.linalg.norm(np.diff(W, axis=0), axis=1)
    start = np.concatenate([[0.0], np.cumsum(lengths)])
    out = []
    for p, j in zip(P, segments, strict=True):
        t = (W[j + 1] - W[j]) / lengths[j]
        out.append(start[j] + float((p - W[j]) @ t))
    return np.array(out)


def _fail_figure(outdir):
    fails = failed_runs()
    if not fails:
        return None
    fig = plt.figure(figsize=(11, 4.6))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    ax.plot(*TABLE_5_1.T, "k:", lw=1.5, label="path A–E")
    for name, w in zip("ABCDE", TABLE_5_1, strict=True):
        ax.text(*w, f" {name}")
    colours = [RED, BLUE, MAGENTA, "#2a9d3a", "#e08a1e", "#6b4fbf"]
    for i, r in enumerate(fails):
        c = colours[i % len(colours)]
        P = np.array(r["position"])
        bound = "b = 10, table 5.2" if r["label"] == "A" else "b = 25, scenario B"
        lab = f"ρ = {r['rho']}, seed {r['seed']}, {bound} (RMS {r['rms']:.3f} m)"
        ax.plot(*P.T, color=c, lw=1.1, label=lab)
        ax.scatter(*P[-1], color=c, marker="x")
        ax2.plot(r["t"], _progress(P, np.array(r["segment"])), color=c, label=lab)
    lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(TABLE_5_1, axis=0), axis=1))])
    for name, L in zip("ABCDE", lengths, strict=True):
        ax2.axhline(L, color="k", lw=0.6, ls=":")
        ax2.text(0.2, L, f" {name}", va="bottom", fontsize=8)
    ax.set_xlabel("X (m)"), ax.set_ylabel("Y (m)"), ax.set_zlabel("Z (m)")
    ax.set_title("perturbed runs that miss D–E: position (x = t = 29.9 s)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax2.set_xlabel("t (s)"), ax2.set_ylabel("progress along the path (m), closest segment")
    ax2.set_title("both turn round and follow the path line backwards (5.8 is blind to it)", fontsize=9)
    ax2.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_5_7_fail.png")


def _label(rho, r):
    return f"ρ = {rho} (RMS {r['rms']:.3f} m{'' if r['reached_DE'] else ', D–E not reached'})"


def make(outdir=_style.HERE, live: bool = True):
    written = []
    for scenario, (f3, f4, f5, f6) in {"nominal": (3, 4, 5, 6), "perturbed": (7, 8, 9, 10)}.items():
        data = runs(scenario, live)
        title = "nominal" if scenario == "nominal" else "perturbed (C_A = 0, 1.5 D_A, σ = 0.1 m, seed 0)"
        # 3-D position
        fig = plt.figure(figsize=(7, 5.5))
        ax = fig.add_subplot(projection="3d")
        ax.plot(*TABLE_5_1.T, "k:", lw=1.5, label="path A–E")
        for name, w in zip("ABCDE", TABLE_5_1, strict=True):
            ax.text(*w, f" {name}")
        for rho, r in data.items():
            c, ls = SHOWN[rho]
            P = np.array(r["position"])
            ax.plot(*P.T, color=c, ls=ls, label=_label(rho, r))
        ax.set_xlabel("X (m)"), ax.set_ylabel("Y (m)"), ax.set_zlabel("Z (m)")
        ax.set_title(f"Figure 5.{f3}: 3-D position, {title}", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        written.append(_style.save(fig, outdir, f"fig_5_{f3}.png"))
        # cross-track error, moments, roll
        for num, what in ((f4, "cross"), (f5, "moments"), (f6, "roll")):
            nrow = 2 if what == "moments" else 1
            fig, axs = plt.subplots(nrow, 1, figsize=(7, 2.6 * nrow + 0.6), sharex=True, squeeze=False)
            for rho, r in data.items():
                c, ls = SHOWN[rho]
                t = np.array(r["t"])
                if what == "cross":
                    axs[0, 0].plot(t, r["cross_track"], color=c, ls=ls, label=_label(rho, r))
                    axs[0, 0].set_ylabel("cross-track error e_j (m)")
                elif what == "moments":
                    u = np.array(r["u"])
                    for i, nm in enumerate(("pitch τ_θ̇ (rad/s²)", "yaw τ_ψ̇ (rad/s²)")):
                        axs[i, 0].step(t, u[:, i], where="post", color=c, ls=ls, lw=0.9, label=f"ρ = {rho}")
                        axs[i, 0].set_ylabel(nm)
                elif "roll" in r:  # older caches hold no roll
                    axs[0, 0].plot(t, np.degrees(r["roll"]), color=c, ls=ls, label=f"ρ = {rho}")
                    axs[0, 0].set_ylabel("roll φ (deg)")
            if what == "moments":
                b = data[next(iter(data))]["bound"]
                for a in axs[:, 0]:
                    a.axhline(b, color="k", lw=0.6), a.axhline(-b, color="k", lw=0.6)
            axs[-1, 0].set_xlabel("t (s)")
            axs[0, 0].legend(fontsize=7)
            names = {"cross": "cross-track error", "moments": "pitch and yaw moments", "roll": "roll angle"}
            axs[0, 0].set_title(f"Figure 5.{num}: {names[what]}, {title}", fontsize=9)
            fig.tight_layout()
            written.append(_style.save(fig, outdir, f"fig_5_{num}.png"))
    fail = _fail_figure(outdir)
    if fail is not None:
        written.append(fail)
    return written


if __name__ == "__main__":
    _style.main(make)
