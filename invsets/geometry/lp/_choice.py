"""Which back end takes an LP: :func:`solve_lp`, :func:`max_linear`, :func:`max_linear_dual`,
:func:`max_linear_many`.

DAQP first (:mod:`._daqp_backend`); what it does not settle goes to cddlib
(:mod:`._cdd_backend`), or, when the LP is large (:func:`_use_highspy`), to HiGHS through
highspy (:mod:`._highs_backend`); scipy's HiGHS decides whatever is left.  Only certified
optima are accepted on the way (:mod:`._certify`)."""

from __future__ import annotations

import numpy as np

from ...errors import ParameterError
from . import _daqp_backend as _db
from . import _highs_backend as _hb
from ._cdd_backend import _CDD_MAX_ROWS, _cdd_max, _solve_cdd
from ._certify import _feasible
from ._counting import _tick
from ._result import BACKENDS, LPResult

_DEFAULT_BACKEND = "daqp"
# LPs with many variables and rows go to HiGHS through highspy (dual form, see _highspy_solve)
# instead of cddlib: the criss-cross method's cost grows quickly with both (8 variables: 0.25 ms
# at 30 rows, 1.4 ms at 50, 5.5 ms at 100; highspy 0.4-0.6 ms throughout; 6 variables: the
# crossover lies between 50 and 110 rows; measured on sliding-domain LPs, see
# benchmarks/results/invsets.md).  Rows needed for highspy, by number of variables:
# 7 variables: 60 rows, from medians of 11 runs of the sliding domains of benchmarks/invsets.py
# with 7-dimensional LPs (SISO n=6 𝒯 9.4 -> 6.5 ms, MIMO n=5 𝒯 14.6 -> 11.4 ms, SISO n=7 𝒮̄
# 20.9 -> 13.9 ms; Intel Xeon, 2026-12-15); the same change at 8 variables was a wash.
_HIGHSPY_MIN_ROWS = {5: 70, 6: 70, 7: 60}  # and 40 from 8 variables on; cddlib below 5 variables


def _use_highspy(n: int, m: int) -> bool:
    if _hb._hs is None or m == 0:
        return False
    if m > _CDD_MAX_ROWS:
        return True
    return n >= 5 and m >= _HIGHSPY_MIN_ROWS.get(n, 40)


def warm_highspy_preferred(n: int, m: int) -> bool:
    """Whether an iteration should ask :class:`~invsets.geometry.support_oracle.SupportOracle`
    (warm-started highspy models) rather than :func:`max_linear` for an LP in ``n`` variables
    and ``m`` rows: only where DAQP does not take the LP (too many rows, or DAQP missing) and
    cddlib would be slow (:func:`_use_highspy`)."""
    return _use_highspy(n, m) and (not _db.available() or m > _db._DAQP_MAX_ROWS)


def max_linear(a, A_ub, b_ub):
    """Fast path for the redundancy LPs: ``max a @ x  s.t.  A_ub @ x <= b_ub``.

    Returns ``(value, x)`` with ``value = inf`` when unbounded and ``-inf`` when
    infeasible.  Same back end and checks as :func:`solve_lp` with less
    per-call overhead (about 40 us for 30 rows in 6 variables).
    """
    return max_linear_dual(a, A_ub, b_ub)[:2]


def max_linear_dual(a, A_ub, b_ub):
    """:func:`max_linear` that also returns the dual certificate: ``(value, x, y)``.

    ``y >= 0`` with ``A_ub.T @ y = a`` and ``b_ub @ y = value`` (checked to 1e-9) when the answer
    came from cddlib or highspy; ``None`` when it came from scipy's HiGHS (no duals kept) or the
    LP has no optimum.
    """
    out = _db._daqp_max(a, A_ub, b_ub)
    return out if out is not None else _max_linear_dual_after_daqp(a, A_ub, b_ub)


def max_linear_many(C, A_ub, b_ub):
    """:func:`max_linear` for every row of ``C`` over the same rows: ``[(value, x), ...]``.

    The DAQP calls run in one loop and their certificates are checked together
    (:func:`._daqp_backend._daqp_max_many`); an answer DAQP does not settle goes on along
    :func:`max_linear_dual`'s chain, so every value is the one :func:`max_linear` would give."""
    out = []
    for a, res in zip(C, _db._daqp_max_many(C, A_ub, b_ub)):
        if res is None:
            res = _max_linear_dual_after_daqp(a, A_ub, b_ub)
        out.append(res[:2])
    return out


def _max_linear_dual_after_daqp(a, A_ub, b_ub):
    """The chain of :func:`max_linear_dual` once DAQP's answer was refused (cddlib or highspy by
    size, then scipy's HiGHS): for callers that asked DAQP themselves (:class:`RowLPs`)."""
    n = a.shape[0]
    if _use_highspy(n, A_ub.shape[0]):
        out = _hb._highspy_once(a, A_ub, b_ub)
        return out if out is not None else _scipy_max(a, A_ub, b_ub)
    if A_ub.shape[0] > _CDD_MAX_ROWS:
        return _scipy_max(a, A_ub, b_ub)
    out, cdd_point = _cdd_max(a, A_ub, b_ub)
    if out is not None:
        return out
    # cddlib stops when its reduced costs are above -1e-7 (its own zero), which leaves duals of
    # -1e-8 that the certificate rejects; _polish usually finishes the job in a few pivots, and
    # HiGHS at tight tolerances (certified the same way) is asked next.  cddlib's float simplex
    # also occasionally misreports "unbounded" (seen on well-scaled 4-variable LPs); that claim,
    # like every failure, is settled by scipy's HiGHS.
    if _hb._hs is not None and A_ub.shape[0]:
        out = _hb._highspy_once(a, A_ub, b_ub)
        if out is not None:
            return out if cdd_point is None or out[0] >= cdd_point[0] else cdd_point
    return _scipy_max(a, A_ub, b_ub, cdd_point)


def _scipy_max(a, A_ub, b_ub, known=None):
    """``max a @ x`` by scipy's HiGHS in :func:`max_linear_dual`'s convention (no dual: ``y`` is
    None); ``known`` is a feasible ``(value, x, None)`` found before, returned if it is better (or
    HiGHS finds no optimum but no ray)."""
    res = solve_lp(-a, A_ub, b_ub, backend="highs")
    if not res.optimal:
        if known is not None and res.status != "unbounded":
            return known
        return (np.inf, None, None) if res.status == "unbounded" else (-np.inf, None, None)
    if known is not None and known[0] > -res.fun:
        return known
    return -res.fun, res.x, None


def solve_lp(c, A_ub=None, b_ub=None, A_eq=None, b_eq=None, *, backend: str | None = None) -> LPResult:
    """Solve ``min c @ x  s.t.  A_ub @ x <= b_ub, A_eq @ x = b_eq`` (free ``x``).

    Parameters
    ----------
    c : array_like, shape (n,)
    A_ub, b_ub : array_like, shapes (m, n), (m,), optional
    A_eq, b_eq : array_like, shapes (p, n), (p,), optional
    backend : {"daqp", "cdd", "highs"}, optional
        Default ``"daqp"``: DAQP first, then cddlib, then HiGHS (see module docstring).

    Returns
    -------
    LPResult
    """
    backend = backend or _DEFAULT_BACKEND
    if backend not in BACKENDS:
        raise ParameterError(f"unknown LP backend {backend!r}; choose one of {BACKENDS}")
    c = np.asarray(c, dtype=float).ravel()
    n = c.shape[0]
    A_ub = np.zeros((0, n)) if A_ub is None else np.asarray(A_ub, dtype=float).reshape(-1, n)
    b_ub = np.zeros(0) if b_ub is None else np.asarray(b_ub, dtype=float).ravel()
    A_eq = np.zeros((0, n)) if A_eq is None else np.asarray(A_eq, dtype=float).reshape(-1, n)
    b_eq = np.zeros(0) if b_eq is None else np.asarray(b_eq, dtype=float).ravel()
    if A_ub.shape[0] == 0 and A_eq.shape[0] == 0:
        _tick(backend)
        if np.any(c != 0):
            return LPResult("unbounded", None, -np.inf, backend)
        return LPResult("optimal", np.zeros(n), 0.0, backend)
    if backend == "daqp":
        res = _db._solve_daqp(c, A_ub, b_ub, A_eq, b_eq)
        if res is not None:
            return res  # certified optimal
        backend = "cdd"  # no optimum proved (or DAQP claims infeasible/unbounded): the chain decides
    if backend == "cdd" and _use_highspy(n, A_ub.shape[0] + A_eq.shape[0]):
        backend = "cdd-highspy"  # the criss-cross method is slow there (see _use_highspy)
    elif backend == "cdd" and A_ub.shape[0] + A_eq.shape[0] > _CDD_MAX_ROWS:
        backend = "highs"  # criss-cross pivots grow fast with the row count; HiGHS is faster there
    if backend == "cdd":
        try:
            res = _solve_cdd(c, A_ub, b_ub, A_eq, b_eq)
        except (RuntimeError, ValueError):
            res = None
        _tick("cdd")
        if res is not None:
            if res.status == "optimal" and _feasible(res.x, A_ub, b_ub, A_eq, b_eq):
                return res  # certified optimal (_solve_cdd returns None otherwise)
        # cdd failed, returned an unproved "optimum", or claims infeasibility or unboundedness
        # (both occasionally wrong in floating point): HiGHS decides, highspy first
        if res is None and _hb._hs is not None:
            backend = "cdd-highspy"
    if backend == "cdd-highspy":
        # many variables (or cddlib failed): HiGHS through highspy (an optimum is certified);
        # anything else, and any infeasibility or unboundedness verdict, comes from scipy's HiGHS
        res = _hb._solve_highspy(c, A_ub, b_ub, A_eq, b_eq)
        _tick("highspy")
        if res is not None and _feasible(res.x, A_ub, b_ub, A_eq, b_eq):
            return res
    res = _hb._solve_highs(c, A_ub, b_ub, A_eq, b_eq)
    _tick("highs")
    return res


#: refused DAQP answers a :class:`RowLPs` finishes (face LP, crossover) before its record decides
#: whether that is still worth it: on the near-parallel rows of 8-10-D sliding domains the face LP
#: certifies few of them, and a warm HiGHS solve is cheaper than a failed face LP followed by it
_ROWLPS_TRIAL = 3


class RowLPs:
    """``max a . x  s.t.  G x <= g`` over subsets of one system's rows, one row possibly raised:
    the one-at-a-time LPs of a redundancy removal (:mod:`invsets.geometry.minrep`).

    DAQP is asked first (its answers certified).  Where it fails -- on the near-parallel rows of
    an MPI set its answers often miss the certificate -- one dual-form HiGHS model serves every
    query: a row leaves by fixing its column at 0, a raise changes its column's cost, and each
    solve starts from the previous optimal basis, cheaper than a model built per LP.  An answer
    neither certifies goes on along :func:`max_linear_dual`'s chain without DAQP (cddlib or a
    cold highspy model, scipy's HiGHS).

    A refused DAQP answer is finished as the facade finishes it (face LP, crossover) while that
    works on this system: after :data:`_ROWLPS_TRIAL` tries, only if at least a third of them
    were finished.  On the final systems of the 10-D sliding domains of ``benchmarks/invsets.py``
    the face LP finished 0-8 of 10-36 refused answers per model, at about 200 us each, while in
    8 variables it finished all 12 (measured 2026-12-24)."""

    def __init__(self, G, g):
        self.G = np.array(G, dtype=float)  # own, writable copies (DAQP refuses read-only buffers)
        self.g = np.array(g, dtype=float)
        self.live = np.ones(self.G.shape[0], dtype=bool)
        self._h = None
        self._tried = self._finished = 0  # refused DAQP answers given to _daqp_refused, and finished

    def drop(self, i: int) -> None:
        """Row ``i`` leaves the system for the later queries."""
        self.live[i] = False
        if self._h is not None:
            _hb._highspy_fix_zero(self._h, [i])

    def max(self, a, raise_row=None, daqp: bool = True, answer=None):
        """``(value, x, y)`` as :func:`max_linear_dual`, over the live rows with row ``raise_row``
        (a live row, if given) raised by 1; ``y`` holds the live rows' multipliers.
        ``daqp=False``: the caller already had DAQP's answer to this very LP refused.
        ``answer``: DAQP's answer ``(x, y)`` to this very LP (over the live rows), which the
        caller has: it is used as DAQP's (certified, or finished) instead of asking again."""
        live = self.live
        G, g = self.G[live], self.g[live]
        if raise_row is not None:
            g = g.copy()
            g[np.count_nonzero(live[:raise_row])] += 1.0
        if daqp:
            out = _db._daqp_answer(a, G, g) if answer is None else _db._sorted_answer(a, G, g, *answer)
            if out is not None and len(out) == 3:
                return out
            if out is not None and (self._tried < _ROWLPS_TRIAL or 3 * self._finished >= self._tried):
                self._tried += 1
                out = _db._daqp_refused(a, _db._daqp_array(G), _db._daqp_array(g), *out)
                if out is not None:
                    self._finished += 1
                    return out
        # from here on DAQP's answer is refused: the chain goes on without asking it again
        if _hb._hs is None or not _use_highspy(a.shape[0], G.shape[0]):
            return _max_linear_dual_after_daqp(a, G, g)
        if self._h is None:
            self._h = _hb._highspy_dual_model(self.G, self.g)
            _hb._highspy_fix_zero(self._h, np.flatnonzero(~live))
        if raise_row is not None:
            _hb._highspy_set_cost(self._h, raise_row, self.g[raise_row] + 1.0)
        out = _hb._highspy_solve(self._h, a, G, g, live)
        if raise_row is not None:
            _hb._highspy_set_cost(self._h, raise_row, self.g[raise_row])
        return out if out is not None else _max_linear_dual_after_daqp(a, G, g)
