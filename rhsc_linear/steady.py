"""The best feasible setpoint of a tracking controller (thesis (4.28)).

For a reference ``r`` that is not a feasible steady output, the closed loop of (4.23)
converges to the output that minimises the offset cost over the feasible steady outputs
(theorem 4.2); :func:`best_feasible_output` computes it by an LP.
"""

from __future__ import annotations

import numpy as np

from invsets import steady_state_sets

__all__ = ["best_feasible_output"]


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
