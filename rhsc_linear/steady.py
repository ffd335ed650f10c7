"""The best feasible setpoint of a tracking controller (thesis (4.28)).

For a reference ``r`` that is not a feasible steady output, the closed loop of (4.23)
converges to the output that minimises the offset cost over the feasible steady outputs
(theorem 4.2); :func:`best_feasible_output` computes it by an LP.
"""

from __future__ import annotations

import numpy as np

from invsets import steady_state_sets
from invsets.errors import SolverError
from rhsc_core import validate as V

__all__ = ["best_feasible_output"]


def best_feasible_output(design, X, U, r, T) -> np.ndarray:
    """``argmin_{y ∈ 𝒴ˢˢ} ||T (y - r)||_1`` (4.28), an LP over the feasible steady outputs.

    Variables ``(y, t)``: minimise ``Σ t`` subject to ``-t <= T (y - r) <= t``
    and ``y ∈ 𝒴ˢˢ`` (:func:`invsets.steady_state_sets`), solved with HiGHS.
    """
    from scipy.optimize import linprog

    Y = steady_state_sets(design, X, U).Y.minimal()
    m = design.m
    T = V.matrix("T", T, (m, m))
    c = T @ V.vector("r", r, m)
    # |(T y)_j - c_j| is affine in y over 𝒴ˢˢ when c_j is outside the range of (T y)_j there:
    # moving c_j to within a margin of that range changes the objective by a constant only (the
    # same argument as TrackingRHSC's), and keeps the LP data finite and of the order of 𝒴ˢˢ
    hi = np.array([Y.support(t) for t in T])
    lo = np.array([-Y.support(-t) for t in T])
    w = np.maximum(hi - lo, 1e-9 * np.maximum(1.0, np.maximum(np.abs(lo), np.abs(hi))))
    c = np.clip(c, lo - w, hi + w)
    Im = np.eye(m)
    A_ub = np.block([[T, -Im], [-T, -Im], [np.asarray(Y.A), np.zeros((Y.A.shape[0], m))]])
    b_ub = np.concatenate([c, -c, Y.b])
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
        raise SolverError(f"best_feasible_output: the LP of (4.28) failed ({res.message})")
    return res.x[:m]
