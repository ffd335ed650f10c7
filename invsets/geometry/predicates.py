"""Membership, support function, Chebyshev centre and set inclusion.

All decisions use the normalised residuals of :mod:`invsets.tolerance`:
inequality rows are scaled to unit norm, so a residual is a signed distance.
"""

from __future__ import annotations

import numpy as np

from ..errors import ArgumentTypeError, DimensionError, EmptySetError, NonFiniteError
from ..tolerance import SUPPORT_RAY_TOL, Tolerance, as_tolerance
from .lp import solve_lp
from .polytope import Polytope

__all__ = ["contains", "support", "chebyshev_center", "issubset", "equals", "inclusion_margin"]


def _check_same_space(P: Polytope, Q: Polytope, op: str) -> None:
    if not isinstance(Q, Polytope):
        raise ArgumentTypeError(f"{op} needs a Polytope, got {type(Q).__name__}")
    if P.n != Q.n:
        raise DimensionError(f"{op}: the sets live in R^{P.n} and R^{Q.n}; they must share the ambient space")


def _normalised(P: Polytope):
    return P._memo("normalised_h", _normalise_rows)


def _normalise_rows(P: Polytope):
    A, b, Ae, be = P._h()
    na = np.linalg.norm(A, axis=1)
    na = np.where(na > 0, na, 1.0)
    ne = np.linalg.norm(Ae, axis=1)
    ne = np.where(ne > 0, ne, 1.0)
    return (A / na[:, None], b / na, Ae / ne[:, None], be / ne)


def contains(P: Polytope, x, tol: Tolerance | float | None = None):
    """Whether ``P`` contains the point ``x`` (shape ``(n,)``) or each row of ``x`` (shape ``(k, n)``).

    Parameters
    ----------
    P : Polytope
    x : array_like
        One point, or points as rows.
    tol : Tolerance or float, optional
        A point is inside when ``a_i @ x - b_i <= tol.bound(b_i)`` for every
        unit-normalised row and ``|ae_j @ x - be_j| <= tol.bound(be_j)`` for
        every equality.

    Returns
    -------
    bool or numpy.ndarray of bool

    Examples
    --------
    >>> from invsets import Polytope
    >>> B = Polytope.box([0, 0], [1, 1])
    >>> B.contains([1.0, 0.5]), B.contains([1.1, 0.5])
    (True, False)
    >>> B.contains([[0.5, 0.5], [2, 2]]).tolist()
    [True, False]
    """
    tol = as_tolerance(tol)
    X = np.asarray(x, dtype=float)
    single = X.ndim == 1
    if single:
        X = X[None, :]
    if X.ndim != 2 or X.shape[1] != P.n:
        raise DimensionError(
            f"contains: expected a point of length {P.n} or an array of shape (k, {P.n}), got {np.shape(x)}"
        )
    if not np.all(np.isfinite(X)):
        raise NonFiniteError("contains: the point(s) contain NaN or inf")
    if P.is_empty:
        out = np.zeros(X.shape[0], dtype=bool)
        return bool(out[0]) if single else out
    A, b, Ae, be = _normalised(P)
    ok = np.all(X @ A.T - b <= tol.bound(b), axis=1)
    if Ae.shape[0]:
        ok &= np.all(np.abs(X @ Ae.T - be) <= tol.bound(be), axis=1)
    return bool(ok[0]) if single else ok


def support(P: Polytope, d) -> float:
    """Support function ``h_P(d) = max {d @ x : x in P}``.

    Returns ``-inf`` for the empty set and ``inf`` when ``P`` is unbounded in
    direction ``d``.

    >>> from invsets import Polytope
    >>> round(Polytope.box([-1, -2], [1, 2]).support([1, 1]), 12)
    3.0
    """
    d = np.asarray(d, dtype=float).ravel()
    if d.shape[0] != P.n:
        raise DimensionError(f"support: direction must have length {P.n}, got {d.shape[0]}")
    if not np.all(np.isfinite(d)):
        raise NonFiniteError("support: the direction contains NaN or inf")
    if P.is_empty:
        return -np.inf
    gens = P._cached_gens()
    if gens is not None:
        V, R, L = gens
        if (R.shape[0] and np.any(R @ d > SUPPORT_RAY_TOL)) or (
                L.shape[0] and np.any(np.abs(L @ d) > SUPPORT_RAY_TOL)):
            return np.inf
        return float(np.max(V @ d))
    can = P._canon()
    res = solve_lp(-d, can.A, can.b, can.Ae, can.be)
    if res.status == "unbounded":
        return np.inf
    if res.status != "optimal":
        return -np.inf
    return float(-res.fun)


def chebyshev_center(P: Polytope, tol: Tolerance | float | None = None):
    """Centre and radius of the largest ball inside ``P`` within its affine hull.

    Returns
    -------
    center : numpy.ndarray, shape (n,)
    radius : float
        ``0.0`` for a point, ``inf`` for sets containing arbitrarily large balls.

    Raises
    ------
    EmptySetError
        If ``P`` is empty.

    >>> from invsets import Polytope
    >>> c, r = Polytope.box([0, 0], [2, 4]).chebyshev_center()
    >>> round(float(r), 12), bool(abs(c[0] - 1) < 1e-9)
    (1.0, True)
    """
    can = P._canon() if tol is None else P.minimal(tol)._canon()
    if can.empty:
        raise EmptySetError("chebyshev_center: the set is empty")
    return np.array(can.center), float(can.radius)


def inclusion_margin(P: Polytope, Q: Polytope) -> float:
    """``min_i (b_i - h_P(a_i))`` over the normalised rows (and both signs of the equalities) of ``Q``.

    Positive: ``P`` lies strictly inside ``Q`` by that distance; negative: some
    point of ``P`` is that far outside a halfspace of ``Q``.  ``inf`` when ``Q``
    is the whole space or ``P`` is empty.
    """
    _check_same_space(P, Q, "inclusion_margin")
    if P.is_empty:
        return np.inf
    if Q.is_empty:
        return -np.inf
    can = Q._canon()
    rows = [(a, bi) for a, bi in zip(can.A, can.b)]
    rows += [(a, bi) for a, bi in zip(can.Ae, can.be)] + [(-a, -bi) for a, bi in zip(can.Ae, can.be)]
    gens = P._cached_gens()
    if gens is not None and not gens[1].shape[0] and not gens[2].shape[0] and rows:
        V = gens[0]
        Aq = np.array([r[0] for r in rows])
        bq = np.array([r[1] for r in rows])
        return float(np.min(bq - np.max(V @ Aq.T, axis=0)))
    margin = np.inf
    for a, bi in rows:
        margin = min(margin, bi - support(P, a))
        if margin == -np.inf:
            break
    return float(margin)


def issubset(P: Polytope, Q: Polytope, tol: Tolerance | float | None = None) -> bool:
    """``P ⊆ Q`` up to the tolerance: ``inclusion_margin(P, Q) >= -tol.bound(max|b_Q|)``.

    One LP per facet of ``Q`` (or a vectorised check on the vertices of ``P``
    when they are already known).

    >>> from invsets import Polytope
    >>> Polytope.box([0, 0], [1, 1]).issubset(Polytope.box([-1, -1], [1, 1]))
    True
    """
    tol = as_tolerance(tol)
    margin = inclusion_margin(P, Q)
    if margin == np.inf:
        return True
    scale = np.abs(Q._canon().b).max(initial=0.0) if not Q.is_empty else 0.0
    return bool(margin >= -tol.bound(scale))


def equals(P: Polytope, Q: Polytope, tol: Tolerance | float | None = None) -> bool:
    """Set equality ``P ⊆ Q and Q ⊆ P`` up to ``tol``.

    >>> from invsets import Polytope
    >>> Polytope.box([0, 0], [1, 1]).equals(Polytope.from_vertices([[0, 0], [1, 0], [0, 1], [1, 1]]))
    True
    """
    _check_same_space(P, Q, "equals")
    return issubset(P, Q, tol) and issubset(Q, P, tol)
