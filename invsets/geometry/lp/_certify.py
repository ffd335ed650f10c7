"""Certificates: an LP optimum is accepted only when proved from both sides.

:func:`_certified` (primal point, dual multipliers, both giving the value), :func:`_lp_certified`
(the same for ``min c . x`` with equality rows), :func:`_feasible` (primal feasibility alone),
:func:`_polish` (a few primal simplex pivots that finish a nearly optimal basis) and
:func:`_crossover` (a vertex basis from a nearly optimal point that is not a vertex)."""

from __future__ import annotations

import numpy as np

from ...tolerance import BASIS_UPDATE_MIN, LP_CERT_REL, PIVOT_TOL

_CERT_TOL = LP_CERT_REL  # every accepted LP optimum is certified to this (_certified)
#: pivots per variable that the callers of :func:`_polish` allow it (from cddlib's basis, after a
#: crossover, from HiGHS' basis; the benchmark's crossover LPs needed at most 7 in 6 variables)
_POLISH_PIVOTS = 2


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
    # ufunc reductions called directly (ndarray.max() costs a wrapper call each): this runs once
    # per accepted LP, and it cost more than DAQP's solve of a 40 x 5 LP in the plain spelling
    tv = tol * (1.0 + abs(val))
    if not abs(a.dot(x) - val) <= tv or not abs(g.dot(y) - val) <= tv:
        return False
    if m == 0:
        return bool(np.all(a == 0))
    if not _max(G.dot(x) - g) <= tol * (1.0 + _max(_abs(g))):
        return False
    if not _min(y) >= -tol:
        return False
    return bool(_max(_abs(y.dot(G) - a)) <= tol * (1.0 + _max(_abs(a))))


_max, _min, _abs = np.maximum.reduce, np.minimum.reduce, np.absolute


def _certified_rows(C, G, g, X, Y, vals, tol):
    """:func:`_certified` for many LPs over one system at once: row ``r`` is
    ``vals[r] = max {C[r] . x : G x <= g}`` with the point ``X[r]`` and the multipliers ``Y[r]``;
    the same inequalities, each LP's with its own scale (booleans, one per row)."""
    m = G.shape[0]
    tv = tol * (1.0 + np.abs(vals))
    good = (np.abs(np.einsum("ij,ij->i", C, X) - vals) <= tv) & (np.abs(Y @ g - vals) <= tv)
    if m == 0:
        return good & np.all(C == 0, axis=1)
    P = X @ G.T
    P -= g
    good &= P.max(axis=1) <= tol * (1.0 + float(np.abs(g).max()))
    good &= Y.min(axis=1) >= -tol
    D = Y @ G
    D -= C
    good &= np.abs(D).max(axis=1) <= tol * (1.0 + np.abs(C).max(axis=1))
    return good


def _polish(a, G, g, basis, max_pivots, Binv=None):
    """Finish a nearly optimal simplex basis of ``max a . x s.t. G x <= g`` with a few pivots.

    cddlib stops as soon as its reduced costs exceed -1e-7 (its floating-point zero), so it can
    return a vertex whose dual ``y`` has entries around -1e-8: the value is then slightly below
    the optimum, or right, but not proved (:func:`_certified` rejects it).  From that basis
    (``basis``: the ``d`` active rows) this runs the primal simplex method -- leave the active row
    with the most negative multiplier, move along the edge to the first row that blocks -- until
    every multiplier is ``>= -1e-13`` or ``max_pivots`` pivots are spent.  Returns ``(val, x, y)``
    when the final vertex passes :func:`_certified`, else None (the caller's fallback decides).
    ``Binv``: the inverse of ``G[basis]`` when the caller has it.
    """
    m, d = G.shape
    B = [int(i) for i in basis]
    if len(B) != d or len(set(B)) != d:
        return None
    if Binv is None:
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
        up = np.flatnonzero(Ge > PIVOT_TOL)
        if up.size == 0:
            return None  # unbounded along e: not this routine's business
        t = np.maximum(g[up] - G[up] @ x, 0.0) / Ge[up]
        k = int(up[t.argmin()])
        Binv = _replace_row(Binv, i, G[k] - G[B[i]])  # row i of G_B becomes G_k
        if Binv is None:
            return None
        B[i] = k
    return None


def _replace_row(Binv, i, u):
    """The inverse of a basis matrix whose row ``i`` changed by ``u``, from its inverse ``Binv``
    (rank-one Sherman-Morrison update), or None when the new basis is nearly singular."""
    col = Binv[:, i]
    den = 1.0 + u @ col
    if abs(den) < BASIS_UPDATE_MIN:
        return None
    return Binv - np.outer(col, u @ Binv) / den


def _crossover(a, G, g, x, active):
    """A vertex basis for :func:`_polish` from a feasible, nearly optimal point ``x`` of
    ``max a . x s.t. G x <= g`` on which fewer than ``d`` rows are active (``active``, linearly
    independent): the answer of DAQP's proximal LP iterations, which stop inside an optimal face
    when the objective is nearly parallel to a row (the near-parallel rows of MPI sets), so that
    its multipliers do not certify the optimum.

    The basis is completed by *phantom* rows, coordinate rows ``e_j x <= e_j x`` tight at ``x``
    (the coordinates left over by a pivoted elimination of the active rows, so that the basis is
    regular); each phantom row in turn leaves, along the edge direction that does not decrease
    ``a . x``, to the first real row that blocks it (a ratio test, as one primal simplex pivot),
    so that the vertex reached is feasible and at least as good.  Returns ``(B, B_inv)``: the
    ``d`` real rows of that vertex and the inverse of ``G[B]``; or None (an edge no row blocks,
    a nearly singular basis)."""
    m, d = G.shape
    I = [int(i) for i in active]
    k = len(I)
    if k > d or len(set(I)) != k:
        return None
    # pivot columns of the active rows (Gaussian elimination with partial pivoting)
    R = G[I].copy()
    cols = []
    for r in range(k):
        c = int(np.abs(R[r]).argmax())
        p = R[r, c]
        if not abs(p) > _ELIMINATION_PIVOT:
            return None  # (DAQP's active rows are independent; this is rounding)
        cols.append(c)
        if r + 1 < k:
            R[r + 1:] -= np.outer(R[r + 1:, c] / p, R[r])
    rest = [j for j in range(d) if j not in cols]
    M = np.zeros((d, d))
    M[:k] = G[I]
    M[np.arange(k, d), rest] = 1.0
    try:
        Binv = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        return None
    x = Binv @ np.concatenate([g[I], x[rest]])  # on the active rows (DAQP's point is within 1e-11)
    slack = g - G @ x
    free = np.ones(m, dtype=bool)
    free[I] = False
    B = I + [-1] * (d - k)
    t = np.empty(m)
    for i in range(k, d):
        e = Binv[:, i]  # M e = e_i: phantom row i becomes slack, the other rows of M stay tight
        for sign in (1.0, -1.0) if a @ e >= 0.0 else (-1.0, 1.0):
            Ge = G @ e if sign > 0 else -(G @ e)
            blocks = Ge > PIVOT_TOL
            blocks &= free
            if blocks.any():
                break
            if sign * (a @ e) > PIVOT_TOL * (1.0 + float(np.abs(a).max())):
                return None  # unbounded towards a better value
        else:
            return None
        e = sign * e
        t.fill(np.inf)
        np.divide(np.maximum(slack, 0.0), Ge, out=t, where=blocks)
        r = int(t.argmin())
        slack -= t[r] * Ge  # (the point itself is not needed: the vertex is Binv @ g[B])
        Binv = _replace_row(Binv, i, G[r] - M[i])  # row i of M becomes G[r]
        if Binv is None:
            return None
        M[i] = G[r]
        B[i] = r
        free[r] = False
    return B, Binv


#: the active rows' elimination in _crossover: a pivot of a unit row below this means the rows
#: are dependent up to rounding
_ELIMINATION_PIVOT = 1e-9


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
