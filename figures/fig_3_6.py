"""Thesis figure 3.6: RHSC output tracking of the nonlinear oscillator (section 3.5).

Closed loop of the controller (3.22) with N = 4, rho = 0.8, r = 0.8, 0 <= u <= 5 and the
terminal set S of figure 3.5, from the feasible initial state at rest, x0 = [0, 0], for
50 steps.  :func:`run` simulates it, :func:`make` draws it (``fig_3_6.png``) with
:func:`rhsc_nonlinear.figure_3_6`.  Uses the public API only:

    .venv/bin/python -m figures.fig_3_6 [OUTDIR]     # default OUTDIR: figures/
"""

from __future__ import annotations

from pathlib import Path

from figures import _style
from invsets.examples import oscillator
from rhsc_nonlinear import figure_3_6, simulate
from rhsc_nonlinear.examples import oscillator_rhsc

STEPS = 50
X0 = (0.0, 0.0)


def run(ctrl=None):
    """Figure 3.6's closed loop: ``STEPS`` steps of ``ctrl`` (default (3.22), N = 4) from ``X0``."""
    osc = oscillator()
    ctrl = oscillator_rhsc(N=osc.N) if ctrl is None else ctrl
    return simulate(ctrl, osc.f, X0, steps=STEPS)


def make(outdir=_style.HERE, sim=None) -> Path:
    """Run the closed loop (unless given as ``sim``); write ``fig_3_6.png`` into ``outdir``."""
    osc = oscillator()
    sim = run() if sim is None else sim
    path = Path(outdir) / "fig_3_6.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure_3_6(
        sim, path, Ts=osc.Ts, u_bounds=(float(osc.U.vertices.min()), float(osc.U.vertices.max()))
    )
    return path


if __name__ == "__main__":
    _style.main(make)
