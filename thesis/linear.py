"""Rows of the main job's table for chapter 4's closed loops, and figures 4.3, 4.4, 4.6, 4.7.

:func:`thesis_rows` runs the closed loops of sections 4.4.1 (SISO, N = 5,
(4.23) and (4.22)) and 4.4.2 (MIMO, N = 10, (4.23), with an infeasible
reference for k = 50..74), writes the four figures with the functions of the
figure modules :mod:`figures.fig_4_3_4_4` and :mod:`figures.fig_4_6_4_7` (whose
``run()`` gives the closed loops, simulated once and drawn by their ``make``),
and compares with what the thesis states: persistent feasibility (theorem
4.1), convergence to feasible setpoints and to the best feasible setpoint
(theorem 4.2), (4.22) and (4.23) "virtually identical" (section 4.4.1), and
the smaller QP of (4.23) compared with the tracking MPC (2.27) (section 4.1).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from figures import fig_4_3_4_4, fig_4_6_4_7
from invsets import examples
from rhsc_linear import TrackingMPC, TrackingRHSC, best_feasible_output

from .report import Row

__all__ = ["thesis_rows"]

TOL = 1e-6  # constraint satisfaction along the closed loops
CONVERGED = 1e-4  # |y - r| at the end of a 25-step segment (error decays like ρ^k)


def _segment_ends(r: np.ndarray):
    """Last index of each constant piece of the reference."""
    change = np.flatnonzero(np.any(np.diff(r, axis=0) != 0, axis=1))
    return list(change) + [r.shape[0] - 1]


def _fmt(v) -> str:
    return ", ".join(f"{x:.2g}" for x in np.atleast_1d(v))


def thesis_rows(figdir) -> list[Row]:
    """Run section 4.4's closed loops, write figures 4.3, 4.4, 4.6, 4.7 to ``figdir``; the rows."""
    figdir = Path(figdir)
    rows: list[Row] = []
    siso, mimo = examples.siso(), examples.mimo()

    # -- 4.4.1 SISO --------------------------------------------------------------------------------
    loops = fig_4_3_4_4.run()
    fig_4_3_4_4.make(figdir, loops)
    for name, eq in (("reduced", "(4.23)"), ("augmented", "(4.22)")):
        cl = loops[name]
        n_opt = sum(res.optimal for res in cl.results)
        rows.append(
            Row(
                f"4.4.1 SISO {eq} N=5: QPs solved optimally along the closed loop",
                "persistently feasible (thm 4.1)",
                f"{n_opt}/{cl.steps}",
                n_opt == cl.steps,
            )
        )
    viol = max(cl.constraint_violation(siso.X, siso.U) for cl in loops.values())
    plan_viol = max(res.max_violation for cl in loops.values() for res in cl.results)
    rows.append(
        Row(
            "4.4.1 closed loops: max violation of x∈𝒳, u∈𝒰 / of the QP constraints",
            "0",
            f"{viol:.1g} / {plan_viol:.1g}",
            viol <= TOL and plan_viol <= TOL,
        )
    )
    red = loops["reduced"]
    ends = _segment_ends(red.r)
    errs = [float(np.max(np.abs(red.y[k] - red.r[k]))) for k in ends]
    rows.append(
        Row(
            f"4.4.1 (4.23): |y - r| at k = {', '.join(map(str, ends))} (r = 0.5, -0.5, 0)",
            "→ 0 (thm 4.2)",
            _fmt(errs),
            max(errs) <= CONVERGED,
        )
    )
    dy = float(np.max(np.abs(loops["reduced"].y - loops["augmented"].y)))
    rows.append(
        Row(
            "4.4.1 (4.22) vs (4.23): max |y difference| over the closed loop",
            "virtually identical",
            f"{dy:.1g}",
            dy <= 1e-6,
        )
    )

    # -- 4.4.2 MIMO --------------------------------------------------------------------------------
    loop = fig_4_6_4_7.run()
    fig_4_6_4_7.make(figdir, loop)
    n_opt = sum(res.optimal for res in loop.results)
    rows.append(
        Row(
            "4.4.2 MIMO (4.23) N=10: QPs solved optimally along the closed loop",
            "persistently feasible (thm 4.1)",
            f"{n_opt}/{loop.steps}",
            n_opt == loop.steps,
        )
    )
    viol = loop.constraint_violation(mimo.X, mimo.U)
    plan_viol = max(res.max_violation for res in loop.results)
    rows.append(
        Row(
            "4.4.2 closed loop: max violation of x∈𝒳, u∈𝒰 / of the QP constraints",
            "0",
            f"{viol:.1g} / {plan_viol:.1g}",
            viol <= TOL and plan_viol <= TOL,
        )
    )
    lo, hi = fig_4_6_4_7.INFEASIBLE
    ends = [k for k in _segment_ends(loop.r) if not lo <= k < hi]
    errs = [float(np.max(np.abs(loop.y[k] - loop.r[k]))) for k in ends]
    rows.append(
        Row(
            f"4.4.2 feasible setpoints: max |y - r| at k = {', '.join(map(str, ends))}",
            "→ 0 (thm 4.2)",
            _fmt(errs),
            max(errs) <= CONVERGED,
        )
    )
    r_inf = loop.r[lo]
    T = np.asarray(mimo.design.H)  # the controller's offset weight (default offset_weight="H")
    y_best = best_feasible_output(mimo.design, mimo.X, mimo.U, r_inf, T)
    y_end = loop.y[hi - 1]
    gap = float(np.max(np.abs(y_end - y_best)))
    rows.append(
        Row(
            f"4.4.2 infeasible r = ({_fmt(r_inf)}), k = {lo}..{hi - 1}: "
            f"y({hi - 1}) vs argmin ||T(ỹ-r)||_1 "
            "over 𝒴ˢˢ (LP)",
            "→ best feasible setpoint (thm 4.2)",
            f"y = ({y_end[0]:.5f}, {y_end[1]:.5f}), "
            f"LP ({y_best[0]:.5f}, {y_best[1]:.5f}), |Δ| = {gap:.1g}",
            gap <= CONVERGED and n_opt == loop.steps,
        )
    )
    u_act = float(np.max(loop.u[lo + 5 : hi, 0]))
    rows.append(
        Row(
            f"4.4.2 k = {lo + 5}..{hi - 1}: max u1 (input constraint u1 <= 1)",
            "active",
            f"{u_act:.4f}",
            abs(u_act - 1.0) <= CONVERGED,
        )
    )

    # -- QP sizes: (4.23) vs (4.22) vs (2.27) ------------------------------------------------------
    for ex in (siso, mimo):
        sizes = _qp_sizes(ex)
        s23, s22, s27 = sizes["(4.23)"], sizes["(4.22)"], sizes["(2.27)"]
        smaller = s23.variables < s27.variables and s23.constraints < s27.constraints
        rows.append(
            Row(
                f"{ex.name.split()[0]} N={ex.N}: QP variables/constraints (4.23) | (4.22) | (2.27)",
                "(4.23) smaller than (2.27)",
                f"{s23.variables}/{s23.constraints} | {s22.variables}/{s22.constraints} | "
                f"{s27.variables}/{s27.constraints}",
                smaller,
            )
        )
    med = float(np.median(red.solve_times)) * 1e3
    rows.append(
        Row(
            "4.4.1 (4.23) N=5: median solve time per step (Clarabel, QP built once)",
            "one QP per step (remark 4.2)",
            f"{med:.2f} ms",
            bool(np.isfinite(med)),
        )
    )
    return rows


def _qp_sizes(ex) -> dict:
    """QP sizes of (4.23), (4.22), (2.27) at the example's N ((2.27): Q = R = I, T = 100 I)."""
    n, m = ex.B.shape
    return {
        "(4.23)": TrackingRHSC(ex.design, ex.X, ex.U, ex.N, "reduced").qp_size,
        "(4.22)": TrackingRHSC(ex.design, ex.X, ex.U, ex.N, "augmented").qp_size,
        "(2.27)": TrackingMPC(
            ex.A, ex.B, ex.C, ex.X, ex.U, ex.N, np.eye(n), np.eye(m), 100.0
        ).qp_size,
    }
