"""Figures 4.6 and 4.7 of the thesis: closed loop of the MIMO example (section 4.4.2), N = 10.

Algorithm 4 with (4.23) in line 3, from ``x(0) = 0``, for a piecewise
constant reference whose third piece (k = 50..74) is not a feasible steady
output: ``r = (0.8, 0.3)`` needs the steady input ``u1 = 1.7 r1 - 0.3 r2 = 1.27 > 1``.
There the output converges to the best feasible setpoint (about
``(0.6412, 0.3)`` with the offset weight ``T = H``), with the input constraint
``u1 <= 1`` active, as the thesis describes for k = 50..75.

* ``fig_4_6.png``: r_{1,k}, r_{2,k} (black, dotted) and y_1(k), y_2(k) (blue, solid);
* ``fig_4_7.png``: u_1(k), u_2(k) (red, solid) and the bounds (black, dash-dotted).

Uses only the public API of ``invsets`` and ``rhsc_linear``.  Run
``.venv/bin/python -m figures.fig_4_6_4_7 [OUTDIR]`` from the repository root (default:
``figures/``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets import examples
from rhsc_linear import TrackingRHSC, simulate

X0 = (0.0, 0.0, 0.0)
SEGMENTS = (((0.4, -0.5), 25), ((-0.3, 0.6), 25), ((0.8, 0.3), 25), ((0.0, 0.0), 25))
INFEASIBLE = (50, 75)  # steps k with an infeasible reference: range(*INFEASIBLE)


def reference() -> np.ndarray:
    """The reference r_k, one row per step (100 steps, 2 columns)."""
    return np.vstack([np.tile(v, (k, 1)) for v, k in SEGMENTS])


def run(N: int | None = None, settings=None):
    """The closed loop of algorithm 4 with (4.23)."""
    ex = examples.mimo()
    N = ex.N if N is None else N
    ctrl = TrackingRHSC(ex.design, ex.X, ex.U, N, settings=settings)
    return simulate(ctrl, (ex.A, ex.B), X0, reference())


def plot_fig_4_6(loop, path) -> Path:
    """Outputs y_1, y_2 and the reference components."""
    k = np.arange(loop.steps)
    fig, axes = plt.subplots(2, 1, figsize=(8.2, 5), sharex=True)
    for i, ax in enumerate(axes):
        ax.axvspan(
            INFEASIBLE[0],
            INFEASIBLE[1],
            color="0.92",
            zorder=0,
            label="infeasible reference" if i == 0 else None,
        )
        ax.plot(
            k,
            loop.r[:, i],
            color="black",
            linestyle=":",
            linewidth=1.6,
            drawstyle="steps-post",
            label=rf"$r_{{{i + 1},k}}$",
        )
        ax.plot(
            k, loop.y[:, i], color="blue", linestyle="-", linewidth=1.6, label=rf"$y_{i + 1}(k)$"
        )
        ax.set_ylabel(rf"output $y_{i + 1}$")
        ax.set_ylim(-1.05, 1.05)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    axes[-1].set_xlabel("time-step $k$")
    axes[-1].set_xlim(0, k[-1])
    axes[0].set_title("Figure 4.6: tracking performance, MIMO example, (4.23), N = 10", fontsize=10)
    return _save(fig, path)


def plot_fig_4_7(loop, U, path) -> Path:
    """Inputs u_1, u_2 and their bounds."""
    k = np.arange(loop.steps)
    fig, axes = plt.subplots(2, 1, figsize=(8.2, 5), sharex=True)
    for i, ax in enumerate(axes):
        lo, hi = _bounds(U, i)
        ax.axvspan(
            INFEASIBLE[0],
            INFEASIBLE[1],
            color="0.92",
            zorder=0,
            label="infeasible reference" if i == 0 else None,
        )
        ax.plot(
            k,
            loop.u[:, i],
            color="red",
            linestyle="-",
            linewidth=1.6,
            drawstyle="steps-post",
            label=rf"$u_{i + 1}(k)$",
        )
        ax.axhline(
            hi, color="black", linestyle="-.", linewidth=1.2, label=rf"bounds on $u_{i + 1}$"
        )
        ax.axhline(lo, color="black", linestyle="-.", linewidth=1.2)
        ax.set_ylabel(rf"input $u_{i + 1}$")
        ax.set_ylim(lo - 0.25, hi + 0.25)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    axes[-1].set_xlabel("time-step $k$")
    axes[-1].set_xlim(0, k[-1])
    axes[0].set_title("Figure 4.7: control signals, MIMO example, (4.23), N = 10", fontsize=10)
    return _save(fig, path)


def _bounds(U, i):
    e = np.zeros(U.n)
    e[i] = 1.0
    return -U.support(-e), U.support(e)


def _save(fig, path) -> Path:
    path = Path(path)
    fig.tight_layout()
    return _style.save(fig, path.parent, path.name, dpi=130, bbox=None)


def make(outdir=_style.HERE, loop=None) -> list[Path]:
    """Run the closed loop (unless given); write ``fig_4_6.png``, ``fig_4_7.png`` into ``outdir``."""
    outdir = Path(outdir)
    loop = run() if loop is None else loop
    U = examples.mimo().U
    return [
        plot_fig_4_6(loop, outdir / "fig_4_6.png"),
        plot_fig_4_7(loop, U, outdir / "fig_4_7.png"),
    ]


if __name__ == "__main__":
    _style.main(make)
