"""Thesis figure 6.3: control inputs of the cold-start closed loops and their bounds.

"Control inputs ... and bounds": throttle air flow, commanded fuel flow and spark timing of MPC
(blue, solid) and RHSC (red, dashed), the bounds (6.17) black dash-dotted; the closed loops of
:func:`figures.fig_6_2.run`.  ``.venv/bin/python -m figures.fig_6_3 [OUTDIR]``.
"""

from __future__ import annotations

from pathlib import Path

from applications.engine import model
from figures import _style, fig_6_2

NAMES = (r"$\dot m_{ai}$ [g/s]", r"$\dot m_{fc}$ [g/s]", r"$\Delta$ [deg]")
SCALE = (1e3, 1e3, 1.0)  # kg/s -> g/s for the plot


def make(outdir=_style.HERE, runs=None) -> Path:
    """Write ``fig_6_3.png`` into ``outdir``."""
    runs = fig_6_2.run() if runs is None else runs
    mpc, rhsc = runs["MPC"], runs["RHSC"]
    t = mpc.t
    fig, ax = _style.plt.subplots(3, 2, figsize=(10, 7.5), sharex="col",
                                  gridspec_kw={"width_ratios": [2, 1]})
    for i in range(3):
        for a, tmax in zip(ax[i], (t[-1], fig_6_2.ZOOM)):
            m = t <= tmax
            a.plot(t[m], SCALE[i] * mpc.u[m, i], "-", color=_style.BLUE, lw=1.2, label="MPC")
            a.plot(t[m], SCALE[i] * rhsc.u[m, i], "--", color=_style.RED, lw=1.4, label="RHSC")
            for b in (model.U_LOW[i], model.U_UP[i]):
                a.axhline(SCALE[i] * b, ls="-.", color="k", lw=1.0)
            a.set_xlim(0, tmax)
        ax[i, 0].set_ylabel(NAMES[i])
    ax[2, 0].set_xlabel("time [s]")
    ax[2, 1].set_xlabel(f"time [s] (first {fig_6_2.ZOOM:g} s)")
    ax[0, 0].legend(loc="upper right", fontsize=8)
    ax[0, 0].set_title("Figure 6.3: control inputs and bounds (6.17)")
    fig.tight_layout()
    return _style.save(fig, outdir, "fig_6_3.png")


if __name__ == "__main__":
    _style.main(make)
