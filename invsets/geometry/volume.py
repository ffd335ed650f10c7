"""Volume (Lebesgue measure in ``R^n``) of a polyhedron.

Two independent routes:

``"qhull"`` (default)
    Quickhull triangulation of the vertices (``scipy.spatial.ConvexHull``).
``"cone"``
    Exact cone (pyramid) decomposition over the facets from cddlib,
    ``vol_d(P) = sum_F dist(c, F) * vol_{d-1}(F) / d`` with ``c`` an interior
    point, applied recursively down to segments (Lasserre's formula).  Its only
    error is floating-point rounding; the test suite checks both routes against
    each other and against exact volumes.

Lower-dimensional and empty sets have volume 0; full-dimensional unbounded
sets have volume ``inf``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import null_space

from .cddwrap import v_to_h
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
        raise ValueError(f"volume: unknown method {method!r}; choose 'qhull' or 'cone'")
    if P.is_empty or P.dim < P.n:
        return 0.0
    if not P.is_bounded:
        return math.inf
    V = P.vertices
    if P.n == 1:
        return float(V.max() - V.min())
    if method == "qhull":
        from scipy.spatial import ConvexHull

        return float(ConvexHull(V).volume)
    return _cone_volume(V)


def _cone_volume(V: np.ndarray) -> float:
    d = V.shape[1]
    if d == 1:
        return float(V.max() - V.min())
    c = V.mean(axis=0)
    A, b, _, _ = v_to_h(V)
    norms = np.linalg.norm(A, axis=1)
    A, b = A / norms[:, None], b / norms
    eps = 1e-9 * (1.0 + np.abs(V).max())
    total = 0.0
    for a, bi in zip(A, b):
        on = np.abs(V @ a - bi) <= eps
        F = V[on]
        if F.shape[0] < d:
            continue
        basis = null_space(a[None, :])  # d x (d-1), orthonormal
        total += (bi - a @ c) * _cone_volume((F - c) @ basis) / d
    return float(total)
