"""Thesis figure 3.6: RHSC output tracking of the nonlinear oscillator (section 3.5).

Closed loop of the controller (3.22) with N = 4, rho = 0.8, r = 0.8, 0 <= u <= 5 and the
terminal set S of figure 3.5, from the feasible initial state at rest, x0 = [0, 0].
Writes figures/fig_3_6.png.  Uses the public API only:

    .venv/bin/python figures/fig_3_6.py
"""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")

from invsets.examples import oscillator  # noqa: E402
from rhsc_nonlinear import figure_3_6, simulate  # noqa: E402
from rhsc_nonlinear.examples import oscillator_rhsc  # noqa: E402

STEPS = 50


PNG = pathlib.Path(__file__).with_name("fig_3_6.png")


def main(path: pathlib.Path = PNG) -> pathlib.Path:
    osc = oscillator()
    sim = simulate(oscillator_rhsc(N=osc.N), osc.f, [0.0, 0.0], steps=STEPS)
    figure_3_6(
        sim, path, Ts=osc.Ts, u_bounds=(float(osc.U.vertices.min()), float(osc.U.vertices.max()))
    )
    print(
        f"wrote {path}: |y - r| at k = {STEPS}: {abs(sim.y_final[0] - osc.r):.2e}, "
        f"u in [{sim.u.min():.3f}, {sim.u.max():.3f}], statuses {set(sim.statuses)}"
    )
    return path


if __name__ == "__main__":
    main()
