"""Lower-dimensional and empty sets.

References: the affine hulls are written down by hand (the segment from
(0,0) to (1,1) lies on x - y = 0, the triangle in R^3 on z = 1, ...), and the
implicit equalities of an inequality system are also found with cddlib's own
``implicit_linearity_rows`` (an independent route, called directly).
"""

from __future__ import annotations

import math

import cdd
import numpy as np
import pytest
from geom_helpers import assert_same_rows, cdd_canonical, cdd_matrix, rng_for

from invsets import EmptySetError, Polytope


def _normal_space(Ae):
    """Orthogonal projector onto the row space of Ae."""
    Q, _ = np.linalg.qr(np.asarray(Ae, float).T)
    return Q @ Q.T


def test_segment_in_the_plane(segment_r2):
    S = segment_r2
    assert (S.n, S.dim, S.n_facets, S.n_equalities, S.n_vertices) == (2, 1, 2, 1, 2)
    assert not S.is_full_dim
    assert S.volume() == 0.0 and S.volume("cone") == 0.0
    M = S.minimal()
    # the equality row spans the normal (1, -1)/sqrt(2) of the line y = x, offset 0
    assert np.allclose(_normal_space(M.Ae), np.array([[1, -1], [-1, 1]]) / 2)
    assert np.allclose(M.Ae @ np.array([0.3, 0.3]), M.be)
    assert_same_rows(S.vertices, [[0, 0], [1, 1]], atol=1e-12)
    assert S.contains([0.25, 0.25]) and not S.contains([0.25, 0.26]) and not S.contains([1.1, 1.1])


def test_segment_given_by_inequalities_only():
    # 0 <= x <= 2, y <= 1 and -y <= -1: y = 1 is implicit
    S = Polytope([[1, 0], [-1, 0], [0, 1], [0, -1]], [2, 0, 1, -1])
    assert (S.dim, S.n_facets, S.n_equalities) == (1, 2, 1)
    M = S.minimal()
    assert np.allclose(_normal_space(M.Ae), [[0, 0], [0, 1]])
    assert np.allclose(M.Ae @ [7.0, 1.0], M.be)  # any point with y = 1
    assert_same_rows(S.vertices, [[0, 1], [2, 1]], atol=1e-12)
    assert S.volume() == 0.0


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_implicit_equality_pair_is_detected(n):
    # x_0 <= 1 and -x_0 <= -1 inside the box [-1, 2]^n: the set is {x_0 = 1} x [-1, 2]^(n-1)
    A = np.vstack([np.eye(n)[:1], -np.eye(n)[:1], np.eye(n), -np.eye(n)])
    b = np.concatenate([[1.0, -1.0], 2 * np.ones(n), np.ones(n)])
    P = Polytope(A, b)
    assert P.n_equalities == 1
    assert P.dim == n - 1
    assert P.n_facets == 2 * (n - 1)
    M = P.minimal()
    assert np.allclose(_normal_space(M.Ae), np.diag(np.eye(n)[0]))
    assert np.allclose(M.Ae @ np.r_[1.0, np.zeros(n - 1)], M.be)
    # independent route: cddlib's canonical form has the same numbers of rows
    assert cdd_canonical(A, b) == (2 * (n - 1), 1)


def test_implicit_equalities_match_cddlib_on_random_flat_systems():
    rng = rng_for(424242)
    for trial in range(6):
        n = 2 + trial % 3
        k = 1 + trial % 2  # number of hidden equalities
        if k >= n:
            k = n - 1
        E = rng.standard_normal((k, n))
        x0 = rng.standard_normal(n)
        rows = [np.eye(n), -np.eye(n)]
        offs = [x0 + 3, -x0 + 3]
        # each hidden equality e @ x = e @ x0 as a pair of inequalities, the second one scaled
        rows += [E, -2.5 * E]
        offs += [E @ x0, -2.5 * (E @ x0)]
        A, b = np.vstack(rows), np.concatenate(offs)
        P = Polytope(A, b)
        lin = cdd.implicit_linearity_rows(cdd_matrix(A, b))
        assert len(lin) == 2 * k  # both rows of each pair
        assert P.n_equalities == k
        assert P.dim == n - k
        assert P.n_facets == cdd_canonical(A, b)[0]
        assert P.contains(x0)
        # the equality rows span the hidden normals
        assert np.allclose(_normal_space(P.minimal().Ae), _normal_space(E), atol=1e-9)


def test_triangle_in_space(triangle_r3):
    T = triangle_r3
    assert (T.n, T.dim, T.n_facets, T.n_equalities, T.n_vertices) == (3, 2, 3, 1, 3)
    M = T.minimal()
    assert np.allclose(_normal_space(M.Ae), np.diag([0, 0, 1]))
    assert np.allclose(M.Ae @ [5, 5, 1], M.be)
    assert T.volume() == 0.0 and T.volume("cone") == 0.0
    # area of the triangle within its plane: its Chebyshev radius is the inradius
    # (legs 1, 1, hypotenuse sqrt 2: r = (1 + 1 - sqrt 2)/2)
    c, r = T.chebyshev_center()
    assert r == pytest.approx((2 - math.sqrt(2)) / 2, rel=1e-9)
    assert c[2] == pytest.approx(1.0)
    assert T.contains([0.2, 0.2, 1.0]) and not T.contains([0.2, 0.2, 1.001])


def test_triangle_in_space_given_in_h_form():
    T = Polytope([[-1, 0, 0], [0, -1, 0], [1, 1, 0]], [0, 0, 1], [[0, 0, 2]], [4])  # z = 2
    assert (T.dim, T.n_facets, T.n_equalities) == (2, 3, 1)
    assert_same_rows(T.vertices, [[0, 0, 2], [1, 0, 2], [0, 1, 2]], atol=1e-12)


@pytest.mark.parametrize(
    "P, point",
    [
        (Polytope.from_vertices([[0.5, -2.0]]), [0.5, -2.0]),
        (Polytope.from_vertices([[1, 1], [1, 1], [1, 1]]), [1, 1]),  # a repeated point
        (Polytope.box([1, 2, 3], [1, 2, 3]), [1, 2, 3]),
        # x >= 0, y >= 0, x + y <= 0: only the origin
        (Polytope([[-1, 0], [0, -1], [1, 1]], [0, 0, 0]), [0, 0]),
        (Polytope(np.zeros((0, 2)), [], [[1, 0], [0, 1]], [3, -4]), [3, -4]),
    ],
    ids=["V", "repeated", "box", "three-rows", "equalities"],
)
def test_single_point(P, point):
    assert P.dim == 0 and P.n_facets == 0 and P.n_equalities == P.n
    assert P.is_bounded and not P.is_empty
    assert_same_rows(P.vertices, [point], atol=1e-12)
    assert P.volume() == 0.0 and P.volume("cone") == 0.0
    c, r = P.chebyshev_center()
    assert np.allclose(c, point) and r == 0.0
    assert P.contains(point)
    assert not P.contains(np.asarray(point, float) + 1e-3)


@pytest.mark.parametrize(
    "E",
    [
        Polytope.empty(2),
        Polytope([[1, 0], [-1, 0]], [0, -1]),  # x <= 0 and x >= 1
        Polytope([[1, 1], [-1, 0], [0, -1]], [-0.5, 0, 0]),  # x, y >= 0 and x + y <= -1/2
        Polytope.box([0, 0], [-1, 1]),  # lo > hi
        Polytope.from_vertices(np.zeros((0, 2))),
        Polytope(np.zeros((0, 2)), [], [[1, 0], [2, 0]], [1, 3]),  # x = 1 and x = 1.5
        Polytope([[0, 0]], [-1]),  # 0 <= -1
        Polytope.box([0, 0], [1, 1]) & Polytope.box([2, 2], [3, 3]),
    ],
    ids=[
        "empty()",
        "rows",
        "triangle-below",
        "box-lo>hi",
        "no-points",
        "equalities",
        "zero-row",
        "disjoint",
    ],
)
def test_empty_sets(E):
    assert E.is_empty
    assert E.dim == -1
    assert E.n_vertices == 0 and E.vertices.shape == (0, 2)
    assert E.n_facets == 0
    assert E.volume() == 0.0 and E.volume("cone") == 0.0
    assert E.is_bounded
    assert not E.contains([0.0, 0.0])
    assert not np.any(E.contains(np.zeros((3, 2))))
    assert E.support([1.0, 0.0]) == -math.inf
    with pytest.raises(EmptySetError):
        E.chebyshev_center()
    assert E.equals(Polytope.empty(2))


def test_empty_sets_interact_correctly(unit_box):
    E = Polytope.empty(2)
    assert E.issubset(unit_box) and not unit_box.issubset(E)
    assert (E & unit_box).is_empty
    assert (E + unit_box).is_empty
    assert (E - unit_box).is_empty
    # P - {} is the whole space by the definition {x : x + q in P for all q in {}}
    W = unit_box - E
    assert not W.is_bounded and W.contains([1e6, -1e6])
    assert E.affine_map([[1, 2]]).is_empty and E.affine_map([[1, 2]]).n == 1
    assert E.project([1]).is_empty
    assert unit_box.convex_hull(E).equals(unit_box)


def test_nearly_flat_is_still_full_dimensional():
    # a 1e-4-thin rectangle is well above the tolerance (1e-9): full-dimensional, 4 facets
    P = Polytope.box([0, 0], [1, 1e-4])
    assert P.dim == 2 and P.n_facets == 4
    assert P.volume() == pytest.approx(1e-4, rel=1e-9)


def test_flat_set_in_five_dimensions_from_vertices():
    # four random points span a 3-flat in R^5
    rng = rng_for(5150)
    V = rng.standard_normal((4, 5))
    P = Polytope.from_vertices(V)
    assert P.dim == 3 and P.n_equalities == 2 and P.n_facets == 4 and P.n_vertices == 4
    assert P.contains(V.mean(axis=0)) and P.contains(V).all()
    assert P.volume() == 0.0
    M = P.minimal()
    # equalities hold on every generating point
    assert np.allclose(V @ M.Ae.T, M.be)
