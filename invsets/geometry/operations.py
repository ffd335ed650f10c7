"""Set operations on :class:`~invsets.geometry.polytope.Polytope`.

Each function returns a new set and leaves its operands untouched.  Results
are not reduced automatically; call :meth:`Polytope.minimal` when an
irredundant representation is needed (counts such as ``n_facets`` always use
the irredundant form).
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, NonFiniteError
from ..tolerance import EQUALITY_FLAT_REL, MAP_RESIDUE_REL
from .polytope import Polytope, _coordinate_indices, _vector
from .predicates import _check_same_space, support

__all__ = [
    "intersection",
    "affine_map",
    "preimage",
    "slice_set",
    "minkowski_sum",
    "pontryagin_difference",
    "convex_hull",
]


def intersection(P: Polytope, *others: Polytope) -> Polytope:
    """``P ∩ Q ∩ ...``: the H-representations stacked.

    >>> from invsets import Polytope
    >>> R = Polytope.box([0, 0], [2, 2]) & Polytope.box([1, 1], [3, 3])
    >>> R.equals(Polytope.box([1, 1], [2, 2]))
    True
    """
    A, b, Ae, be = [list(x) for x in ([P.A], [P.b], [P.Ae], [P.be])]
    for Q in others:
        _check_same_space(P, Q, "intersection")
        A.append(Q.A)
        b.append(Q.b)
        Ae.append(Q.Ae)
        be.append(Q.be)
    return Polytope._from_h(np.vstack(A), np.concatenate(b), np.vstack(Ae), np.concatenate(be))


def _map_args(P: Polytope, M, t, op: str):
    M = np.atleast_2d(np.asarray(M, dtype=float))
    if M.ndim != 2:
        raise DimensionError(f"{op}: M must be a matrix, got shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise NonFiniteError(f"{op}: M contains NaN or inf")
    return M


def affine_map(P: Polytope, M, t=None) -> Polytope:
    """Image ``{M x + t : x in P}`` for ``M`` of shape ``(k, n)`` (any rank).

    * ``M`` square and well conditioned (``cond(M) < 1e6``, or ``< 1e10`` for unbounded
      sets): exact transformation of the H-representation (works for unbounded sets);
    * ``P`` bounded: the vertices are mapped and their convex hull is taken;
    * otherwise (unbounded set, singular or non-square map): the lifted set
      ``{(y, x) : y = M x + t, x in P}`` is projected onto ``y`` by
      Fourier-Motzkin elimination.

    >>> from invsets import Polytope
    >>> S = Polytope.box([0, 0], [1, 1]).affine_map([[1, 1]])     # onto a line: [0, 2]
    >>> S.n, S.vertices.ravel().tolist()
    (1, [0.0, 2.0])
    """
    M = _map_args(P, M, t, "affine_map")
    if M.shape[1] != P.n:
        raise DimensionError(f"affine_map: M must have {P.n} columns (the set is in R^{P.n}), got {M.shape}")
    k = M.shape[0]
    t = np.zeros(k) if t is None else _vector("t", t, k)
    if P.is_empty:
        return Polytope.empty(k)
    if k == P.n:
        try:
            cond = np.linalg.cond(M)
        except np.linalg.LinAlgError:
            cond = np.inf
        # the rows of A M^-1 carry relative errors of about cond(M) * 1e-16: beyond 1e6 the
        # image (a thin sliver) is better computed from the mapped vertices when P is bounded
        if cond < 1e10 and (cond < 1e6 or not (P._given()[0] == "V" or P.is_bounded)):
            Minv = np.linalg.inv(M)
            A, b, Ae, be = P._h()
            AM, AeM = A @ Minv, Ae @ Minv
            return Polytope._from_h(AM, b + AM @ t, AeM, be + AeM @ t)
    if P._given()[0] == "V" or P.is_bounded:
        return Polytope.from_vertices(P.vertices @ M.T + t)
    from .projection import project

    A, b, Ae, be = P._canon().A, P._canon().b, P._canon().Ae, P._canon().be
    n = P.n
    lifted = Polytope._from_h(
        np.hstack([np.zeros((A.shape[0], k)), A]),
        b,
        np.vstack([np.hstack([np.eye(k), -M]), np.hstack([np.zeros((Ae.shape[0], k)), Ae])]),
        np.concatenate([t, be]),
    )
    del n
    return project(lifted, list(range(k)), method="fourier")


def preimage(P: Polytope, M, t=None) -> Polytope:
    """Preimage ``{x : M x + t in P}`` for ``M`` of shape ``(n, k)``; ``P`` in ``R^n``.

    Exact and cheap in H-representation; the result is unbounded when ``M``
    has a non-trivial null space.

    >>> from invsets import Polytope
    >>> Q = Polytope.box([-1], [1]).preimage([[1, 1]])   # the strip |x1 + x2| <= 1
    >>> Q.n, Q.is_bounded
    (2, False)
    """
    M = _map_args(P, M, t, "preimage")
    if M.shape[0] != P.n:
        raise DimensionError(f"preimage: M must have {P.n} rows (the set is in R^{P.n}), got {M.shape}")
    t = np.zeros(P.n) if t is None else _vector("t", t, P.n)
    A, b, Ae, be = P._h()
    return Polytope._from_h(_rounding_to_zero(A @ M, A, M), b - A @ t, _rounding_to_zero(Ae @ M, Ae, M),
                            be - Ae @ t)


def _rounding_to_zero(AM, A, M=None):
    """``AM`` (rows of ``A`` restricted or mapped by ``M``) with the rows that are rounding residue set to 0.

    A row of ``A`` that is orthogonal to the map (or to the kept coordinates) up to rounding, e.g.
    the facet normal ``(-1.9e-16, 1)`` of a triangle computed from its vertices, restricted to the
    first coordinate, leaves ``-1.9e-16 z <= 0``; normalised, that is ``z >= 0``, which cut a
    segment down to a point.  Such rows (below 1e-12 of the row they came from, times the
    spectral norm of ``M`` when given) become the constant rows ``0 <= b`` they are."""
    if AM.shape[0] == 0:
        return AM
    rn = np.sqrt(np.einsum("ij,ij->i", AM, AM))
    an = np.sqrt(np.einsum("ij,ij->i", A, A))
    if M is not None:
        # the spectral norm (an SVD) only when a row is below the threshold with the Frobenius
        # norm, which bounds it from above: otherwise no row can be residue
        if M.size == 0:
            return AM
        if np.all(rn > MAP_RESIDUE_REL * an * float(np.sqrt(np.einsum("ij,ij->", M, M)))):
            return AM
        an = an * float(np.linalg.norm(M, 2))
    small = rn <= MAP_RESIDUE_REL * an
    if np.any(small):
        AM = AM.copy()
        AM[small] = 0.0
    return AM


def slice_set(P: Polytope, dims, values) -> Polytope:
    """The slice ``{z : x in P, x[dims] = values, z = x[rest]}`` in ``R^(n - len(dims))``.

    Coordinates of the result are the remaining coordinates in increasing order.

    >>> from invsets import Polytope
    >>> T = Polytope.from_vertices([[0, 0], [2, 0], [0, 2]])
    >>> sorted(round(v, 12) for v in T.slice([1], [1.0]).vertices.ravel().tolist())
    [0.0, 1.0]
    """
    dims = _dims(P, dims, "slice")
    values = _vector("values", values, len(dims))
    rest = [i for i in range(P.n) if i not in dims]
    if not rest:
        raise DimensionError("slice: cannot fix every coordinate; use contains() for a point")
    A, b, Ae, be = P._h()
    return Polytope._from_h(_rounding_to_zero(A[:, rest], A), b - A[:, dims] @ values,
                            _rounding_to_zero(Ae[:, rest], Ae), be - Ae[:, dims] @ values)


def _dims(P: Polytope, dims, op: str) -> list[int]:
    return _coordinate_indices(dims, P.n, op)


def minkowski_sum(P: Polytope, Q: Polytope) -> Polytope:
    """Minkowski sum ``P ⊕ Q = {p + q : p in P, q in Q}``.

    Bounded sets: convex hull of all pairwise vertex sums.  Otherwise: the
    lifted set ``{(x, y) : y in P, x - y in Q}`` projected onto ``x``.

    >>> from invsets import Polytope
    >>> S = Polytope.box([0, 0], [1, 1]) + Polytope.box([-1, -1], [1, 1])
    >>> S.equals(Polytope.box([-1, -1], [2, 2]))
    True
    """
    _check_same_space(P, Q, "minkowski_sum")
    if P.is_empty or Q.is_empty:
        return Polytope.empty(P.n)
    if P.is_bounded and Q.is_bounded:
        VP, VQ = P.vertices, Q.vertices
        S = (VP[:, None, :] + VQ[None, :, :]).reshape(-1, P.n)
        return Polytope.from_vertices(S)
    from .projection import project

    n = P.n
    cp, cq = P._canon(), Q._canon()
    z = np.zeros
    A = np.vstack([np.hstack([z((cp.A.shape[0], n)), cp.A]), np.hstack([cq.A, -cq.A])])
    b = np.concatenate([cp.b, cq.b])
    Ae = np.vstack([np.hstack([z((cp.Ae.shape[0], n)), cp.Ae]), np.hstack([cq.Ae, -cq.Ae])])
    be = np.concatenate([cp.be, cq.be])
    return project(Polytope._from_h(A, b, Ae, be), list(range(n)), method="fourier")


def pontryagin_difference(P: Polytope, Q: Polytope) -> Polytope:
    """Pontryagin difference ``P ⊖ Q = {x : x + q in P for all q in Q}``.

    Computed row by row from the irredundant H-representation of ``P``:
    ``a_i x <= b_i - h_Q(a_i)``.  Equalities of ``P`` survive only if
    ``Q`` is flat along them; otherwise (or when ``h_Q`` is infinite) the
    result is empty.  ``P ⊖ ∅`` is the whole space.

    >>> from invsets import Polytope
    >>> D = Polytope.box([-2, -2], [2, 2]) - Polytope.box([-1, -1], [1, 1])
    >>> D.equals(Polytope.box([-1, -1], [1, 1]))
    True
    """
    _check_same_space(P, Q, "pontryagin_difference")
    n = P.n
    if Q.is_empty:
        return Polytope.full(n)
    if P.is_empty:
        return Polytope.empty(n)
    can = P._canon()
    hq = np.array([support(Q, a) for a in can.A])
    if np.any(~np.isfinite(hq)):
        return Polytope.empty(n)
    be = []
    for a, bj in zip(can.Ae, can.be):
        hi, lo = support(Q, a), -support(Q, -a)
        if not np.isfinite(hi) or not np.isfinite(lo) or hi - lo > EQUALITY_FLAT_REL * (1 + abs(hi)):
            return Polytope.empty(n)
        be.append(bj - 0.5 * (hi + lo))
    return Polytope._from_h(can.A, can.b - hq, can.Ae, np.array(be, dtype=float).reshape(-1))


def convex_hull(P: Polytope, *others: Polytope) -> Polytope:
    """Closed convex hull of ``P ∪ Q ∪ ...``.

    From the generators of all sets (vertices, rays, lines) with cddlib; the
    hull of unbounded sets is the closure ``conv(V) + cone(R) + span(L)``.

    >>> from invsets import Polytope
    >>> H = Polytope.from_vertices([[0, 0]]).convex_hull(Polytope.from_vertices([[1, 0]]),
    ...                                                  Polytope.from_vertices([[0, 1]]))
    >>> H.n_vertices, H.n_facets
    (3, 3)
    """
    sets = [P, *others]
    for Q in others:
        _check_same_space(P, Q, "convex_hull")
    sets = [S for S in sets if not S.is_empty]
    if not sets:
        return Polytope.empty(P.n)
    gens = [_hull_generators(S) for S in sets]
    V = np.vstack([g[0] for g in gens])
    R = np.vstack([g[1] for g in gens])
    L = np.vstack([g[2] for g in gens])
    if R.shape[0] == 0 and L.shape[0] == 0:
        return Polytope.from_vertices(V)
    from . import cddwrap

    A, b, Ae, be = cddwrap.v_to_h(V, R, L)
    return Polytope._from_h(A, b, Ae, be)


def _hull_generators(S: Polytope):
    """Generators of ``S`` for a convex hull: its vertices, rays and lines when known; the points
    it was given by otherwise (interior ones are dropped by the hull itself, so there is no need
    to enumerate the vertices first: for 3600 points in 5-D that was a second Qhull run)."""
    gens = S._cached_gens()
    if gens is not None:
        return gens
    kind, data = S._given()
    if kind == "V":
        z = np.zeros((0, S.n))
        return data, z, z
    return S.generators()
