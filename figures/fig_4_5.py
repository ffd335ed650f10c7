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
    styles = [  # (set, facecolor, alpha, edgecolor, linewidth, legend label)
        (ex.X, _style.LIGHT_GRAY, 0.12, "#999999", 0.5, r"$\mathcal{X}$"),
        (S, _style.CYAN, 0.30, "#2a8a99", 0.6, r"$\mathcal{S}$"),
        (Sbar, _style.BLUE, 0.55, "black", 0.6, r"$\bar{\mathcal{S}}$"),
        (Xss, _style.DARK_GRAY, 1.0, "black", 0.8, r"$\mathcal{X}^{ss}$"),
    ]
    handles = []
    for P, color, alpha, edge, lw, label in styles:
        artist = P.plot(ax, facecolor=color, alpha=alpha, edgecolor=edge, linewidth=lw,
                        return_artist=True)
        # a swatch as the region looks: a solid set shows two faces (front and back) over each
        # point, so its colour has alpha 1 - (1 - a)^2; a flat set (X^ss) one face
        layers = 1 if P.dim < 3 else 2
        handles.append(plt.Rectangle((0, 0), 1, 1, facecolor=artist.get_facecolor()[0][:3],
                                     alpha=1 - (1 - alpha) ** layers, edgecolor=edge, linewidth=lw))
    _style.axes_3d(ax, "$x_3$", elev=20, azim=-50)
    # outside the axes, where the legend covers no set (inside, it hid the top of S)
    ax.legend(handles, [st[-1] for st in styles], loc="upper left", bbox_to_anchor=(1.0, 0.9))
    ax.set_title(r"Figure 4.5: $\mathcal{X}\supset\mathcal{S}\supset\bar{\mathcal{S}}\supset\mathcal{X}^{ss}$"
                 " (MIMO example)")
    return _style.save(fig, outdir, "fig_4_5.png")


if __name__ == "__main__":
    _style.main(make)
