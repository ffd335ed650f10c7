"""Thesis figure 3.5: the sets of the nonlinear oscillator (section 3.5).

The feasible set 𝒳 (light gray), the states where the equivalent control is
feasible (red), 𝒳ᵉᵠ = 𝒳 ∩ {0 <= u_eq <= 5} (magenta; drawn from its exact
indicator, with the polyhedral inner approximation used for the computations as
a dashed outline), the invariant set 𝒮 (cyan), the invariant part of the
sliding surface 𝒮̄ (black, solid) and the equilibrium point (black, dot).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets.examples import oscillator, oscillator_sets


def make(outdir=_style.HERE) -> Path:
    osc = oscillator()
    sets = oscillator_sets()
    fig, ax = plt.subplots(figsize=(7.4, 5.2))
    lo, hi = -1.5, 1.5
    g = np.linspace(lo, hi, 601)
    X1, X2 = np.meshgrid(g, g)
    ueq = np.vectorize(lambda a, b: osc.u_eq([a, b]))(X1, X2)
    feas = (ueq >= 0) & (ueq <= 5)
    inX = (np.abs(X1) <= 1) & (np.abs(X2) <= 1)
    # the legend shows the drawn artists themselves, so each swatch has the colour and alpha
    # of its region (a hand-made swatch of the pale u_eq region was saturated red)
    ueq_ok = ax.contourf(X1, X2, feas.astype(float), levels=[0.5, 1.5], colors=[_style.RED], alpha=0.55)
    hX = sets["X"].plot(ax, facecolor=_style.LIGHT_GRAY, alpha=0.9, edgecolor="black", linewidth=0.8,
                        return_artist=True)
    xeq = ax.contourf(X1, X2, (feas & inX).astype(float), levels=[0.5, 1.5], colors=[_style.MAGENTA])
    h_inner = sets["Xeq_inner"].plot(ax, facecolor="none", edgecolor="black", linewidth=0.8, linestyle="--",
                                     return_artist=True)
    hS = sets["S"].plot(ax, facecolor=_style.CYAN, edgecolor="black", linewidth=0.8, return_artist=True)
    hSbar = sets["Sbar"].plot(ax, color="black", linewidth=2.0, return_artist=True)
    ax.plot(*osc.equilibrium, "o", color="black", markersize=5)
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_aspect("equal")
    ax.set_xlabel("$x_1$ (position)")
    ax.set_ylabel("$x_2$ (velocity)")
    handles = [hX, ueq_ok.legend_elements()[0][0], xeq.legend_elements()[0][0], hS, h_inner, hSbar]
    ax.legend(handles, [r"$\mathcal{X}$", r"$u^{eq}\in\mathcal{U}$", r"$\mathcal{X}^{eq}$", r"$\mathcal{S}$",
                        r"inner polytope of $\mathcal{X}^{eq}$", r"$\bar{\mathcal{S}}$"],
              loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    ax.set_title(r"Figure 3.5: $\mathcal{X}\supset\mathcal{X}^{eq}\supset\mathcal{S}\supset\bar{\mathcal{S}}$")
    return _style.save(fig, outdir, "fig_3_5.png")


if __name__ == "__main__":
    _style.main(make)
