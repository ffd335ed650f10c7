"""The HiGHS back ends: highspy (HiGHS's own bindings, a dependency of cvxpy) and scipy's ``linprog``.

highspy runs at feasibility tolerances of 1e-10 and every optimum it returns is certified
(:mod:`._certify`); the one-shot LPs of :func:`~invsets.geometry.lp.max_linear` reuse one HiGHS
instance (creating one costs ~0.15 ms), and :class:`~invsets.geometry.support_oracle.SupportOracle`
keeps warm-started dual-form models built here.  scipy's HiGHS (about 2-5 ms per call) is the
last resort of every chain and is taken as it answers."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog as _scipy_linprog

from ...errors import SolverError
from ...tolerance import HIGHS_FEAS_TOL
from ._certify import _CERT_TOL, _POLISH_PIVOTS, _certified, _lp_certified, _polish
from ._counting import _tick
from ._quiet import silenced
from ._result import LPResult

try:  # HiGHS' own bindings (a dependency of cvxpy); without them scipy's linprog is used
    import highspy as _hs
except ImportError:  # pragma: no cover
    _hs = None

_HIGHSPY_TOL = HIGHS_FEAS_TOL
_banner_done = False


def _new_highs():
    """A silent HiGHS instance (the first one per process prints a banner on C stdout)."""
    global _banner_done
    if not _banner_done:
        h = silenced(1, _hs.Highs)
        _banner_done = True
    else:
        h = _hs.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("presolve", "off")
    h.setOptionValue("threads", 1)
    # tolerances two orders below HiGHS' defaults (1e-7), so that its answers pass the same
    # 1e-9 certificate as cddlib's (see _certified); the LPs here are small and well scaled
    h.setOptionValue("primal_feasibility_tolerance", _HIGHSPY_TOL)
    h.setOptionValue("dual_feasibility_tolerance", _HIGHSPY_TOL)
    return h


def _highspy_dual_model(G, g, h=None):
    """HiGHS model of ``min g . y  s.t.  G^T y = a, y >= 0`` (``a`` set later by the caller).

    With ``h`` given, that instance is cleared and reused (creating one costs ~0.15 ms)."""
    m, d = G.shape
    if h is None:
        h = _new_highs()
    else:
        h.clearModel()
    z = np.zeros(d)
    h.addRows(d, z, z, 0, np.zeros(d, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
    _highspy_add_cols(h, G, g)
    return h


_scratch: list = []  # one reusable HiGHS instance for the one-shot LPs of max_linear


def _highspy_once(a, G, g):
    if not _scratch:
        _scratch.append(_new_highs())
    return _highspy_solve(_highspy_dual_model(G, g, _scratch[0]), a, G, g)


def _highspy_add_cols(h, G, g):
    k, d = G.shape
    if k:
        h.addCols(k, g, np.zeros(k), np.full(k, _hs.kHighsInf), G.size, np.arange(0, G.size, d, dtype=np.int32),
                  np.tile(np.arange(d, dtype=np.int32), k), G.ravel())


def _highspy_solve(h, a, G, g, live=None):
    """Run the dual-form model ``h`` for the objective ``a``; ``(value, x, y)`` if optimal and checked, else None.

    The maximiser of ``max a . x s.t. G x <= g`` is the dual of the equality rows, the model's
    own solution ``y`` the dual certificate; the answer is accepted only if :func:`_certified`
    (to ``_CERT_TOL``) holds.  ``live``: for a model whose other columns are fixed at 0
    (:func:`_highspy_fix_zero`), the mask of its live columns; ``G``, ``g`` are then the live
    rows, and ``y`` is returned on them.
    """
    d = a.shape[0]
    h.changeRowsBounds(d, np.arange(d, dtype=np.int32), a, a)
    ok = _highspy_run(h)
    if not ok and h.getModelStatus() == _hs.HighsModelStatus.kNotset:
        # HiGHS 1.16 sometimes stops with an error before its first iteration when a model
        # whose columns were fixed at 0 (RowLPs' dropped rows) starts from the previous basis;
        # asked once more, it starts afresh and solves (8 of ~90 warm solves of a 238-row 10-D
        # redundancy removal, each otherwise handed on to a cold model and scipy's HiGHS)
        ok = _highspy_run(h)
    _tick("highspy")
    if not ok:
        return None
    sol = h.getSolution()
    x = np.asarray(sol.row_dual, dtype=float)
    y = np.asarray(sol.col_value, dtype=float)
    if live is not None:
        y = y[live]
    val = float(h.getInfo().objective_function_value)
    if _certified(a, G, g, x, y, val, _CERT_TOL):
        return val, x, y
    # HiGHS' row duals (the maximiser) can miss primal feasibility by 1e-8..1e-5 on the
    # near-parallel rows of MPI sets while its basis is right: the vertex of that basis, finished
    # by a few primal simplex pivots, is certified or not on its own
    status = np.asarray(h.getBasis().col_status, dtype=object)
    if live is not None:
        status = status[live]
    basis = np.flatnonzero(status == _hs.HighsBasisStatus.kBasic)
    if basis.size != d:
        return None
    return _polish(a, G, g, basis, _POLISH_PIVOTS * d)


def _highspy_run(h) -> bool:
    """Run the model; whether HiGHS reports an optimum (any solver exception: no)."""
    try:
        h.run()
        return h.getModelStatus() == _hs.HighsModelStatus.kOptimal
    except Exception:  # noqa: BLE001 - any solver failure is settled by the caller's fallback
        return False


def _highspy_fix_zero(h, idx) -> None:
    """Columns ``idx`` of a dual-form model fixed at 0: their rows leave the primal system."""
    idx = np.asarray(idx, dtype=np.int32)
    if idx.size:
        h.changeColsBounds(idx.size, idx, np.zeros(idx.size), np.zeros(idx.size))


def _highspy_set_cost(h, i: int, value: float) -> None:
    """The cost of column ``i`` of a dual-form model (the offset of primal row ``i``)."""
    h.changeColsCost(1, np.array([i], dtype=np.int32), np.array([value]))


def _solve_highspy(c, A_ub, b_ub, A_eq, b_eq):
    """``min c . x`` by HiGHS through highspy (the reusable instance); an optimum only, else None."""
    if not _scratch:
        _scratch.append(_new_highs())
    h = _scratch[0]
    h.clearModel()
    n = c.shape[0]
    inf = _hs.kHighsInf
    h.addVars(n, np.full(n, -inf), np.full(n, inf))
    h.changeColsCost(n, np.arange(n, dtype=np.int32), c)
    A = np.vstack([A_ub, A_eq])
    if A.shape[0]:
        lo = np.concatenate([np.full(A_ub.shape[0], -inf), b_eq])
        hi = np.concatenate([b_ub, b_eq])
        k = A.shape[0]
        h.addRows(k, lo, hi, A.size, np.arange(0, A.size, n, dtype=np.int32), np.tile(np.arange(n, dtype=np.int32), k),
                  A.ravel())
    try:
        h.run()
        ok = h.getModelStatus() == _hs.HighsModelStatus.kOptimal
    except Exception:  # noqa: BLE001 - settled by scipy's HiGHS below
        ok = False
    if not ok:
        return None
    sol = h.getSolution()
    x = np.asarray(sol.col_value, dtype=float)
    w = -np.asarray(sol.row_dual, dtype=float)  # HiGHS: c - A^T row_dual = 0 for free variables
    fun = float(c @ x)
    m = A_ub.shape[0]
    if not _lp_certified(c, A_ub, b_ub, A_eq, b_eq, x, w[:m], w[m:], fun):
        return None
    return LPResult("optimal", x, fun, "highspy")


def _solve_highs(c, A_ub, b_ub, A_eq, b_eq):
    kw = {}
    if A_ub.shape[0]:
        kw.update(A_ub=A_ub, b_ub=b_ub)
    if A_eq.shape[0]:
        kw.update(A_eq=A_eq, b_eq=b_eq)
    res = _scipy_linprog(c, bounds=(None, None), method="highs", **kw)
    if res.status == 2:
        # HiGHS's presolve calls some unbounded LPs "infeasible" (scipy 1.17, HiGHS 1.x: a strip
        # |a x| <= b in R^3 with an unbounded objective along it); an infeasibility verdict is
        # re-checked without presolve, which then tells the two apart
        res = _scipy_linprog(c, bounds=(None, None), method="highs", options={"presolve": False}, **kw)
    if res.status == 0:
        return LPResult("optimal", np.asarray(res.x, dtype=float), float(res.fun), "highs")
    if res.status == 2:
        return LPResult("infeasible", None, np.inf, "highs")
    if res.status == 3:
        return LPResult("unbounded", None, -np.inf, "highs")
    raise SolverError(f"HiGHS failed on an LP with {c.shape[0]} variables: {res.message}")
