"""Robust invariant sets of the disturbed double integrator of ``docs/robust.md``, section 4.

``x+ = (A + B K) x + w`` with ``A = [[1, 1], [0, 1]]``, ``B = [0.5; 1]``, ``K = [-0.1, -0.4]``,
``|x1| <= 5``, ``|x2| <= 2``, ``|K x| <= 1`` and ``|w_i| <= 0.2``.  Drawn: the constraint set
``X_cl`` (light gray), the nominal MPI set ``O∞(0)`` (light cyan), the maximal robust positive
invariant set ``O∞(W)`` (cyan), the outer ε-approximation ``F(α, s)`` of the minimal robust
positive invariant set (red, ε = 1e-3), a few disturbed trajectories from vertices of ``O∞(W)``
(black), and ``W`` itself at the origin (magenta).

Usage, from the repository root: ``.venv/bin/python -m figures.fig_robust_demo [OUTDIR]`` writes
``fig_robust_demo.png`` (default: into ``figures/``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets import Polytope, max_positive_invariant
from invsets.invariance.robust import max_robust_positive_invariant, min_robust_invariant_outer


def sets():
    A, B, K = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.5], [1.0]]), np.array([[-0.1, -0.4]])
    AK = A + B @ K
    X = Polytope.box([-5, -2], [5, 2])
    Xcl = X & Polytope(np.vstack([K, -K]), [1, 1])
    W = Polytope.box([-0.2, -0.2], [0.2, 0.2])
    O0 = max_positive_invariant(AK, Xcl)
    OW = max_robust_positive_invariant(AK, Xcl, W)
    F = min_robust_invariant_outer(AK, W, 1e-3)
    return AK, Xcl, W, O0, OW, F


def make(outdir=_style.HERE) -> Path:
    AK, Xcl, W, O0, OW, F = sets()
    fig, ax = plt.subplots(figsize=(7.6, 4.6))
    Xcl.plot(ax, facecolor=_style.LIGHT_GRAY, edgecolor="black", linewidth=0.8)
    O0.plot(ax, facecolor=_style.LIGHT_CYAN, edgecolor=_style.DARK_CYAN, linewidth=0.8)
    OW.plot(ax, facecolor=_style.CYAN, edgecolor="black", linewidth=0.8, alpha=0.9)
    F.plot(ax, facecolor=_style.RED, edgecolor="black", linewidth=0.6, alpha=0.85)
    W.plot(ax, facecolor=_style.MAGENTA, edgecolor="black", linewidth=0.6)
    # disturbed trajectories from two vertices of O∞(W), with disturbances at vertices of W
    rng = np.random.default_rng(3)
    Wv = W.vertices
    V = OW.vertices
    for x in V[np.argsort(V[:, 0])[[0, -1]]]:
        traj = [x]
        for _ in range(40):
            traj.append(AK @ traj[-1] + Wv[rng.integers(len(Wv))])
        traj = np.array(traj)
        ax.plot(traj[:, 0], traj[:, 1], "-", color="black", linewidth=0.7, marker=".", markersize=3)
    ax.set_xlim(-5.5, 5.5)
    ax.set_ylim(-2.5, 2.5)
    ax.set_aspect("equal")
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in
               (_style.LIGHT_GRAY, _style.LIGHT_CYAN, _style.CYAN, _style.RED, _style.MAGENTA)]
    handles.append(plt.Line2D([], [], color="black", lw=0.7, marker="."))
    ax.legend(handles, [r"$X_{cl}$", r"$O_\infty(0)$", r"$O_\infty(W)$", r"$F(\alpha, s) \supseteq F_\infty$",
                        "$W$", "disturbed trajectories"],
              loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    ax.set_title(r"Robust invariant sets, $x^+ = (A + BK)x + w$, $\|w\|_\infty \leq 0.2$")
    return _style.save(fig, outdir, "fig_robust_demo.png")


if __name__ == "__main__":
    _style.main(make)
