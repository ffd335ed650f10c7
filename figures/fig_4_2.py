"""Thesis figure 4.2: 𝒮̄ ⊂ 𝒮 ⊂ R^2 of the SISO example (section 4.4.1).

𝒮̄ (blue) and 𝒮 = proj_x 𝒯 (cyan), sliding surfaces s = 0 for r~ = 0, ±0.5
(black, solid) and the corresponding equilibrium points (black, dot).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import _style
from figures._style import plt
from invsets import (
    Polytope,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
)
from invsets.examples import siso


def make(outdir=_style.HERE) -> Path:
    ex = siso()
    d = ex.design
    T = invariant_sliding_domain(d, ex.X, ex.U, warn=False)
    S = sliding_domain_projection(T, d)
    Sbar = reduced_invariant_sliding_domain(d, ex.X, ex.U, warn=False)
    fig, ax = plt.subplots(figsize=(6.4, 5.0))
    S.plot(ax, facecolor=_style.CYAN, edgecolor="black", linewidth=0.7, label=r"$\mathcal{S}$")
    Sbar.plot(ax, facecolor=_style.BLUE, edgecolor="black", linewidth=0.7, label=r"$\bar{\mathcal{S}}$")
    for i, r in enumerate(ex.references):
        line = S & Polytope(np.zeros((0, 2)), np.zeros(0), d.G, d.H @ [r])
        line.plot(ax, color="black", linewidth=1.5,
                  label=r"$s = 0$, $\tilde r = 0, \pm 0.5$" if i == 0 else "_nolegend_")
        xe = d.N @ [r]
        ax.plot(*xe, "o", color="black", markersize=4, label="equilibria" if i == 0 else "_nolegend_")
    ax.set_xlim(-1.05, 1.05)
    ax.set_ylim(-1.05, 1.05)
    ax.set_aspect("equal")
    ax.set_xticks(np.linspace(-1, 1, 5))
    ax.set_yticks(np.linspace(-1, 1, 5))
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    # outside the axes: inside, any corner covers part of 𝒮 (upper right did)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    ax.set_title(r"Figure 4.2: $\bar{\mathcal{S}} \subset \mathcal{S}$ (SISO example)")
    return _style.save(fig, outdir, "fig_4_2.png")


if __name__ == "__main__":
    _style.main(make)
