"""Volume (Lebesgue measure in ``R^n``) of a polyhedron.

Two independent routes:

``"qhull"`` (default)
    Quickhull triangulation of the vertices (``scipy.spatial.ConvexHull``).
``"cone"``
    Exact cone (pyramid) decomposition over the facets,
    ``vol_d(P) = sum_F dist(c, F) * vol_{d-1}(F) / d`` with ``c`` an interior
    point, applied recursively down to segments (Lasserre's formula), each face
    measured once.  The facet hyperplanes of each face come from Qhull up to
    6-D (cddlib above); no triangulation is involved, so its only error is
    floating-point rounding.  The test suite checks both routes against each
    other and against exact volumes.

Lower-dimensional and empty sets have volume 0; full-dimensional unbounded
sets have volume ``inf``.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ParameterError, SolverError
from ..tolerance import VOLUME_ON_FACET_FLOOR, VOLUME_ON_FACET_REL
from .cddwrap import QHULL_MAX_DIM, v_to_h
from .polytope import Polytope

__all__ = ["volume"]


def volume(P: Polytope, method: str = "qhull") -> float:
    """Volume of ``P`` in ``R^n``.

    Parameters
    ----------
    P : Polytope
    method : {"qhull", "cone"}

    Examples
    --------
    >>> from invsets import Polytope
    >>> import math
    >>> simplex = Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> math.isclose(simplex.volume(), 1 / 6), math.isclose(simplex.volume("cone"), 1 / 6)
    (True, True)
    """
    if method not in ("qhull", "cone"):
        raise ParameterError(f"volume: unknown method {method!r}; choose 'qhull' or 'cone'")
    if P.is_empty or P.dim < P.n:
        return 0.0
    if not P.is_bounded:
        return math.inf
    V = P.vertices
    if P.n == 1:
        return float(V.max() - V.min())
    if method == "qhull":
        from scipy.spatial import ConvexHull, QhullError

        try:
            return float(ConvexHull(V).volume)
        except QhullError as exc:
            raise SolverError(
                f"volume: Qhull could not triangulate the {V.shape[0]} vertices of this "
                f"{P.n}-dimensional set ({str(exc).splitlines()[0]}); try method='cone'"
            ) from None
    return _cone_volume(V)


def _cone_volume(V: np.ndarray) -> float:
    """Lasserre's recursion ``vol_k(F) = sum_G dist(c_F, G) vol_(k-1)(G) / k`` over the facets ``G``
    of each face ``F`` (``c_F`` the mean of its vertices), each face computed once.

    A face is identified by the indices of the vertices of ``V`` on it, and its volume is
    intrinsic, so a face shared by two facets is not measured twice: the plain recursion
    visits a ``(d-j)``-face ``j!`` times (11x slower per dimension on cubes; 2.4 s in 6-D).
    """
    scale = 1.0 + float(np.abs(V).max())
    memo: dict = {}

    def vol(idx: np.ndarray, k: int) -> float:
        key = idx.tobytes()
        if key in memo:
            return memo[key]
        P = V[idx]
        c = P.mean(axis=0)
        X = P - c
        if k == 1:
            # a segment, measured along its direction (that of its point farthest from c)
            u = X[np.argmax(np.linalg.norm(X, axis=1))]
            nu = np.linalg.norm(u)
            t = X @ (u / nu) if nu > 0 else np.zeros(1)
            r = float(t.max() - t.min())
        else:
            _, _, Vt = np.linalg.svd(X, full_matrices=False)
            Y = X @ Vt[:k].T  # coordinates in the face's affine hull, centred at c
            A, b = _facet_planes(Y)
            r = 0.0
            done = set()
            for a, bi in zip(A, b):
                # vertices on the facet: within 1e-9 of its offset from c (a slab 1e-6 thin and
                # 1e3 long keeps its two sides apart), never below the rounding of the vertices
                near = max(VOLUME_ON_FACET_REL * (1.0 + abs(bi)), VOLUME_ON_FACET_FLOOR * scale)
                on = np.abs(Y @ a - bi) <= near
                sub = idx[on]
                if sub.size < k or sub.tobytes() in done:
                    continue  # not a facet, or one already counted (Qhull splits facets)
                done.add(sub.tobytes())
                r += bi * vol(sub, k - 1) / k
        memo[key] = r
        return r

    d = V.shape[1]
    if d == 1:
        return float(V.max() - V.min())
    return float(vol(np.arange(V.shape[0]), d))


def _facet_planes(Y: np.ndarray):
    """Unit normals and offsets ``(A, b)`` of the facets of the full-dimensional ``conv(Y)``.

    Qhull's hyperplanes (one per simplex of its triangulated hull, so a facet can appear several
    times) are accurate to rounding; cddlib's float facets only to about 1e-9, which misplaced
    vertices on facets.  cddlib is used above ``QHULL_MAX_DIM`` and where Qhull fails."""
    from scipy.spatial import ConvexHull, QhullError

    if Y.shape[1] <= QHULL_MAX_DIM:
        try:
            eq = ConvexHull(Y).equations  # n . y + c <= 0 with |n| = 1
            return eq[:, :-1], -eq[:, -1]
        except QhullError:
            pass
    A, b, _, _ = v_to_h(Y)
    norms = np.linalg.norm(A, axis=1)
    return A / norms[:, None], b / norms
