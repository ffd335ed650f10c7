"""The cddlib back end: its criss-cross simplex through pycddlib, in floating point.

About 10-100 us of solver time for the small LPs of the geometry code.  Every optimum is
certified (:mod:`._certify`); any failure -- an exception such as "LP cycling", an undecided
status, an unproved "optimum", an infeasibility or unboundedness claim -- is left to the caller,
which re-solves with HiGHS, so a fast answer is never a wrong one.

cddlib runs its criss-cross method (its default dual simplex corrupts the heap on some LPs, see
``_CDD_SOLVER``).  On degenerate LPs in 7 or more variables the criss-cross method can stall;
cddlib then writes "max number ... of pivots performed by the criss-cross method" to the C
standard error and gives up, and the LP is re-solved by HiGHS.  That line says nothing the
fallback does not handle, so file descriptor 2 points to ``/dev/null`` for the duration of each
float cddlib LP (:func:`_cdd_solve`, :func:`._quiet.silenced`)."""

from __future__ import annotations

import cdd
import numpy as np

from ._certify import _CERT_TOL, _POLISH_PIVOTS, _certified, _feasible, _lp_certified, _polish
from ._counting import _tick
from ._quiet import silenced
from ._result import LPResult

# cddlib's default dual simplex corrupts the heap on some small LPs (pycddlib 3.0.2 with
# Debian's libcdd 094m: "munmap_chunk(): invalid pointer", the process aborts; reproduced on a
# 39x9 LP from a sliding-domain iteration).  The criss-cross method solves the same LPs at the
# same speed without the crash, so it is used throughout.
_CDD_SOLVER = cdd.LPSolverType.CRISS_CROSS
# above this many rows HiGHS beats the criss-cross method (measured: 500 rows x 7 variables,
# criss-cross 18 ms, HiGHS about 4 ms)
_CDD_MAX_ROWS = 150

_CDD_STATUS = {
    cdd.LPStatusType.OPTIMAL: "optimal",
    cdd.LPStatusType.INCONSISTENT: "infeasible",
    cdd.LPStatusType.STRUC_INCONSISTENT: "infeasible",
    cdd.LPStatusType.DUAL_INCONSISTENT: "unbounded",
    cdd.LPStatusType.STRUC_DUAL_INCONSISTENT: "unbounded",
    cdd.LPStatusType.UNBOUNDED: "unbounded",
}


def _cdd_solve(lp) -> None:
    """``cdd.linprog_solve`` by criss-cross with cddlib's C stderr sent to ``/dev/null``."""
    silenced(2, cdd.linprog_solve, lp, solver=_CDD_SOLVER)


def _tableau(obj, A_ub, b_ub):
    """cddlib's ``[b, -A]`` rows of ``A_ub x <= b_ub`` with the objective ``[0, obj]`` as the last
    row, as a numpy array (callers hand it to pycddlib as a list: pycddlib converts Python lists
    several times faster than numpy arrays, and this conversion, not the simplex, dominates for
    small LPs)."""
    rows = np.empty((A_ub.shape[0] + 1, obj.shape[0] + 1))
    rows[:-1, 0] = b_ub
    rows[:-1, 1:] = -A_ub
    rows[-1, 0] = 0.0
    rows[-1, 1:] = obj
    return rows


def _solve_cdd(c, A_ub, b_ub, A_eq, b_eq):
    n = c.shape[0]
    rows = _tableau(c, A_ub, b_ub)
    if A_eq.shape[0]:
        m = A_ub.shape[0]
        arr = np.vstack([rows[:-1], np.hstack([b_eq[:, None], -A_eq])]).tolist()
        mat = cdd.matrix_from_array(
            arr,
            rep_type=cdd.RepType.INEQUALITY,
            lin_set=range(m, m + A_eq.shape[0]),
            obj_type=cdd.LPObjType.MIN,
            obj_func=rows[-1].tolist(),
        )
        lp = cdd.linprog_from_matrix(mat)
    else:
        lp = cdd.linprog_from_array(rows.tolist(), obj_type=cdd.LPObjType.MIN)
    _cdd_solve(lp)
    status = _CDD_STATUS.get(lp.status)
    if status == "optimal":
        x = np.array(lp.primal_solution, dtype=float)
        if x.shape != (n,):
            return None
        fun = float(lp.obj_value)
        # cddlib's duals of a min LP are <= 0 on the rows "b - A x >= 0": u = -dual (free on equalities)
        m = A_ub.shape[0]
        w = -_cdd_dual(lp, m + A_eq.shape[0])
        if not _lp_certified(c, A_ub, b_ub, A_eq, b_eq, x, w[:m], w[m:], fun):
            return None  # feasible perhaps, optimal unproved: HiGHS decides
        return LPResult("optimal", x, fun, "cdd")
    if status == "unbounded":
        return LPResult("unbounded", None, -np.inf, "cdd")
    if status == "infeasible":
        return LPResult("infeasible", None, np.inf, "cdd")
    return None


def _cdd_basis(lp, m):
    """cddlib's final basis: ``(row, multiplier)`` pairs of its dual solution (empty on failure)."""
    try:
        return [(int(i), float(v)) for i, v in lp.dual_solution if 0 <= i < m]
    except (TypeError, ValueError):
        return []


def _cdd_dual(lp, m):
    """cddlib's dual solution of a ``max`` LP with ``m`` rows as a vector (zeros where non-basic)."""
    y = np.zeros(m)
    try:
        for i, v in lp.dual_solution:
            if 0 <= i < m:
                y[i] = v
    except (TypeError, ValueError):
        return np.full(m, np.nan)
    return y


def _cdd_max(a, A_ub, b_ub):
    """``max a @ x  s.t.  A_ub @ x <= b_ub`` by cddlib: ``(answer, point)``.

    ``answer`` is a certified ``(value, x, y)`` (directly, or after :func:`._certify._polish`)
    or None; ``point`` is cddlib's ``(value, x, None)`` when it is feasible but its optimality
    unproved (the caller keeps the better of it and HiGHS's answer), else None."""
    n = a.shape[0]
    rows = _tableau(a, A_ub, b_ub)
    try:
        lp = cdd.linprog_from_array(rows.tolist(), obj_type=cdd.LPObjType.MAX)
        _cdd_solve(lp)
        status = _CDD_STATUS.get(lp.status)
    except (RuntimeError, ValueError):
        status = None
    _tick("cdd")
    if status != "optimal":
        return None, None
    x = np.array(lp.primal_solution)
    val = float(lp.obj_value)
    y = _cdd_dual(lp, A_ub.shape[0])
    if _certified(a, A_ub, b_ub, x, y, val, _CERT_TOL):
        return (val, x, y), None
    basis = [i for i, _ in _cdd_basis(lp, A_ub.shape[0])]
    out = _polish(a, A_ub, b_ub, basis, _POLISH_PIVOTS * n)
    if out is not None:
        return out, None
    if x.shape == (n,) and _feasible(x, A_ub, b_ub, A_ub[:0], b_ub[:0]):
        return None, (float(a @ x), x, None)  # feasible, optimality unproved
    return None, None
