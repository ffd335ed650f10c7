"""A V-polytope asked for its vertices and its facets runs Qhull's hull once (issue 14, item 5).

Reference for the values: scipy's ConvexHull called directly on the same points (vertex indices,
facet count of a cube-like point set known by construction).
"""

from __future__ import annotations

import numpy as np
import scipy.spatial
from geom_helpers import rng_for

from invsets import Polytope


def test_vertices_then_facets_build_one_hull(monkeypatch):
    rng = rng_for(1405)
    # the 16 corners of [-1, 1]^4 plus 30 interior points: 16 vertices, 8 facets
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 4)).reshape(4, -1).T
    X = np.vstack([corners, rng.uniform(-0.9, 0.9, (30, 4))])
    X = X[rng.permutation(X.shape[0])]
    ref = scipy.spatial.ConvexHull(X)
    calls = []
    real = scipy.spatial.ConvexHull

    def counting(*args, **kwargs):
        calls.append(kwargs.get("qhull_options"))
        return real(*args, **kwargs)

    monkeypatch.setattr(scipy.spatial, "ConvexHull", counting)
    P = Polytope.from_vertices(X)
    V = P.vertices
    assert P.n_facets == 8
    assert len(calls) == 1, calls
    assert sorted(map(tuple, V)) == sorted(map(tuple, X[ref.vertices]))
    # a second polytope on other points is not served from the memo
    Q = Polytope.from_vertices(X * 2.0)
    assert Q.n_vertices == 16 and Q.n_facets == 8
    assert len(calls) == 2
