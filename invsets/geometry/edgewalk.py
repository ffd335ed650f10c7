"""A vertex list proved complete by its edge graph (simple polytopes).

A bounded, full-dimensional polytope ``{x : A x <= b}`` in ``R^d`` is *simple* when each vertex
lies on exactly ``d`` rows.  From such a vertex ``v`` with active rows ``I``, the ``d`` edges
leave along the columns of ``-A_I^{-1}`` (edge ``i`` leaves row ``i`` and stays on the others),
and each ends at the first row it meets: the neighbouring vertex has the active rows
``I - {i} + {j}`` (one pivot of the simplex method).  The edge graph of a polytope is connected
(Balinski's theorem), so a list of vertices that contains every neighbour of each of its
members is the whole vertex set.  :func:`vertex_list_closed` checks exactly that for a list
computed elsewhere (cddlib's float run), for all vertices and edges at once: an independent
proof of completeness that costs a few array operations, where the general check (Qhull's
halfspace intersection beside cddlib) costs a second enumeration.

The check answers ``False`` -- "not proved", and the caller takes the general route -- whenever
the argument would not hold exactly as stated: a vertex on more or fewer than ``d`` rows, or
close to that (a row nearly through a vertex, two rows blocking an edge at nearly the same
point), a nearly singular ``A_I``, an edge that no row blocks (an unbounded set), a point that
violates a row, or a list too large for the arrays (:data:`MAX_WORK`).  MPI sets of low
dimension are usually simple (the thesis' SISO 𝒯 has 12 facets and 20 = 2 * 12 - 4 vertices);
boxes, Minkowski sums and other degenerate sets are not, and keep the general route.
"""

from __future__ import annotations

import numpy as np

from ..tolerance import EDGEWALK_SEPARATION_REL, SINGULAR_DET, VERTEX_FEAS_REL

__all__ = ["vertex_list_closed"]

#: the check's largest array has ``k * m * d`` entries (k vertices, m rows); above this many the
#: general route is used
MAX_WORK = 2_000_000


def _keys(I):
    """One integer per active set (rows ``I``, each row of the array a set of distinct row
    indices below 64): the bit mask of its rows."""
    return np.bitwise_or.reduce(np.left_shift(np.uint64(1), I.astype(np.uint64)), axis=-1)


def vertex_list_closed(V, A, b) -> bool:
    """Whether the points ``V`` are proved to be *all* the vertices of the bounded polytope
    ``{x : A x <= b}`` (rows of any nonzero length), by the closure of a simple polytope's edge graph (module
    docstring).  ``False`` means "not proved", not "wrong".

    >>> import numpy as np
    >>> A = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [-1, -1, -1]]) / [[1], [1], [1], [3 ** 0.5]]
    >>> b = np.array([1.0, 1, 1, 3 ** -0.5])           # the simplex x <= 1, x1 + x2 + x3 >= -1
    >>> V = np.array([[1.0, 1, 1], [-3, 1, 1], [1, -3, 1], [1, 1, -3]])
    >>> vertex_list_closed(V, A, b), vertex_list_closed(V[:3], A, b)
    (True, False)
    """
    k, d = V.shape
    m = A.shape[0]
    if k <= d or m <= d or m > 64 or k * m * d > MAX_WORK:
        return False
    nr = np.sqrt((A * A).sum(axis=1))
    if not nr.min() > 0.0:
        return False
    A, b = A / nr[:, None], b / nr
    scale = 1.0 + float(np.abs(b).max())
    sep = EDGEWALK_SEPARATION_REL * scale
    S = b[None, :] - V @ A.T  # (k, m) slacks
    on = np.abs(S) <= VERTEX_FEAS_REL * scale
    # every point in the set, on exactly d rows, every other row clearly slack
    if not (np.all(on.sum(axis=1) == d) and S[~on].min(initial=np.inf) > sep):
        return False
    I = np.nonzero(on)[1].reshape(k, d)  # active rows of each vertex, increasing
    try:
        E = -np.linalg.inv(A[I])  # E[l, :, i]: the edge of vertex l that leaves row I[l, i]
    except np.linalg.LinAlgError:
        return False
    # a nearly singular A_I (unit rows): its inverse is huge, the vertex ill-determined
    if not np.abs(E).max() < 1.0 / SINGULAR_DET:
        return False
    AE = np.matmul(A[None, :, :], E)  # (k, m, d)
    AE[on] = 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        Tm = np.where(AE > 1e-12, S[:, :, None] / AE, np.inf)
    two = np.partition(Tm, 1, axis=1)[:, :2, :]  # (k, 2, d) the two nearest blocking rows
    if not np.all(np.isfinite(two[:, 0, :])):
        return False  # an edge no row blocks: unbounded
    if np.any(two[:, 1, :] - two[:, 0, :] <= EDGEWALK_SEPARATION_REL * (1.0 + two[:, 0, :])):
        return False  # two rows block an edge at once: a degenerate neighbour
    j = np.argmin(Tm, axis=1)  # (k, d) the row that ends each edge
    one = np.uint64(1)
    own = _keys(I)  # (k,)
    nb = own[:, None] - np.left_shift(one, I.astype(np.uint64)) + np.left_shift(one, j.astype(np.uint64))
    srt = np.sort(own)
    pos = np.minimum(np.searchsorted(srt, nb.ravel()), k - 1)
    return bool(np.all(srt[pos] == nb.ravel()))
