"""Vertices of a polygon from its irredundant rows, by the angular order of the normals.

In the plane, every irredundant row of a bounded polygon ``{x : A x <= b}`` carries exactly one
edge, and the edges follow each other in the angular order of their outward normals: vertex
``i`` is the intersection of the rows ``i`` and ``i + 1`` of that order.  So once the rows are
known to be irredundant (a canonical form of :func:`~invsets.geometry.redundancy.minimal_hrep`,
whose rows are certified), the vertices cost a sort and ``m`` 2 x 2 solves, with no vertex
enumeration code at all.

Nothing is taken on trust: the result is returned only when it proves itself.  Every point must
satisfy every row (to :data:`~invsets.tolerance.VERTEX_FEAS_REL`) and every edge must run the
right way along its row (the chain ``v_0, v_1, ...`` turns with the normals).  Then the closed
chain is a convex polygon whose edges lie on the rows of the set with the rows' own outward
normals, and the intersection of those half-planes is the set itself: ``conv(V) = P``.  A row
that is in fact redundant, two rows too close to parallel to intersect accurately
(:data:`~invsets.tolerance.PLANAR_MIN_GAP`), an unbounded set (a gap of at least π between
consecutive normals) or any rounding trouble make the function return ``None``, and the caller
takes the general route (cddlib, checked by Qhull).
"""

from __future__ import annotations

import numpy as np

from ..tolerance import PLANAR_MIN_GAP, VERTEX_FEAS_REL

__all__ = ["polygon_vertices", "merge_consecutive"]


def polygon_vertices(A, b):
    """Vertices (in counter-clockwise order) of the bounded polygon ``{x : A x <= b}`` in R²
    whose rows ``A`` (unit normals, shape ``(m, 2)``) are irredundant, or ``None`` when the
    result would not be proved (module docstring) -- the caller then uses the general route.

    >>> import numpy as np
    >>> A = np.array([[1.0, 0], [0, 1], [-1, 0], [0, -1]])
    >>> polygon_vertices(A, np.array([1.0, 2, 3, 4])).tolist()
    [[1.0, -4.0], [1.0, 2.0], [-3.0, 2.0], [-3.0, -4.0]]
    """
    m = A.shape[0]
    if m < 3 or A.shape[1] != 2:
        return None
    ang = np.arctan2(A[:, 1], A[:, 0])
    order = np.argsort(ang)
    A, b, ang = A[order], b[order], ang[order]
    nxt = np.arange(1, m + 1)
    nxt[-1] = 0  # the next row in the cycle (index arrays: np.roll costs 5x more)
    gaps = np.diff(ang, append=ang[0] + 2.0 * np.pi)
    # a gap of pi or more between consecutive normals: unbounded (or a strip); a tiny gap: two
    # nearly parallel rows whose intersection rounding would spoil
    if not (gaps.max() < np.pi - PLANAR_MIN_GAP and gaps.min() > PLANAR_MIN_GAP):
        return None
    A1, b1 = A[nxt], b[nxt]
    det = A[:, 0] * A1[:, 1] - A[:, 1] * A1[:, 0]  # sin(gap) > 0
    V = np.empty((m, 2))
    V[:, 0] = (b * A1[:, 1] - b1 * A[:, 1]) / det
    V[:, 1] = (A[:, 0] * b1 - A1[:, 0] * b) / det
    scale = 1.0 + float(np.abs(V).max())
    if not np.all(np.isfinite(V)):
        return None
    # every point in the set (each lies on its own two rows by construction); in place: a second
    # m x m temporary costs ~1 ms of page faults at 320 rows (glibc trims the heap after each)
    M = V @ A.T
    M -= b
    if M.max() > VERTEX_FEAS_REL * scale:
        return None
    # the edge on row i + 1 runs from V[i] to V[i + 1] along the row's direction (its normal
    # turned by +90 degrees): a redundant row would give an edge of negative length
    E = V[nxt] - V
    along = E[:, 0] * -A1[:, 1] + E[:, 1] * A1[:, 0]
    if along.min() < -VERTEX_FEAS_REL * scale:
        return None
    return V


def merge_consecutive(V, rel: float):
    """The vertices ``V`` of a convex polygon in cyclic order with each run of points closer than
    ``rel`` merged into one -- after scaling each coordinate by ``1 + max |V[:, k]|``, as
    :func:`invsets.geometry.qhull._unique_points` does for any point set.  On a convex polygon
    points that close can only be neighbours in the cyclic order (a run between two of them is
    as short), so comparing each vertex with the next does the work of a k-d tree.

    >>> import numpy as np
    >>> merge_consecutive(np.array([[0.0, 0], [1, 0], [1, 1e-13], [0, 1]]), 1e-9).tolist()
    [[0.0, 0.0], [1.0, 1e-13], [0.0, 1.0]]
    """
    k = V.shape[0]
    if k <= 1:
        return V
    S = V / (1.0 + np.abs(V).max(axis=0))
    nxt = np.arange(1, k + 1)
    nxt[-1] = 0
    D = S[nxt] - S
    same = np.einsum("ij,ij->i", D, D) <= rel * rel  # vertex i coincides with vertex i + 1
    if same.all():
        return V[:1]
    return V[~same]
