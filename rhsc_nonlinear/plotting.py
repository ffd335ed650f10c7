"""Figure 3.6 style plots of a closed loop: output and reference, input and its bounds."""

from __future__ import annotations

import numpy as np

from .simulation import SimulationResult

__all__ = ["plot_tracking", "figure_3_6"]


def plot_tracking(
    sim: SimulationResult,
    Ts: float = 1.0,
    u_bounds=None,
    axes=None,
    output: int = 0,
    input: int = 0,
    *,
    return_artists: bool = False,
):
    """Draw ``y(k)`` (blue, solid) with ``r`` (black, dotted) and ``u(k)`` (red, solid) with its bounds.

    The styles are those of the caption of thesis figure 3.6; each axes gets a legend, the
    input bounds (one entry, "u bounds") included.

    Parameters
    ----------
    sim : SimulationResult
    Ts : float
        Sampling time; the abscissa is ``k Ts``.
    u_bounds : (float, float), optional
        Input bounds drawn black, dash-dotted.
    axes : pair of matplotlib Axes, optional
        Output axes and input axes; a new two-row figure when omitted.
    output, input : int
        Which output and input to draw.
    return_artists : bool, optional
        Return the artists drawn instead of the axes (default ``False``).

    Returns
    -------
    (Axes, Axes) or dict
        The output and input axes; with ``return_artists=True`` a dict of the ``Line2D``
        artists: ``"y"``, ``"r"``, ``"u"`` and ``"u_bounds"`` (a list, empty without
        ``u_bounds``).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from rhsc_nonlinear import plot_tracking, simulate
    >>> from rhsc_nonlinear.examples import oscillator_rhsc
    >>> from invsets.examples import oscillator
    >>> sim = simulate(oscillator_rhsc(), oscillator().f, [0.0, 0.0], steps=3)
    >>> art = plot_tracking(sim, Ts=0.1, u_bounds=(0, 5), return_artists=True)
    >>> sorted(art), [b.get_ydata()[0] for b in art["u_bounds"]]
    (['r', 'u', 'u_bounds', 'y'], [0, 5])
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.8))
    ay, au = axes
    k = np.arange(sim.x.shape[0])
    t = k * Ts
    y = np.append(sim.y[:, output], sim.y_final[output])
    r = np.append(sim.r[:, output], sim.r[-1, output])
    (y_line,) = ay.plot(t, y, color="tab:blue", linestyle="-", linewidth=1.5, label="y(k)")
    (r_line,) = ay.plot(t, r, color="black", linestyle=":", linewidth=1.5, label="r")
    ay.set_ylabel("y")
    ay.legend(loc="lower right")
    ay.grid(True, alpha=0.3)
    u = np.append(
        sim.u[:, input], sim.u[-1, input]
    )  # hold the last input to the end of the interval
    (u_line,) = au.step(t, u, where="post", color="tab:red", linestyle="-", linewidth=1.5,
                        label="u(k)")
    bounds = []
    if u_bounds is not None:
        for i, b in enumerate(u_bounds):
            bounds.append(au.axhline(b, color="black", linestyle="-.", linewidth=1.2,
                                     label="u bounds" if i == 0 else "_nolegend_"))
        span = u_bounds[1] - u_bounds[0]
        au.set_ylim(u_bounds[0] - 0.08 * span, u_bounds[1] + 0.08 * span)
    au.set_ylabel("u")
    au.set_xlabel("time [s]" if Ts != 1.0 else "k")
    au.legend(loc="center right")
    au.grid(True, alpha=0.3)
    if return_artists:
        return {"y": y_line, "r": r_line, "u": u_line, "u_bounds": bounds}
    return ay, au


def figure_3_6(sim: SimulationResult, path, Ts: float, u_bounds=(0.0, 5.0), dpi: int = 150):
    """Write thesis figure 3.6 for a closed loop of the oscillator to ``path`` (PNG); return the figure.

    "RHSC output tracking performance in terms of y(k) (blue, solid) and r
    (black, dotted) as well as the commanded input signal u(k) (red, solid)
    and input bounds (black, dash-dotted)."
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.8))
    plot_tracking(sim, Ts=Ts, u_bounds=u_bounds, axes=axes)
    axes[0].set_title(
        "Figure 3.6: RHSC output tracking (oscillator, N = 4, ρ = 0.8, r = 0.8)", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return fig
