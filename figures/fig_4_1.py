"""Thesis figure 4.1: the invariant sliding domain 𝒯 ⊂ R^3 of the SISO example (section 4.4.1).

𝒯 (light cyan), its slices at r~ = 0 and ±0.5 (dark cyan), the sliding surfaces
s = 0 within the slices (black, solid) and the equilibrium points (black, dot).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets import Polytope, invariant_sliding_domain
from invsets.examples import siso


def make(outdir=_style.HERE) -> Path:
    ex = siso()
    d = ex.design
    T = invariant_sliding_domain(d, ex.X, ex.U, warn=False)
    fig = plt.figure(figsize=(6.4, 5.4))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)  # draw in call order
    hT = T.plot(ax, facecolor=_style.LIGHT_CYAN, alpha=0.35, edgecolor="#6aa9b3", linewidth=0.5,
                return_artist=True)
    for r in ex.references:
        plane = Polytope(np.zeros((0, 3)), np.zeros(0), [[0, 0, 1.0]], [r])
        hslice = (T & plane).plot(ax, facecolor=_style.DARK_CYAN, alpha=0.85, edgecolor="black",
                                  linewidth=0.6, return_artist=True)
        surface = T & plane & Polytope(np.zeros((0, 3)), np.zeros(0), np.hstack([d.G, -d.H]), [0.0])
        hs = surface.plot(ax, color="black", linewidth=1.6, return_artist=True)
        xe = d.N @ [r]
        hxe = ax.scatter([xe[0]], [xe[1]], [r], color="black", s=22, depthshade=False, zorder=10)
    # swatch of T as it looks: front and back faces over each point, alpha 1 - (1 - 0.35)^2
    swatch_T = plt.Rectangle((0, 0), 1, 1, facecolor=hT.get_facecolor()[0][:3],
                             alpha=1 - (1 - 0.35) ** 2, edgecolor="#6aa9b3", linewidth=0.5)
    ax.legend([swatch_T, hslice, hs, hxe],
              [r"$\mathcal{T}$", r"slices $\tilde r = 0, \pm 0.5$", r"$s = 0$", "equilibria"],
              loc="upper left", bbox_to_anchor=(1.0, 0.9), fontsize=9)
    _style.axes_3d(ax, r"$\tilde r$", elev=22, azim=-58)
    ax.set_title(r"Figure 4.1: $\mathcal{T}\subset\mathbb{R}^3$ with slices at $\tilde r = 0, \pm 0.5$")
    return _style.save(fig, outdir, "fig_4_1.png")


if __name__ == "__main__":
    _style.main(make)
