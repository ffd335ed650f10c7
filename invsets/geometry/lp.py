"""One internal facade for the many small linear programs of the geometry code.

Redundancy removal, emptiness, containment, support functions and the
Chebyshev centre all reduce to LPs with a handful of variables.  Their cost is
dominated by per-call overhead, so the back end matters:

* ``"daqp"`` (default): DAQP, a dual active-set solver for small dense problems (MIT licence,
  a dependency): 30-90 us per LP of 12-100 rows in 2-8 variables from Python, certificate
  included, against 140-1700 us for the cddlib/highspy path (1.2x at 2 variables, 4x at 6,
  15x at 8; one process, load average ~5, 2026-12-17).  Only an optimum
  certified from both sides (:func:`_certified`, with DAQP's multipliers as the dual
  certificate) is accepted; anything else -- an infeasibility or unboundedness verdict, cycling,
  the iteration limit, a certificate that fails -- goes on to cddlib, as below.
* ``"cdd"``: cddlib's criss-cross simplex through pycddlib, about 10-100 us of solver time
  for these sizes.  Its answer is checked (an optimum is certified from both
  sides, :func:`_lp_certified`) and any failure -- an exception such as "LP cycling", an undecided
  status, an infeasible "optimum", an infeasibility or unboundedness claim --
  is re-solved with HiGHS, so a fast answer is never a wrong one.
* ``"highs"``: scipy's HiGHS, about 2-5 ms per call on this machine class.

LPs that DAQP does not settle go to cddlib, or, when they are large (see :func:`_use_highspy`),
to HiGHS through ``highspy``,
at feasibility tolerances of 1e-10.  :func:`max_linear` / :func:`max_linear_dual`,
the support-function LPs of redundancy removal and of the invariant-set
iterations, certify every optimum from both sides to 1e-9 (:func:`_certified`);
a cddlib basis that misses the certificate by a small negative dual is finished
by a few primal simplex pivots (:func:`_polish`), then highspy, then scipy's
HiGHS decide.  :func:`solve_lp` certifies the optima of cddlib and highspy the
same way (with the equality rows' multipliers free); scipy's HiGHS, the last
resort, is taken as it answers.

cddlib runs its criss-cross method (its default dual simplex corrupts the heap on
some LPs, see ``_CDD_SOLVER``).  On degenerate LPs in 7 or more variables the
criss-cross method can stall; cddlib then writes "max number ... of pivots
performed by the criss-cross method" to the C standard error and gives up, and
the LP is re-solved by HiGHS: the answer is HiGHS's, the cost the wasted pivots
(see ``benchmarks/results/invsets.md`` for n >= 7).  That line says nothing the
fallback does not handle, so file descriptor 2 points to ``/dev/null`` for the
duration of each float cddlib LP (:func:`_cdd_solve`, under a microsecond per
call).  Caveat: another thread writing to file descriptor 2 at that moment
loses its output.

All problems are ``minimize c @ x`` subject to ``A_ub @ x <= b_ub`` and
``A_eq @ x = b_eq`` with free variables.  :func:`count_lps` counts calls, which
the benchmarks report.
"""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass

import cdd
import numpy as np
from scipy.optimize import linprog as _scipy_linprog

from ..errors import ParameterError, SolverError
from ..tolerance import DAQP_PRIMAL_TOL, HIGHS_FEAS_TOL, LP_CERT_REL

try:  # HiGHS' own bindings (a dependency of cvxpy); without them scipy's linprog is used
    import highspy as _hs
except ImportError:  # pragma: no cover
    _hs = None

try:  # DAQP: a dual active-set solver for small dense LPs/QPs (a dependency; see _daqp_max)
    import daqp as _daqp
except ImportError:  # pragma: no cover
    _daqp = None

__all__ = ["LPResult", "solve_lp", "max_linear", "max_linear_dual", "count_lps", "BACKENDS"]

BACKENDS = ("daqp", "cdd", "highs")
# cddlib's default dual simplex corrupts the heap on some small LPs (pycddlib 3.0.2 with
# Debian's libcdd 094m: "munmap_chunk(): invalid pointer", the process aborts; reproduced on a
# 39x9 LP from a sliding-domain iteration).  The criss-cross method solves the same LPs at the
# same speed without the crash, so it is used throughout.
_CDD_SOLVER = cdd.LPSolverType.CRISS_CROSS
# above this many rows HiGHS beats the criss-cross method (measured: 500 rows x 7 variables,
# criss-cross 18 ms, HiGHS about 4 ms)
_CDD_MAX_ROWS = 150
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
    if _hs is None or m == 0:
        return False
    if m > _CDD_MAX_ROWS:
        return True
    return n >= 5 and m >= _HIGHSPY_MIN_ROWS.get(n, 40)


# DAQP is tried first for LPs up to this many rows (a 200-row LP in 6 variables: 0.1 ms, against
# 1.3 ms for the highspy path; 2000 rows in 4-6 variables: 1.1-1.6 ms against 7.5-14 ms, the
# Chebyshev and box LPs of minimal() on the 2000-row benchmark rows); the cap keeps its dense
# active-set work off the very large LPs of projections, where HiGHS's simplex is the safer
# choice.  Every DAQP answer is certified, and anything unproved goes to the next back end.
_DAQP_MAX_ROWS = 4000
# DAQP's settings for LPs.  primal_tol: a row violated by less counts as satisfied, so it must
# sit below the 1e-9 certificate (_certified); iter_limit: a degenerate LP that cycles stops
# early and goes to the next back end instead of spending DAQP's default 10 000 iterations.
_DAQP_LP_SETTINGS = {"primal_tol": DAQP_PRIMAL_TOL, "iter_limit": 2000}
_DAQP_INF = 1e30  # DAQP reads bounds at or beyond +-1e30 as absent


def _daqp_lp(c, A, bu, bl, sense):
    """``min c . x  s.t.  bl <= A x <= bu`` by DAQP: ``(x, lam)`` when it reports an optimum, else None.

    ``lam`` are DAQP's multipliers (``c + A^T lam = 0``; positive on rows at their upper bound,
    negative at the lower, free on equalities).  The caller certifies the answer."""
    if _daqp is None:
        return None
    try:
        x, _, flag, info = _daqp.solve(None, c, A, bu, bl, sense, **_DAQP_LP_SETTINGS)
    except Exception:  # noqa: BLE001 - any failure is settled by the caller's next back end
        return None
    _tick("daqp")
    if flag != 1:  # 1: optimal; -1 infeasible, -3 unbounded, -2/-4 cycling/iteration limit: unproved
        return None
    x = np.asarray(x, dtype=float)
    lam = np.asarray(info["lam"], dtype=float)
    if x.shape != c.shape or lam.shape != (A.shape[0],):
        return None
    return x, lam


def _daqp_max(a, G, g):
    """``max a . x  s.t.  G x <= g`` by DAQP, certified (:func:`_certified`): ``(value, x, y)`` or None."""
    m = G.shape[0]
    if _daqp is None or m == 0 or m > _DAQP_MAX_ROWS:
        return None
    G = np.ascontiguousarray(G, dtype=float)
    g = np.ascontiguousarray(g, dtype=float)
    out = _daqp_lp(np.ascontiguousarray(-a, dtype=float), G, g, np.full(m, -_DAQP_INF),
                   np.zeros(m, dtype=np.int32))
    if out is None:
        return None
    x, y = out
    val = float(a @ x)
    return (val, x, y) if _certified(a, G, g, x, y, val, _CERT_TOL) else None


def _solve_daqp(c, A_ub, b_ub, A_eq, b_eq):
    """:func:`solve_lp` by DAQP: a certified optimum (:func:`_lp_certified`) or None."""
    m, p = A_ub.shape[0], A_eq.shape[0]
    if _daqp is None or m + p == 0 or m + p > _DAQP_MAX_ROWS:
        return None
    A = np.ascontiguousarray(np.vstack([A_ub, A_eq]) if p else A_ub, dtype=float)
    bu = np.concatenate([b_ub, b_eq]).astype(float)
    bl = np.concatenate([np.full(m, -_DAQP_INF), b_eq]).astype(float)
    sense = np.concatenate([np.zeros(m, dtype=np.int32), np.full(p, 5, dtype=np.int32)])
    out = _daqp_lp(np.ascontiguousarray(c, dtype=float), A, bu, bl, sense)
    if out is None:
        return None
    x, lam = out
    fun = float(c @ x)
    if not _lp_certified(c, A_ub, b_ub, A_eq, b_eq, x, lam[:m], lam[m:], fun):
        return None
    return LPResult("optimal", x, fun, "daqp")


def warm_highspy_preferred(n: int, m: int) -> bool:
    """Whether an iteration should ask :class:`~invsets.geometry.support_oracle.SupportOracle`
    (warm-started highspy models) rather than :func:`max_linear` for an LP in ``n`` variables
    and ``m`` rows: only where DAQP does not take the LP (too many rows, or DAQP missing) and
    cddlib would be slow (:func:`_use_highspy`)."""
    return _use_highspy(n, m) and (_daqp is None or m > _DAQP_MAX_ROWS)


_devnull_fd: list = []  # one descriptor on os.devnull, opened on first use


def _cdd_solve(lp) -> None:
    """``cdd.linprog_solve`` by criss-cross with cddlib's C stderr sent to ``/dev/null``.

    cddlib reports a stalled criss-cross run ("max number ... of pivots performed") with a
    line on the C standard error before it returns an undecided status; the callers re-solve
    such LPs with HiGHS, so the line is noise.  Where file descriptor 2 cannot be redirected
    (closed, or no ``/dev/null``) the LP runs unchanged."""
    try:
        if not _devnull_fd:
            _devnull_fd.append(os.open(os.devnull, os.O_WRONLY))
        saved = os.dup(2)
    except OSError:
        cdd.linprog_solve(lp, solver=_CDD_SOLVER)
        return
    try:
        if sys.stderr is not None:
            sys.stderr.flush()
        os.dup2(_devnull_fd[0], 2)
        cdd.linprog_solve(lp, solver=_CDD_SOLVER)
    finally:
        os.dup2(saved, 2)
        os.close(saved)


_banner_done = False


def _new_highs():
    """A silent HiGHS instance (the first one per process prints a banner on C stdout)."""
    global _banner_done
    if not _banner_done:
        try:
            sys.stdout.flush()
            saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
        except OSError:  # pragma: no cover - no file descriptor 1: let it print
            h = _hs.Highs()
        else:
            try:
                os.dup2(null, 1)
                h = _hs.Highs()
            finally:
                os.dup2(saved, 1)
                os.close(saved)
                os.close(null)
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


_HIGHSPY_TOL = HIGHS_FEAS_TOL
_CERT_TOL = LP_CERT_REL  # every accepted LP optimum is certified to this (_certified)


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


def _highspy_solve(h, a, G, g):
    """Run the dual-form model ``h`` for the objective ``a``; ``(value, x, y)`` if optimal and checked, else None.

    The maximiser of ``max a . x s.t. G x <= g`` is the dual of the equality rows, the model's
    own solution ``y`` the dual certificate; the answer is accepted only if :func:`_certified`
    (to ``_CERT_TOL``) holds.
    """
    d = a.shape[0]
    h.changeRowsBounds(d, np.arange(d, dtype=np.int32), a, a)
    try:
        h.run()
        ok = h.getModelStatus() == _hs.HighsModelStatus.kOptimal
    except Exception:  # noqa: BLE001 - any solver failure is settled by the caller's fallback
        ok = False
    _tick("highspy")
    if not ok:
        return None
    sol = h.getSolution()
    x = np.asarray(sol.row_dual, dtype=float)
    y = np.asarray(sol.col_value, dtype=float)
    val = float(h.getInfo().objective_function_value)
    return (val, x, y) if _certified(a, G, g, x, y, val, _CERT_TOL) else None


@dataclass(frozen=True)
class LPResult:
    """Outcome of one LP.

    Attributes
    ----------
    status : str
        ``"optimal"``, ``"infeasible"`` or ``"unbounded"``.
    x : numpy.ndarray or None
        A minimiser when ``status == "optimal"``.
    fun : float
        Optimal value (``+inf`` if infeasible, ``-inf`` if unbounded).
    backend : str
        The back end whose answer was accepted.
    """

    status: str
    x: np.ndarray | None
    fun: float
    backend: str

    @property
    def optimal(self) -> bool:
        return self.status == "optimal"


class _Counter:
    def __init__(self) -> None:
        self.total = 0
        # highspy: HiGHS via its own bindings
        self.by_backend = {b: 0 for b in (*BACKENDS, "highspy")}


_COUNTERS: list[_Counter] = []


@contextlib.contextmanager
def count_lps():
    """Context manager counting the LPs solved inside it.

    >>> from invsets.geometry.lp import count_lps, solve_lp
    >>> import numpy as np
    >>> with count_lps() as c:
    ...     r = solve_lp(np.array([1.0]), np.array([[-1.0]]), np.array([2.0]))
    >>> c.total, r.status, float(r.fun)
    (1, 'optimal', -2.0)
    """
    counter = _Counter()
    _COUNTERS.append(counter)
    try:
        yield counter
    finally:
        _COUNTERS.remove(counter)


def _tick(backend: str) -> None:
    for c in _COUNTERS:
        c.total += 1
        c.by_backend[backend] += 1


_CDD_STATUS = {
    cdd.LPStatusType.OPTIMAL: "optimal",
    cdd.LPStatusType.INCONSISTENT: "infeasible",
    cdd.LPStatusType.STRUC_INCONSISTENT: "infeasible",
    cdd.LPStatusType.DUAL_INCONSISTENT: "unbounded",
    cdd.LPStatusType.STRUC_DUAL_INCONSISTENT: "unbounded",
    cdd.LPStatusType.UNBOUNDED: "unbounded",
}


def _solve_cdd(c, A_ub, b_ub, A_eq, b_eq):
    # pycddlib converts Python lists several times faster than numpy arrays,
    # and this conversion, not the simplex, dominates for small LPs.
    n = c.shape[0]
    rows = np.empty((A_ub.shape[0] + 1, n + 1))
    rows[:-1, 0] = b_ub
    rows[:-1, 1:] = -A_ub
    rows[-1, 0] = 0.0
    rows[-1, 1:] = c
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


def _feasible(x, A_ub, b_ub, A_eq, b_eq) -> bool:
    """Primal feasibility of an LP answer, to 1e-9 relative to the data's scale."""
    xs = 1.0 + float(np.abs(x).max(initial=0.0))
    if A_ub.shape[0]:
        r = A_ub @ x - b_ub
        if r.max() > 1e-9 * xs * (1.0 + float(np.abs(b_ub).max())):
            return False
    if A_eq.shape[0]:
        r = np.abs(A_eq @ x - b_eq)
        if r.max() > 1e-9 * xs * (1.0 + float(np.abs(b_eq).max())):
            return False
    return True


def _certified(a, G, g, x, y, val, tol) -> bool:
    """``val = max {a . x : G x <= g}``, proved from both sides to ``tol`` (relative).

    A feasible ``x`` with ``a . x = val`` only bounds the maximum from below; ``y >= 0`` with
    ``G^T y = a`` bounds it from above by ``g . y`` (LP duality), so ``g . y = val`` closes the
    gap.  The residual of ``G^T y = a`` is measured against ``a`` alone, not scaled by ``|y|``: a
    huge ``y`` with a proportionally large residual proves nothing.  Both back ends have been
    seen to return a feasible, non-optimal point reported as optimal (cddlib's criss-cross method
    in 9 variables; HiGHS on an ill-conditioned 2-D LP), which made redundancy removal drop a
    facet.  Every comparison is written so that a NaN anywhere fails it.
    """
    m, d = G.shape
    if x.shape != (d,) or y.shape != (m,):
        return False
    tv = tol * (1.0 + abs(val))
    if not abs(float(a @ x) - val) <= tv or not abs(float(g @ y) - val) <= tv:
        return False
    if m == 0:
        return bool(np.all(a == 0))
    if not float((G @ x - g).max()) <= tol * (1.0 + float(np.abs(g).max())):
        return False
    if not float(y.min()) >= -tol:
        return False
    return bool(float(np.abs(y @ G - a).max()) <= tol * (1.0 + float(np.abs(a).max())))


def _polish(a, G, g, basis, max_pivots):
    """Finish a nearly optimal simplex basis of ``max a . x s.t. G x <= g`` with a few pivots.

    cddlib stops as soon as its reduced costs exceed -1e-7 (its floating-point zero), so it can
    return a vertex whose dual ``y`` has entries around -1e-8: the value is then slightly below
    the optimum, or right, but not proved (:func:`_certified` rejects it).  From that basis
    (``basis``: the ``d`` active rows) this runs the primal simplex method -- leave the active row
    with the most negative multiplier, move along the edge to the first row that blocks -- until
    every multiplier is ``>= -1e-13`` or ``max_pivots`` pivots are spent.  Returns ``(val, x, y)``
    when the final vertex passes :func:`_certified`, else None (the caller's fallback decides).
    """
    m, d = G.shape
    B = [int(i) for i in basis]
    if len(B) != d or len(set(B)) != d:
        return None
    try:
        Binv = np.linalg.inv(G[B])
    except np.linalg.LinAlgError:
        return None
    for _ in range(max_pivots + 1):
        yB = a @ Binv
        i = int(yB.argmin())
        if yB[i] >= -1e-13:
            x = Binv @ g[B]
            y = np.zeros(m)
            y[B] = np.maximum(yB, 0.0)
            val = float(a @ x)
            return (val, x, y) if _certified(a, G, g, x, y, val, _CERT_TOL) else None
        x = Binv @ g[B]
        e = -Binv[:, i]  # G_B e = -e_i: row B[i] becomes slack, the others stay active
        Ge = G @ e
        Ge[B] = 0.0
        up = np.flatnonzero(Ge > 1e-12)
        if up.size == 0:
            return None  # unbounded along e: not this routine's business
        t = np.maximum(g[up] - G[up] @ x, 0.0) / Ge[up]
        k = int(up[t.argmin()])
        # row i of G_B becomes G_k: rank-one update of the inverse (Sherman-Morrison)
        u = G[k] - G[B[i]]
        col = Binv[:, i]
        den = 1.0 + u @ col
        if abs(den) < 1e-10:
            return None
        Binv = Binv - np.outer(col, u @ Binv) / den
        B[i] = k
    return None


def _lp_certified(c, A_ub, b_ub, A_eq, b_eq, x, u, v, fun, tol=_CERT_TOL) -> bool:
    """``fun = min {c . x : A_ub x <= b_ub, A_eq x = b_eq}`` proved by :func:`_certified`: ``u >= 0``
    and ``v`` with ``A_ub^T u + A_eq^T v = -c`` and ``-b_ub . u - b_eq . v = fun`` (each equality is
    taken as two inequalities, with the positive and negative parts of ``v``)."""
    if u.shape != b_ub.shape or v.shape != b_eq.shape:
        return False
    if b_eq.size:
        G = np.vstack([A_ub, A_eq, -A_eq])
        g = np.concatenate([b_ub, b_eq, -b_eq])
        y = np.concatenate([u, np.maximum(v, 0.0), np.maximum(-v, 0.0)])
    else:
        G, g, y = A_ub, b_ub, u
    return _certified(-c, G, g, x, y, -fun, tol)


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
    n = a.shape[0]
    out = _daqp_max(a, A_ub, b_ub)
    if out is not None:
        return out
    if _use_highspy(n, A_ub.shape[0]):
        out = _highspy_once(a, A_ub, b_ub)
        return out if out is not None else _scipy_max(a, A_ub, b_ub)
    if A_ub.shape[0] > _CDD_MAX_ROWS:
        return _scipy_max(a, A_ub, b_ub)
    rows = np.empty((A_ub.shape[0] + 1, n + 1))
    rows[:-1, 0] = b_ub
    rows[:-1, 1:] = -A_ub
    rows[-1, 0] = 0.0
    rows[-1, 1:] = a
    try:
        lp = cdd.linprog_from_array(rows.tolist(), obj_type=cdd.LPObjType.MAX)
        _cdd_solve(lp)
        status = _CDD_STATUS.get(lp.status)
    except (RuntimeError, ValueError):
        status = None
    _tick("cdd")
    cdd_point = None
    if status == "optimal":
        x = np.array(lp.primal_solution)
        val = float(lp.obj_value)
        y = _cdd_dual(lp, A_ub.shape[0])
        if _certified(a, A_ub, b_ub, x, y, val, _CERT_TOL):
            return val, x, y
        basis = [i for i, _ in _cdd_basis(lp, A_ub.shape[0])]
        out = _polish(a, A_ub, b_ub, basis, 2 * n)
        if out is not None:
            return out
        if x.shape == (n,) and _feasible(x, A_ub, b_ub, A_ub[:0], b_ub[:0]):
            cdd_point = (float(a @ x), x, None)  # feasible, optimality unproved: keep the better of the two
    # cddlib stops when its reduced costs are above -1e-7 (its own zero), which leaves duals of
    # -1e-8 that the certificate rejects; _polish usually finishes the job in a few pivots, and
    # HiGHS at tight tolerances (certified the same way) is asked next.  cddlib's float simplex
    # also occasionally misreports "unbounded" (seen on well-scaled 4-variable LPs); that claim,
    # like every failure, is settled by scipy's HiGHS.
    if _hs is not None and A_ub.shape[0]:
        out = _highspy_once(a, A_ub, b_ub)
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
        res = _solve_daqp(c, A_ub, b_ub, A_eq, b_eq)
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
        if res is None and _hs is not None:
            backend = "cdd-highspy"
    if backend == "cdd-highspy":
        # many variables (or cddlib failed): HiGHS through highspy (an optimum is certified);
        # anything else, and any infeasibility or unboundedness verdict, comes from scipy's HiGHS
        res = _solve_highspy(c, A_ub, b_ub, A_eq, b_eq)
        _tick("highspy")
        if res is not None and _feasible(res.x, A_ub, b_ub, A_eq, b_eq):
            return res
    res = _solve_highs(c, A_ub, b_ub, A_eq, b_eq)
    _tick("highs")
    return res
