"""Figures 4.3 and 4.4 of the thesis: closed loop of the SISO example (section 4.4.1), N = 5.

Algorithm 4 with (4.23) and with (4.22) in line 3, from ``x(0) = 0``, with the
reference taking the values of figures 4.1, 4.2: ``r = 0.5`` (k = 0..24),
``-0.5`` (k = 25..49), ``0`` (k = 50..74).

* ``fig_4_3.png``: r_k (black, dotted) and y(k) with (4.23) (blue, solid) and
  (4.22) (cyan, dashed);
* ``fig_4_4.png``: u(k) with (4.23) (red, solid) and (4.22) (green, dashed),
  bounds on u (black, dash-dotted).

Uses only the public API of ``invsets`` and ``rhsc_linear``.  Run
``.venv/bin/python -m figures.fig_4_3_4_4 [OUTDIR]`` from the repository root (default:
``figures/``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets import examples
from rhsc_linear import TrackingRHSC, simulate

X0 = (0.0, 0.0)
SEGMENTS = ((0.5, 25), (-0.5, 25), (0.0, 25))


def reference() -> np.ndarray:
    """The reference r_k, one row per step (75 steps)."""
    return np.concatenate([np.full(k, v) for v, k in SEGMENTS])[:, None]


def run(N: int | None = None) -> dict:
    """Closed loops of algorithm 4 with (4.23) and (4.22): ``{"reduced": cl, "augmented": cl}``."""
    ex = examples.siso()
    N = ex.N if N is None else N
    r = reference()
    return {
        f: simulate(TrackingRHSC(ex.design, ex.X, ex.U, N, formulation=f), (ex.A, ex.B), X0, r)
        for f in ("reduced", "augmented")
    }


def plot_fig_4_3(loops: dict, path) -> Path:
    """Outputs y(k) of both formulations and the reference."""
    red, aug = loops["reduced"], loops["augmented"]
    k = np.arange(red.steps)
    fig, ax = plt.subplots(figsize=(8.2, 3.6))
    ax.plot(
        k,
        red.r[:, 0],
        color="black",
        linestyle=":",
        linewidth=1.6,
        drawstyle="steps-post",
        label=r"$r_k$",
    )
    ax.plot(k, red.y[:, 0], color="blue", linestyle="-", linewidth=1.6, label=r"$y(k)$, (4.23)")
    ax.plot(k, aug.y[:, 0], color="cyan", linestyle="--", linewidth=1.6, label=r"$y(k)$, (4.22)")
    ax.set_xlabel("time-step $k$")
    ax.set_ylabel("output $y$")
    ax.set_xlim(0, k[-1])
    ax.set_ylim(-0.7, 0.7)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    ax.set_title("Figure 4.3: tracking performance, SISO example, N = 5", fontsize=10)
    return _save(fig, path)


def plot_fig_4_4(loops: dict, U, path) -> Path:
    """Inputs u(k) of both formulations and the input bounds."""
    red, aug = loops["reduced"], loops["augmented"]
    k = np.arange(red.steps)
    lo, hi = _bounds(U, 0)
    fig, ax = plt.subplots(figsize=(8.2, 3.6))
    ax.plot(
        k,
        red.u[:, 0],
        color="red",
        linestyle="-",
        linewidth=1.6,
        drawstyle="steps-post",
        label=r"$u(k)$, (4.23)",
    )
    ax.plot(
        k,
        aug.u[:, 0],
        color="green",
        linestyle="--",
        linewidth=1.6,
        drawstyle="steps-post",
        label=r"$u(k)$, (4.22)",
    )
    ax.axhline(hi, color="black", linestyle="-.", linewidth=1.2, label="bounds on $u$")
    ax.axhline(lo, color="black", linestyle="-.", linewidth=1.2)
    ax.set_xlabel("time-step $k$")
    ax.set_ylabel("input $u$")
    ax.set_xlim(0, k[-1])
    ax.set_ylim(lo - 0.2, hi + 0.2)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    ax.set_title("Figure 4.4: control signal, SISO example, N = 5", fontsize=10)
    return _save(fig, path)


def _bounds(U, i):
    """Lower and upper bound of input ``i`` over the polytope ``U`` (support function)."""
    e = np.zeros(U.n)
    e[i] = 1.0
    return -U.support(-e), U.support(e)


def _save(fig, path) -> Path:
    path = Path(path)
    fig.tight_layout()
    return _style.save(fig, path.parent, path.name, dpi=130, bbox=None)


def make(outdir=_style.HERE, loops: dict | None = None) -> list[Path]:
    """Run the closed loops (unless given); write ``fig_4_3.png``, ``fig_4_4.png`` to ``outdir``."""
    outdir = Path(outdir)
    loops = run() if loops is None else loops
    U = examples.siso().U
    return [
        plot_fig_4_3(loops, outdir / "fig_4_3.png"),
        plot_fig_4_4(loops, U, outdir / "fig_4_4.png"),
    ]


if __name__ == "__main__":
    _style.main(make)
