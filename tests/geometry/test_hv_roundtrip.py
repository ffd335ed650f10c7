"""Round trips H -> V -> H and V -> H -> V.

References: the starting representation itself (the round trip must give the
same set), Qhull's vertex list of the generating points, and an LP test of
extremality with HiGHS (a point is a vertex iff it is not a convex
combination of the others).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_cross_polytope, make_cube, make_hexagon, make_simplex
from geom_helpers import assert_same_rows, lp_is_extreme, rng_for
from scipy.spatial import ConvexHull

from invsets import Polytope, assert_polytopes_equal


def _h_copy(P):
    return Polytope(P.A, P.b, P.Ae, P.be)


def _h_to_v_to_h(P):
    Q = Polytope.from_vertices(P.vertices)
    return Q, _h_copy(Q)


@pytest.mark.parametrize(
    "P",
    [
        make_simplex(3, "H"),
        make_cube(4, "H"),
        make_cross_polytope(3, "H"),
        make_hexagon(2.0, "H"),
        Polytope([[1, 0], [-1, 0], [0, 1], [0, -1]], [1, 0, 1, -1]),  # segment y = 1 (implicit)
        Polytope([[-1, 0, 0], [0, -1, 0], [1, 1, 0]], [0, 0, 1], [[0, 0, 1]], [2]),
    ],
    ids=["simplex3", "cube4", "cross3", "hexagon", "segment", "triangle-R3"],
)
def test_h_to_v_to_h_known_sets(P):
    Q, R = _h_to_v_to_h(P)
    assert P.equals(Q) and Q.equals(P) and R.equals(P)
    assert_polytopes_equal(P, Q)
    assert_polytopes_equal(P, R)
    assert (R.n_facets, R.n_equalities, R.dim) == (P.n_facets, P.n_equalities, P.dim)
    assert_same_rows(R.vertices, P.vertices, atol=1e-9)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_h_to_v_to_h_random(d):
    rng = rng_for(700 + d)
    for _ in range(3):
        m = 5 * d
        A = rng.standard_normal((m, d))
        P = Polytope(A, rng.uniform(0.5, 1.5, m))
        P = P & Polytope.box(-3 * np.ones(d), 3 * np.ones(d))  # bounded for sure
        Q, R = _h_to_v_to_h(P)
        # at the default tolerance: seed 704 once gave facets 3.8e-9 inside a vertex (cddlib's
        # V->H with its coarser tolerance), so that P.equals(R) was False
        assert_polytopes_equal(P, Q, atol=1e-9)
        assert_polytopes_equal(P, R, atol=1e-9)
        assert P.equals(R) and R.equals(P)
        assert R.n_facets == P.n_facets
        assert_same_rows(R.vertices, P.vertices, atol=1e-9)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_v_to_h_to_v_random(d):
    rng = rng_for(800 + d)
    for _ in range(3):
        X = rng.standard_normal((3 * d + 2, d))
        P = Polytope.from_vertices(X)
        H = _h_copy(P)
        # reference vertex list: Qhull's extreme points of the cloud
        ref = X[ConvexHull(X).vertices]
        assert_same_rows(P.vertices, ref, atol=1e-12)  # V-form: rows of X, exactly
        # from the facets, through cddlib: its float vertices were off by up to 1.7e-8 in 5-D
        # (seed 805) before they were refined on their active rows
        assert_same_rows(H.vertices, ref, atol=1e-9)
        assert_polytopes_equal(P, H, atol=1e-9)
        assert H.equals(P) and P.equals(H)
        assert H.n_facets == P.n_facets


def test_v_to_h_to_v_drops_interior_and_repeated_points():
    # the square's corners, each twice, plus its centre and edge midpoints
    corners = np.array([[0, 0], [2, 0], [2, 2], [0, 2]], float)
    X = np.vstack([corners, corners, [[1, 1], [1, 0], [2, 1], [0, 1]]])
    P = Polytope.from_vertices(X)
    assert_same_rows(P.vertices, corners, atol=0)
    H = _h_copy(P)
    assert_same_rows(H.vertices, corners, atol=1e-12)
    # LP check of every input point: only the four corners are extreme
    extreme = [i for i in range(4, X.shape[0]) if lp_is_extreme(X[4:], i - 4)]
    assert sorted(extreme) == [4, 5, 6, 7]


@pytest.mark.parametrize("n, k", [(3, 3), (4, 3), (5, 2), (3, 2)])
def test_v_to_h_to_v_flat_clouds(n, k):
    # points on a random k-flat in R^n
    rng = rng_for(60 + 10 * n + k)
    B = np.linalg.qr(rng.standard_normal((n, k)))[0]
    x0 = rng.standard_normal(n)
    Y = rng.standard_normal((2 * k + 3, k))
    X = x0 + Y @ B.T
    P = Polytope.from_vertices(X)
    assert P.dim == k and P.n_equalities == n - k
    H = _h_copy(P)
    assert H.dim == k
    ref = X[ConvexHull(Y).vertices] if k >= 2 else X[[np.argmin(Y), np.argmax(Y)]]
    assert_same_rows(P.vertices, ref, atol=1e-12)
    assert_same_rows(H.vertices, ref, atol=1e-8)
    assert H.equals(P) and P.equals(H)
    # every vertex is extreme by the LP test
    V = P.vertices
    assert all(lp_is_extreme(V, i) for i in range(V.shape[0]))


def test_roundtrip_of_a_single_point_and_the_empty_set():
    p = Polytope.from_vertices([[1.5, -2.0, 0.25]])
    H = _h_copy(p)
    assert H.dim == 0 and np.allclose(H.vertices, [[1.5, -2.0, 0.25]])
    E = Polytope.empty(2)
    Q = Polytope.from_vertices(E.vertices, n=2)
    assert Q.is_empty and _h_copy(E).is_empty
