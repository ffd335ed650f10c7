"""Rows of the main job's table for chapter 4's closed loops, and figures 4.3, 4.4, 4.6, 4.7.

:func:`thesis_rows` runs the closed loops of sections 4.4.1 (SISO, N = 5,
(4.23) and (4.22)) and 4.4.2 (MIMO, N = 10, (4.23), with an infeasible
reference for k = 50..74), writes the four figures with the functions of the
figure scripts ``figures/fig_4_3_4_4.py`` and ``figures/fig_4_6_4_7.py``,
and compares with what the thesis states: persistent feasibility (theorem
4.1), convergence to feasible setpoints and to the best feasible setpoint
(theorem 4.2), (4.22) and (4.23) "virtually identical" (section 4.4.1), and
the smaller QP of (4.23) compared with the tracking MPC (2.27) (section 4.1).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from invsets import examples, steady_state_sets
from invsets.report import Row

from .mpc import TrackingMPC
from .tracking import TrackingRHSC

__all__ = ["thesis_rows", "best_feasible_output", "figure_script"]

FIGURES = Path(__file__).resolve().parents[1] / "figures"
TOL = 1e-6  # constraint satisfaction along the closed loops
CONVERGED = 1e-4  # |y - r| at the end of a 25-step segment (error decays like ρ^k)


def figure_script(name: str):
    """Import a script of the repository's ``figures/`` folder (e.g. ``"fig_4_3_4_4"``)."""
    path = FIGURES / f"{name}.py"
    if not path.is_file():
        raise FileNotFoundError(
            f"figure script {path} not found: rhsc_linear.thesis needs the repository's "
            "figures/ folder next to the package (an editable install)"
        )
    spec = importlib.util.spec_from_file_location(f"_figures_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def best_feasible_output(design, X, U, r, T) -> np.ndarray:
    """``argmin_{y ∈ 𝒴ˢˢ} ||T (y - r)||_1`` (4.28), an LP over the feasible steady outputs.

    Variables ``(y, t)``: minimise ``Σ t`` subject to ``-t <= T (y - r) <= t``
    and ``y ∈ 𝒴ˢˢ`` (:func:`invsets.steady_state_sets`), solved with HiGHS.
    """
    from scipy.optimize import linprog

    Y = steady_state_sets(design, X, U).Y.minimal()
    m = design.m
    r = np.asarray(r, dtype=float)
    Im = np.eye(m)
    A_ub = np.block([[T, -Im], [-T, -Im], [np.asarray(Y.A), np.zeros((Y.A.shape[0], m))]])
    b_ub = np.concatenate([T @ r, -T @ r, Y.b])
    A_eq = np.hstack([np.asarray(Y.Ae), np.zeros((Y.Ae.shape[0], m))]) if Y.Ae.shape[0] else None
    res = linprog(
        np.concatenate([np.zeros(m), np.ones(m)]),
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=A_eq,
        b_eq=Y.be if A_eq is not None else None,
        bounds=[(None, None)] * (2 * m),
        method="highs",
    )
    if res.status != 0:
        raise RuntimeError(f"best_feasible_output: LP failed ({res.message})")
    return res.x[:m]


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
    f43 = figure_script("fig_4_3_4_4")
    loops = f43.run()
    f43.main(figdir, loops)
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
    f46 = figure_script("fig_4_6_4_7")
    loop = f46.run()
    f46.main(figdir, loop)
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
    lo, hi = f46.INFEASIBLE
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
