"""The DAQP back end: a dual active-set solver for small dense LPs (MIT licence, a dependency).

30-90 us per LP of 12-100 rows in 2-8 variables from Python, certificate included.  Only an
optimum certified from both sides (DAQP's multipliers as the dual certificate) is returned;
anything else -- an infeasibility or unboundedness verdict, cycling, the iteration limit, a
certificate that fails -- returns None, and the caller's next back end decides."""

from __future__ import annotations

import numpy as np

from ...tolerance import DAQP_PRIMAL_TOL
from ._certify import _CERT_TOL, _POLISH_PIVOTS, _certified, _certified_rows, _crossover, _lp_certified, _min, _polish
from ._counting import _tick
from ._result import LPResult

try:  # DAQP: a dual active-set solver for small dense LPs/QPs (a dependency; see _daqp_max)
    import daqp as _daqp
except ImportError:  # pragma: no cover
    _daqp = None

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
_DAQP_EQUALITY = 5  # DAQP's sense of an equality row: ACTIVE (1) | IMMUTABLE (4)


def _daqp_array(x):
    """``x`` as DAQP takes it: C-contiguous, float, *writable* -- DAQP's Cython interface refuses a
    read-only buffer (a Polytope's arrays are read-only) with a ValueError, which would send a
    perfectly good LP to the slower back ends.  Copies only when needed."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous and x.flags.writeable:
        return x  # the usual case, checked without np.require's ~5 us
    return np.array(x, dtype=float, order="C")


def available() -> bool:
    """Whether DAQP can be imported (it is a dependency; tests switch it off)."""
    return _daqp is not None


def _daqp_lp(c, A, bu, bl, sense, settings=None):
    """``min c . x  s.t.  bl <= A x <= bu`` by DAQP: ``(x, lam)`` when it reports an optimum, else None.

    ``lam`` are DAQP's multipliers (``c + A^T lam = 0``; positive on rows at their upper bound,
    negative at the lower, free on equalities).  The caller certifies the answer.  ``settings``:
    DAQP's settings, :data:`_DAQP_LP_SETTINGS` by default."""
    if _daqp is None:
        return None
    try:
        x, _, flag, info = _daqp.solve(None, c, A, bu, bl, sense, **(settings or _DAQP_LP_SETTINGS))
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
    out = _daqp_answer(a, G, g)
    if out is None or len(out) == 3:
        return out
    return _daqp_refused(a, _daqp_array(G), _daqp_array(g), *out)


def _daqp_answer(a, G, g):
    """DAQP's answer to ``max a . x  s.t.  G x <= g``: ``(value, x, y)`` when it is certified,
    ``(x, y)`` when it is not (for :func:`_daqp_refused`), None when DAQP has no optimum."""
    m = G.shape[0]
    if _daqp is None or m == 0 or m > _DAQP_MAX_ROWS:
        return None
    G = _daqp_array(G)
    g = _daqp_array(g)
    lower, sense = _one_sided(m)
    out = _daqp_lp(_daqp_array(-a), G, g, lower, sense)
    return None if out is None else _sorted_answer(a, G, g, *out)


def _sorted_answer(a, G, g, x, y):
    """A DAQP answer ``(x, y)`` to ``max a . x  s.t.  G x <= g`` in :func:`_daqp_answer`'s form."""
    val = float(a @ x)
    if _certified(a, G, g, x, y, val, _CERT_TOL):
        return val, x, y
    return x, y


def _daqp_refused(a, G, g, x, y):
    """What :func:`_daqp_max` makes of a DAQP answer ``(x, y)`` that failed the certificate.

    DAQP's proximal iterations stopped inside an optimal face (fewer than ``d`` active rows, a
    multiplier residual of 1e-7..1e-6).  First the face LP (:func:`_face_lp`, one more DAQP call);
    where that does not certify, in :data:`_CROSSOVER_DIMS` variables, a vertex basis from DAQP's
    point and a few primal simplex pivots (:func:`~invsets.geometry.lp._certify._crossover`)."""
    d = a.shape[0]
    out = _face_lp(a, G, g, y) if _FACE_DIMS[0] <= d <= _FACE_DIMS[1] else None
    if out is not None or not crossover_applies(d):
        return out
    vertex = _crossover(a, G, g, x, np.flatnonzero(y > 0.0))
    return None if vertex is None else _polish(a, G, g, vertex[0], _POLISH_PIVOTS * a.shape[0], vertex[1])


#: rounds of the face LP (each restricts to the rows with positive multipliers of the last one)
_FACE_ROUNDS = 2
#: variables in which the face LP is tried: A/B on the benchmark's sliding domains (one process,
#: 2026-12-24) 0.63-0.80x of the time on the rows with 5-7 variables, within +-5 % on the 8-10
#: variable rows (where it certifies a third of the answers and the rest go on to highspy)
_FACE_DIMS = (2, 10)


def _face_lp(a, G, g, y):
    """The optimum of ``max a . x s.t. G x <= g`` on the face where DAQP's uncertified answer
    stopped: the rows ``I`` with positive multipliers ``y`` (fewer than ``d``) held as equalities
    and the objective projected onto the face, ``p = a - G_I^T w`` (``G_I G_I^T w = G_I a``), scaled
    to unit length, so that it is no longer nearly parallel to a row.  DAQP's multipliers
    ``lam`` of that LP (``p = |p| G^T lam``) give ``a = G^T (|p| lam) + G_I^T w``: a dual certificate
    of the original LP when it is non-negative.  Where it is not (the optimum lies off that face)
    the rows with positive multipliers form the next face, up to :data:`_FACE_ROUNDS` times.
    Returns ``(value, x, y)`` certified by :func:`_certified`, or None.

    On the LPs of the 48 sliding domains of ``benchmarks/invsets.py`` whose DAQP answer failed
    the certificate (537, 2-10 variables) it certifies 269 (137 of 145 in 2-6 variables, 132 of
    392 in 7-10) at 50-70 us each on average, against 100-150 us for the crossover; DAQP itself
    fails on most of the others (it reports the slivers that nearly parallel rows leave on the
    face infeasible, cycles or reaches its iteration limit), measured 2026-12-24 (AMD EPYC)."""
    m, d = G.shape
    I = np.flatnonzero(y > 0.0)
    for _ in range(_FACE_ROUNDS):
        k = I.size
        if k == 0 or k >= d:
            return None
        GI = G[I]
        try:
            w = np.linalg.solve(GI @ GI.T, GI @ a)
        except np.linalg.LinAlgError:
            return None
        p = a - w @ GI
        pn = float(np.sqrt(p @ p))
        if not pn > _FACE_MIN_SLOPE * (1.0 + float(np.abs(a).max())):
            return None  # a lies in the rows' span: nothing left to optimise on the face
        sense = np.zeros(m, dtype=np.int32)
        sense[I] = _DAQP_EQUALITY
        lower = np.full(m, -_DAQP_INF)
        lower[I] = g[I]
        out = _daqp_lp(p / -pn, G, g, lower, sense, _FACE_SETTINGS)
        if out is None:
            return None  # the caller's next route decides
        x, lam = out
        yy = pn * lam
        yy[I] += w
        yp = np.maximum(yy, 0.0)
        val = float(a @ x)
        if _min(yy) >= -_CERT_TOL and _certified(a, G, g, x, yp, val, _CERT_TOL):
            return val, x, yp
        I = np.flatnonzero(yy > 0.0)
    return None


# the face LPs above that DAQP solved took 10 iterations (median; 90 % within 32), while those it
# does not solve run into the iteration limit at ~1 ms per 1000 iterations: a low limit
_FACE_SETTINGS = {**_DAQP_LP_SETTINGS, "iter_limit": 100}
_FACE_MIN_SLOPE = 1e-14  # a projected objective shorter than this (relative) is rounding


def _daqp_max_many(C, G, g):
    """:func:`_daqp_max` for every row of ``C`` over the same system: one DAQP call per row in a
    plain loop, the certificates of all answers checked together (:func:`_certified_rows`, the
    inequalities of :func:`_certified` row by row), so that an LP costs little more than DAQP's
    own solve.  Returns a list with ``(value, x, y)`` or None per row, as :func:`_daqp_max`."""
    k = C.shape[0]
    m = G.shape[0]
    if _daqp is None or m == 0 or m > _DAQP_MAX_ROWS or k == 0:
        return [None] * k
    G = _daqp_array(G)
    g = _daqp_array(g)
    lower, sense = _one_sided(m)
    Cn = _daqp_array(-C)
    d = C.shape[1]
    X = np.zeros((k, d))
    Y = np.zeros((k, m))
    ok = np.zeros(k, dtype=bool)
    for r in range(k):
        out = _daqp_lp(Cn[r], G, g, lower, sense)
        if out is not None:
            X[r], Y[r] = out
            ok[r] = True
    vals = [float(C[r] @ X[r]) for r in range(k)]  # as _daqp_max computes them
    cert = ok & _certified_rows(C, G, g, X, Y, np.array(vals), _CERT_TOL)
    return [(vals[r], X[r], Y[r]) if cert[r] else _daqp_refused(C[r], G, g, X[r], Y[r]) if ok[r] else None
            for r in range(k)]


# Measured on every LP of the 48 sliding domains of benchmarks/invsets.py whose DAQP answer failed
# the certificate, both routes timed on the same LP (AMD EPYC, 2026-12-24; the crossover route
# pays the old one on top where it does not certify), in ms over all of them:
#   variables        2     3     4     5     6      7      8      9     10
#   LPs              2    14     8    38    87     76    305     99    185
#   certified        2    14     8    37    86     51    194     74     71
#   crossover route 0.13  1.28  1.48  5.87 16.8   25.5  194.8   37.9  197.5
#   cddlib/highspy  0.13  0.88  5.04  8.20 32.0   16.9  116.3   38.3  122.4
# (small cddlib LPs in 2-3 variables are cheap; from 7 variables on the polish often ends without
# a certificate after many degenerate pivots)
_CROSSOVER_DIMS = (4, 6)


def crossover_applies(n: int) -> bool:
    """Whether :func:`_daqp_max` finishes an uncertified DAQP answer in ``n`` variables by a
    crossover (so that asking DAQP again can still pay where its answer was refused once)."""
    return _CROSSOVER_DIMS[0] <= n <= _CROSSOVER_DIMS[1]


_ONE_SIDED: dict = {}  # m -> (lower bounds -inf, senses 0) of an LP with m one-sided rows


def _one_sided(m: int):
    """DAQP's lower bounds and senses for ``m`` rows ``G x <= g`` (built once per row count; DAQP
    does not write to its inputs, and the arrays are never handed out)."""
    out = _ONE_SIDED.get(m)
    if out is None:
        if len(_ONE_SIDED) > 4096:
            _ONE_SIDED.clear()
        out = _ONE_SIDED[m] = (np.full(m, -_DAQP_INF), np.zeros(m, dtype=np.int32))
    return out


def _solve_daqp(c, A_ub, b_ub, A_eq, b_eq):
    """:func:`solve_lp` by DAQP: a certified optimum (:func:`_lp_certified`) or None."""
    m, p = A_ub.shape[0], A_eq.shape[0]
    if _daqp is None or m + p == 0 or m + p > _DAQP_MAX_ROWS:
        return None
    A = _daqp_array(np.vstack([A_ub, A_eq]) if p else A_ub)
    bu = np.concatenate([b_ub, b_eq]).astype(float)
    bl = np.concatenate([np.full(m, -_DAQP_INF), b_eq]).astype(float)
    sense = np.concatenate([np.zeros(m, dtype=np.int32), np.full(p, _DAQP_EQUALITY, dtype=np.int32)])
    out = _daqp_lp(_daqp_array(c), A, bu, bl, sense)
    if out is None:
        return None
    x, lam = out
    fun = float(c @ x)
    if not _lp_certified(c, A_ub, b_ub, A_eq, b_eq, x, lam[:m], lam[m:], fun):
        return None
    return LPResult("optimal", x, fun, "daqp")
