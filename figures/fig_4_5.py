"""Thesis figure 4.5: the MIMO example's sets in R^3 (section 4.4.2).

Feasible set 𝒳 (light gray), invariant sliding domains 𝒮 = proj_x 𝒯 (cyan) and
𝒮̄ (blue), and the set of feasible steady states 𝒳ˢˢ (dark gray), with
𝒳 ⊃ 𝒮 ⊃ 𝒮̄ ⊃ 𝒳ˢˢ.
"""

from __future__ import annotations

from pathlib import Path

from figures import _style
from figures._style import plt
from invsets import (
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
    steady_state_sets,
)
from invsets.examples import mimo


def make(outdir=_style.HERE) -> Path:
    ex = mimo()
    d = ex.design
    S = sliding_domain_projection(invariant_sliding_domain(d, ex.X, ex.U, warn=False), d)
    Sbar = reduced_invariant_sliding_domain(d, ex.X, ex.U, warn=False)
    Xss = steady_state_sets(d, ex.X, ex.U).X
    fig = plt.figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    ex.X.plot(ax, facecolor=_style.LIGHT_GRAY, alpha=0.12, edgecolor="#999999", linewidth=0.5)
    S.plot(ax, facecolor=_style.CYAN, alpha=0.30, edgecolor="#2a8a99", linewidth=0.6)
    Sbar.plot(ax, facecolor=_style.BLUE, alpha=0.55, edgecolor="black", linewidth=0.6)
    Xss.plot(ax, facecolor=_style.DARK_GRAY, alpha=1.0, edgecolor="black", linewidth=0.8)
    ax.set_xlabel("$x_1$")
    ax.set_ylabel("$x_2$")
    ax.set_zlabel("$x_3$")
    ax.view_init(elev=20, azim=-50)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, alpha=a) for c, a in
               ((_style.LIGHT_GRAY, 0.5), (_style.CYAN, 0.6), (_style.BLUE, 0.8), (_style.DARK_GRAY, 1.0))]
    ax.legend(handles, [r"$\mathcal{X}$", r"$\mathcal{S}$", r"$\bar{\mathcal{S}}$", r"$\mathcal{X}^{ss}$"],
              loc="upper left")
    ax.set_title(r"Figure 4.5: $\mathcal{X}\supset\mathcal{S}\supset\bar{\mathcal{S}}\supset\mathcal{X}^{ss}$"
                 " (MIMO example)")
    return _style.save(fig, outdir, "fig_4_5.png")


if __name__ == "__main__":
    _style.main(make)
