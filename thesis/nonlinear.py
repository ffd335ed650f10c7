"""Thesis-vs-computed rows of the nonlinear controller (section 3.5) and figure 3.6.

:func:`thesis_rows` runs the oscillator's closed loop of section 3.5 from the
state at rest ``x0 = [0, 0]`` with both formulations (3.22) and (3.25), writes
``fig_3_6.png`` into ``figdir`` (the loop of (3.22) is :func:`figures.fig_3_6.run`,
simulated once and drawn by :func:`figures.fig_3_6.make`) and returns
:class:`thesis.report.Row` items for the main job's table.  It takes a few seconds.
"""

from __future__ import annotations

import pathlib

import numpy as np

from figures import fig_3_6
from invsets.examples import oscillator
from rhsc_nonlinear import equivalent_control, simulate, sliding_q_matrix
from rhsc_nonlinear.examples import oscillator_rhsc, oscillator_terminal_set
from rhsc_nonlinear.sliding import sample_points

from .report import Row

__all__ = ["thesis_rows", "STEPS", "X0"]

STEPS = fig_3_6.STEPS  # 50
X0 = fig_3_6.X0  # (0, 0), at rest


def thesis_rows(figdir) -> list[Row]:
    """Run the section 3.5 closed loop, write ``figdir/fig_3_6.png``, return the table rows."""
    figdir = pathlib.Path(figdir)
    figdir.mkdir(parents=True, exist_ok=True)
    osc = oscillator()
    S = oscillator_terminal_set()
    ctrl = oscillator_rhsc(N=osc.N, formulation="psi")
    ctrl_d = oscillator_rhsc(N=osc.N, formulation="difference")
    sim = fig_3_6.run(ctrl)
    sim_d = simulate(ctrl_d, osc.f, X0, steps=STEPS)
    u_lo, u_hi = float(osc.U.vertices.min()), float(osc.U.vertices.max())
    path = fig_3_6.make(figdir, sim)
    rows = []

    first = sim.results[0]
    xN = first.x_pred[osc.N]
    margin = float(np.min(S.b - S.A @ xN) / np.max(np.linalg.norm(S.A, axis=1)))
    rows.append(
        Row(
            f"3.5 x0 = [0, 0] feasible for (3.22), N = {osc.N}",
            "feasible initial state",
            f"{first.status}, x_N ∈ S (margin {margin:.1e})",
            first.status == "optimal" and bool(S.contains(xN, 1e-7)),
        )
    )

    err = abs(float(sim.y_final[0]) - osc.r)
    rows.append(
        Row(
            f"3.5 closed loop |y - r| at end (k = {STEPS})",
            "→ 0 smoothly",
            f"{err:.1e}",
            err < 1e-3,
        )
    )

    y = np.append(sim.y[:, 0], sim.y_final[0])
    rises = float(np.min(np.diff(y)))
    over = float(np.max(y) - osc.r)
    rows.append(
        Row(
            "3.5 y(k) monotone, no overshoot (fig. 3.6)",
            "smooth approach",
            f"min Δy = {rises:.1e}, max y - r = {over:.1e}",
            rises >= -1e-9 and over <= 1e-9,
        )
    )

    rows.append(
        Row(
            "3.5 0 <= u <= 5 at all steps (3.53)",
            "0 <= u <= 5 at all times",
            f"u ∈ [{sim.u.min():.3f}, {sim.u.max():.3f}]",
            bool(sim.u.min() >= u_lo - 1e-9 and sim.u.max() <= u_hi + 1e-9),
        )
    )

    xmax = float(np.max(np.abs(sim.x)))
    rows.append(
        Row(
            "3.5 |x|∞ <= 1 at all steps (3.52)", "x ∈ X", f"max |x|∞ = {xmax:.4f}", xmax <= 1 + 1e-7
        )
    )

    n_opt = sim.statuses.count("optimal")
    n_fb = int(sim.fallbacks.sum())
    rows.append(
        Row(
            "thm 3.1 persistent feasibility (3.22)",
            "feasible at all steps",
            f"{n_opt}/{STEPS} optimal, {n_fb} fallbacks",
            sim.all_admissible,
        )
    )

    # (3.30): V*(x(k+1)) <= V(x(k+1), U°) = V*(x(k)) - s_{k+1}^2
    eq_gap, excess = 0.0, 0.0
    for prev, cur in zip(sim.results[:-1], sim.results[1:], strict=False):
        bound = prev.cost - float(prev.s_pred[0] @ prev.s_pred[0])
        eq_gap = max(eq_gap, abs(cur.candidate_cost - bound))
        excess = max(excess, cur.cost - cur.candidate_cost)
    rows.append(
        Row(
            "(3.30) V*(x(k+1)) <= V*(x(k)) - s_{k+1}^2",
            "holds (shifted plan (3.33))",
            f"|V(U°) - (V* - s²)| <= {eq_gap:.1e}, V* - V(U°) <= {excess:.1e}",
            eq_gap <= 1e-9 and excess <= 1e-12,
        )
    )

    du = float(np.max(np.abs(sim.u - sim_d.u)))
    rows.append(
        Row(
            "(3.22) and (3.25) give the same closed loop",
            "equivalent",
            f"max |Δu| = {du:.1e}",
            du <= 1e-5,
        )
    )

    # (3.56)-(3.58): ||S||^2 = E Q E^T with E = [e_{k+1} .. e_{k+N+1}]
    Q = sliding_q_matrix(ctrl.operators[0], osc.N)
    gaps = []
    for res in sim.results[:10]:
        E = np.array([osc.h(x) for x in res.x_pred[1:]]) - osc.r
        E = np.append(
            E, osc.h(osc.f(res.x_pred[-1], [0.0])) - osc.r
        )  # e_{k+N+1} depends on x_{k+N} only
        gaps.append(abs(float(E @ Q @ E) - res.cost))
    rows.append(
        Row(
            "(3.56)-(3.58) E Q Eᵀ = ||S||² along the loop",
            "equal",
            f"max gap {max(gaps):.1e}",
            max(gaps) <= 1e-12,
        )
    )

    # (3.59): closed form against root finding on (3.14), on points of S
    ctrl_root = oscillator_rhsc(explicit_equivalent_control=False)
    pts = sample_points(S, 20, seed=1)
    ueq_gap = max(
        abs(float(equivalent_control(ctrl_root.surface, x, [osc.r], osc.U)[0]) - osc.u_eq(x))
        for x in pts
    )
    rows.append(
        Row(
            "(3.59) u_eq closed form vs root of (3.14) on S",
            "equal",
            f"max gap {ueq_gap:.1e}",
            ueq_gap <= 1e-9,
        )
    )

    # (3.55): Ψ by recursive substitution through f against the closed form (sign of (3.54) is opposite)
    psi_gap = max(abs(float(ctrl.sliding_variable(x)[0]) + osc.psi(x)) for x in pts)
    rows.append(
        Row(
            "(3.55) Ψ(x) from (3.54) by substitution",
            "Ψ = [(1-ρ) Ts] x - (1-ρ) r",
            f"max gap {psi_gap:.1e} (sign of (3.54))",
            psi_gap <= 1e-12,
        )
    )

    med = float(np.median(sim.solve_times))
    rows.append(
        Row(
            "fig. 3.6 regenerated",
            "y → r, u within bounds",
            f"{path.name}; SLSQP median {1e3 * med:.1f} ms/step",
            path.exists(),
        )
    )
    return rows
