"""Thesis figure 6.2: reference signals and engine outputs of the cold-start closed loops.

"Reference signals (black, dotted) and engine outputs from closed-loop simulations using MPC
(blue, solid) and RHSC (red, dashed) over simulation time": engine speed, air-fuel ratio and
exhaust temperature over the 30 s (1876 steps of 16 ms) of chapter 6, both controllers with the
stored tuning (``applications/engine/tuning.json``).  :func:`run` simulates both closed loops
(cached, shared with figures 6.3 and 6.4), :func:`make` draws ``fig_6_2.png``:

    .venv/bin/python -m figures.fig_6_2 [OUTDIR]     # default OUTDIR: figures/

The scenario's references, initial state and torque map are substitutes for gaps of the thesis
(``applications/engine/NOTES.md``).
"""

from __future__ import annotations

import functools
from pathlib import Path

from applications.engine import scenario, tuning
from figures import _style

STEPS = scenario.STEPS
#: the first seconds, where the transients are, are drawn again magnified (inset-free: a
#: second column) -- the 30 s panels alone hide them
ZOOM = 3.0


@functools.lru_cache(maxsize=2)
def run(steps: int = STEPS) -> dict:
    """``{"MPC": Run, "RHSC": Run}`` with the stored tuning: each closed loop alone,
    :data:`REPEATS` times in alternating order, each step's solve time the median over them
    (``run_both``)."""
    rec = tuning.load()
    return scenario.run_both({k: rec[k]["params"] for k in ("RHSC", "MPC")}, steps, repeats=REPEATS)


#: closed loops per controller in :func:`run` (0.3 s each for the main job's 250 steps): the
#: median over five is robust to a slow phase of the shared VM that hits two of them
REPEATS = 5


def _pair(axes, t, mpc, rhsc, ref, ylabel):
    for ax, tmax in zip(axes, (t[-1], ZOOM)):
        m = t <= tmax
        ax.plot(t[m], ref[m], ":", color="k", lw=1.2, label="reference")
        ax.plot(t[m], mpc[m], "-", color=_style.BLUE, lw=1.2, label="MPC")
        ax.plot(t[m], rhsc[m], "--", color=_style.RED, lw=1.4, label="RHSC")
        ax.set_xlim(0, tmax)
    axes[0].set_ylabel(ylabel)


def make(outdir=_style.HERE, runs=None) -> Path:
    """Write ``fig_6_2.png`` into ``outdir`` (running the closed loops unless ``runs`` given)."""
    runs = run() if runs is None else runs
    mpc, rhsc = runs["MPC"], runs["RHSC"]
    t = mpc.t
    fig, ax = _style.plt.subplots(3, 2, figsize=(10, 7.5), sharex="col",
                                  gridspec_kw={"width_ratios": [2, 1]})
    _pair(ax[0], t, mpc.y[:, 0], rhsc.y[:, 0], scenario.omega_des(t), r"$\omega_e$ [rad/s]")
    _pair(ax[1], t, mpc.afr, rhsc.afr, scenario.afr_des(t), "AFR [-]")
    _pair(ax[2], t, mpc.y[:, 2], rhsc.y[:, 2], t * 0 + scenario.T_DES, r"$T_{exh}$ [°C]")
    ax[2, 0].set_xlabel("time [s]")
    ax[2, 1].set_xlabel(f"time [s] (first {ZOOM:g} s)")
    ax[0, 0].legend(loc="upper right", fontsize=8)
    ax[0, 0].set_title("Figure 6.2: reference signals and engine outputs")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_6_2.png")


if __name__ == "__main__":
    _style.main(make)
