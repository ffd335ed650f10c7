"""Orthogonal projection ``proj_dims(P) = {x[dims] : x in P}``.

Three algorithms, chosen automatically or by ``method=``:

``"vertex"``
    Bounded sets: project the vertices, take their convex hull (cddlib).
    Exact up to floating point, cheap when the vertex count is moderate.
``"fourier"``
    Fourier-Motzkin elimination, one variable at a time, on the
    H-representation; equalities are used first to substitute variables
    exactly; after each elimination the system is reduced to its irredundant
    form (:func:`~invsets.geometry.redundancy.minimal_hrep`), which keeps the
    row count at the size of the true projection.  The variable eliminated
    next is the one producing the fewest new rows.  Works for unbounded sets.
``"cdd"``
    cddlib's block elimination followed by redundancy removal.  Offered for
    comparison (its output is very redundant, tens of thousands of rows for a
    5-D polytope projected to 2-D), so it is never chosen automatically.  The
    wrong projections once observed with it came from reading cddlib's output
    with the eliminated columns still assumed present (fixed).

``"auto"`` projects the points of a set given by points, or whose vertices are already
known; otherwise it uses ``"fourier"`` for unbounded sets, when one variable is eliminated,
and when two are eliminated from a set of more than 6 dimensions; otherwise
``"vertex"``, and ``"fourier"`` if the vertex enumeration fails.  Measured on random
polytopes (``benchmarks/results/geometry.md``): in 4 to 6 dimensions the vertex route
is one to two orders of magnitude faster than Fourier-Motzkin for several
eliminations, whose intermediate systems grow quadratically per eliminated
variable; one elimination costs at most ``m^2 / 4`` rows before the redundancy
removal, while a 7-D set can have thousands of vertices.
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, ParameterError, SolverError
from ..tolerance import FM_ZERO_COEF, as_tolerance
from .cddwrap import QHULL_MAX_DIM
from .polytope import Polytope, _coordinate_indices
from .redundancy import minimal_hrep

__all__ = ["project", "PROJECTION_METHODS"]

PROJECTION_METHODS = ("auto", "vertex", "fourier", "cdd")


def project(P: Polytope, dims, method: str = "auto") -> Polytope:
    """Projection of ``P`` onto the coordinates ``dims`` (in that order).

    Parameters
    ----------
    P : Polytope
    dims : sequence of int
        Kept coordinates; the result lives in ``R^len(dims)``.
    method : {"auto", "vertex", "fourier", "cdd"}
        See the module docstring.

    Examples
    --------
    >>> from invsets import Polytope
    >>> C = Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> S = C.project([0, 1])
    >>> S.n, S.n_vertices
    (2, 3)
    >>> S.equals(C.project([0, 1], method="fourier"))
    True
    """
    if method not in PROJECTION_METHODS:
        raise ParameterError(f"project: unknown method {method!r}; choose one of {PROJECTION_METHODS}")
    dims = _coordinate_indices(dims, P.n, "project")
    if not dims:
        raise DimensionError(f"project: dims must name at least one coordinate in 0..{P.n - 1}")
    if P.is_empty:
        return Polytope.empty(len(dims))
    if method == "auto":
        known = _known_points(P)
        if known is not None:
            # the points are at hand: their projection's hull, whatever the dimensions (a 4-D
            # Minkowski sum of 970 points onto 3 coordinates: 0.05 s, by elimination 3 s)
            return Polytope.from_vertices(known[:, dims])
        gone = P.n - len(dims)
        if not P.is_bounded or gone <= 1 or (gone <= 2 and P.n > QHULL_MAX_DIM):
            # one or two eliminations keep Fourier-Motzkin small, while the vertices of a set in
            # 7-D can number thousands (the 𝒯 of a 6-state chain: 5831, 31 s and a cddlib failure)
            method = "fourier"
        else:
            try:
                return Polytope.from_vertices(P.vertices[:, dims])
            except SolverError:
                method = "fourier"  # the vertex enumeration failed: eliminate instead
    if method == "vertex":
        return Polytope.from_vertices(P.vertices[:, dims])
    if method == "cdd":
        return _project_cdd(P, dims)
    return _project_fourier(P, dims)


def _known_points(P: Polytope):
    """Points whose hull is ``P`` when they cost nothing: the points a set was given by, or its
    vertices when already computed (bounded sets only); else None."""
    gens = P._cached_gens()
    if gens is not None:
        V, R, L = gens
        return V if R.shape[0] == 0 and L.shape[0] == 0 and V.shape[0] else None
    kind, data = P._given()
    return data if kind == "V" and data.shape[0] else None


def _project_fourier(P: Polytope, dims) -> Polytope:
    tol = as_tolerance(None)
    n = P.n
    can = P._canon()
    # reorder so that kept coordinates come first, in the requested order
    order = list(dims) + [i for i in range(n) if i not in dims]
    A, b = can.A[:, order], can.b.copy()
    Ae, be = can.Ae[:, order], can.be.copy()
    keep = len(dims)
    elim = list(range(keep, n))
    while elim:
        # 1. eliminate with equalities first (exact substitution, largest pivot)
        while Ae.shape[0] and elim:
            sub = np.abs(Ae[:, elim])
            r, c = np.unravel_index(np.argmax(sub), sub.shape)
            if sub[r, c] <= FM_ZERO_COEF:
                break
            j = elim[c]
            piv, pb = Ae[r] / Ae[r, j], be[r] / Ae[r, j]
            b = b - A[:, j] * pb
            A = A - np.outer(A[:, j], piv)
            mask = np.arange(Ae.shape[0]) != r
            be = be[mask] - Ae[mask, j] * pb
            Ae = Ae[mask] - np.outer(Ae[mask, j], piv)
            A[:, j] = 0.0
            if Ae.shape[0]:
                Ae[:, j] = 0.0
            elim.remove(j)
        if not elim:
            break
        # 2. one Fourier-Motzkin step on the cheapest variable
        costs = []
        for j in elim:
            pos, neg = np.sum(A[:, j] > FM_ZERO_COEF), np.sum(A[:, j] < -FM_ZERO_COEF)
            costs.append(pos * neg - pos - neg)
        j = elim[int(np.argmin(costs))]
        col = A[:, j]
        pos, neg, zero = col > FM_ZERO_COEF, col < -FM_ZERO_COEF, np.abs(col) <= FM_ZERO_COEF
        Ap, bp = A[pos] / col[pos, None], b[pos] / col[pos]
        An, bn = A[neg] / -col[neg, None], b[neg] / -col[neg]
        newA = (Ap[:, None, :] + An[None, :, :]).reshape(-1, n)
        newb = (bp[:, None] + bn[None, :]).reshape(-1)
        A = np.vstack([A[zero], newA])
        b = np.concatenate([b[zero], newb])
        A[:, j] = 0.0
        elim.remove(j)
        # 3. irredundant form in the space of the variables still present
        live = list(range(keep)) + elim
        red = minimal_hrep(A[:, live], b, Ae[:, live], be, tol)
        if red.empty:
            return Polytope.empty(keep)
        A = np.zeros((red.A.shape[0], n))
        A[:, live] = red.A
        b = red.b
        Ae = np.zeros((red.Ae.shape[0], n))
        Ae[:, live] = red.Ae
        be = red.be
    A, Ae = A[:, :keep], Ae[:, :keep]
    nz = np.any(np.abs(A) > 0, axis=1)
    if np.any(b[~nz] < -tol.bound(b[~nz])):
        return Polytope.empty(keep)
    nze = np.any(np.abs(Ae) > 0, axis=1)
    if np.any(np.abs(be[~nze]) > tol.bound(be[~nze]) * 10):
        return Polytope.empty(keep)
    out = Polytope._from_h(A[nz], b[nz], Ae[nze], be[nze])
    return out.minimal()


def _project_cdd(P: Polytope, dims) -> Polytope:
    import cdd

    can = P._canon()
    n = P.n
    order = list(dims) + [i for i in range(n) if i not in dims]
    m = can.A.shape[0]
    arr = np.vstack(
        [np.hstack([can.b[:, None], -can.A[:, order]]), np.hstack([can.be[:, None], -can.Ae[:, order]])]
    )
    mat = cdd.matrix_from_array(arr, rep_type=cdd.RepType.INEQUALITY, lin_set=range(m, arr.shape[0]))
    out = cdd.block_elimination(mat, set(range(len(dims) + 1, n + 1)))
    # cddlib drops the eliminated columns: the output rows are [b, -A_kept]
    H = np.asarray(out.array, dtype=float).reshape(-1, len(dims) + 1)
    lin = np.zeros(H.shape[0], dtype=bool)
    lin[sorted(out.lin_set)] = True
    return Polytope._from_h(-H[~lin, 1:], H[~lin, 0], -H[lin, 1:], H[lin, 0]).minimal()
