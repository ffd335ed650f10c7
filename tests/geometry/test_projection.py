"""Orthogonal projection, every method against an independent route.

References:

* for P = conv(X), the projection is conv(X[:, dims]) (linear images of convex
  hulls are convex hulls of the images): built with ``Polytope.from_vertices``
  on the *generating points*, not on anything computed from P;
* hand-eliminated lifted sets (derivations in the tests);
* unbounded sets whose projections follow from one line of algebra.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from geom_helpers import rng_for

from invsets import DimensionError, Polytope, assert_polytopes_equal, project

METHODS = ["fourier", "vertex", "cdd", "auto"]


@pytest.mark.parametrize(
    "d, dims", [(3, [0, 1]), (3, [2]), (4, [1, 3]), (4, [0, 1, 2]), (5, [0, 4]), (5, [3, 1, 2])]
)
def test_random_polytopes_all_methods_agree_with_projected_points(d, dims):
    rng = rng_for(5000 + 10 * d + len(dims))
    X = rng.standard_normal((d + 5, d))
    P = Polytope.from_vertices(X)
    H = Polytope(P.A, P.b, P.Ae, P.be)  # forget the points: the methods work from facets
    ref = Polytope.from_vertices(X[:, dims])
    ref_from_vertices = Polytope.from_vertices(P.vertices[:, dims])
    assert ref.equals(ref_from_vertices)
    for method in METHODS:
        Q = H.project(dims, method=method)
        assert Q.n == len(dims)
        assert_polytopes_equal(Q, ref, atol=1e-7)
        assert Q.n_facets == ref.n_facets, method
    # the V-form of P goes through the same function
    assert_polytopes_equal(P.project(dims), ref, atol=1e-9)


def test_lifted_set_projects_onto_a_hexagon():
    # X = [-1,1]^2, x+ = A x + B u with A = [[1,1],[0,1]], B = (0,1), constraints x in X,
    # x+ in X, |u| <= 1.  Eliminating u: u in [-1,1] and |x2 + u| <= 1 has a solution for
    # every |x2| <= 1, so the projection onto x is X ∩ {|x1 + x2| <= 1}: the hexagon
    # (1,0), (0,1), (-1,1), (-1,0), (0,-1), (1,-1) of area 4 - 2*(1/2) = 3.
    rows = []
    offs = []
    for s in (1, -1):
        rows += [[s, 0, 0], [0, s, 0], [s, s, 0], [0, s, s], [0, 0, s]]
        offs += [1, 1, 1, 1, 1]
    L = Polytope(rows, offs)
    hexagon = Polytope.from_vertices([[1, 0], [0, 1], [-1, 1], [-1, 0], [0, -1], [1, -1]])
    for method in METHODS:
        Q = L.project([0, 1], method=method)
        assert_polytopes_equal(Q, hexagon)
        assert Q.n_facets == 6 and Q.n_vertices == 6
        assert Q.volume() == pytest.approx(3.0)
    # onto (x2, u): x1 in [-1,1] with |x1 + x2| <= 1 exists for |x2| <= 1, so the set is
    # {|x2| <= 1, |u| <= 1, |x2 + u| <= 1}, again of area 3
    for method in METHODS:
        Q = L.project([1, 2], method=method)
        assert Q.n_facets == 6 and Q.volume() == pytest.approx(3.0)
        assert Q.contains([1, -1]) and not Q.contains([0.9, 0.2])


def test_feedback_lifted_set():
    # {(x, u) : x in X, K x + u in U} with X = [-1,1]^2, U = [-1/2, 1/2], K = (0.3, -0.2):
    # u can always be chosen as -K x, so the projection onto x is X; onto u it is
    # U ⊕ (-K X) = [-1/2 - 0.5, 1/2 + 0.5] = [-1, 1] (|K|_1 = 0.5 on the unit box)
    K = np.array([[0.3, -0.2]])
    X = Polytope.box([-1, -1], [1, 1])
    U = Polytope.box([-0.5], [0.5])
    A = np.vstack([np.hstack([X.A, np.zeros((4, 1))]), np.hstack([U.A @ K, U.A])])
    b = np.concatenate([X.b, U.b])
    L = Polytope(A, b)
    for method in METHODS:
        assert_polytopes_equal(L.project([0, 1], method=method), X)
        assert_polytopes_equal(L.project([2], method=method), Polytope.box([-1], [1]))


def test_lifted_set_with_equalities_gives_the_linear_image():
    # {(x, y) : x in [-1,1]^2, y = M x}: projection onto y is M [-1,1]^2, the parallelogram
    # with vertices M (+-1, +-1), of area |det M| * 4
    M = np.array([[1.0, 2.0], [0.0, 1.0]])
    X = Polytope.box([-1, -1], [1, 1])
    L = Polytope(np.hstack([X.A, np.zeros((4, 2))]), X.b, np.hstack([M, -np.eye(2)]), np.zeros(2))
    corners = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]]) @ M.T
    ref = Polytope.from_vertices(corners)
    for method in METHODS:
        Q = L.project([2, 3], method=method)
        assert_polytopes_equal(Q, ref)
        assert Q.volume() == pytest.approx(4 * abs(np.linalg.det(M)))


def test_projection_of_a_half_space_is_the_whole_space():
    # x1 + 2 x2 + 3 x3 <= 1: x3 can be taken as negative as needed
    H = Polytope([[1, 2, 3]], [1])
    for method in ("fourier", "cdd", "auto"):
        Q = H.project([0, 1], method=method)
        assert Q.equals(Polytope.full(2)) and Q.n_facets == 0
        assert not Q.is_bounded


def test_projection_of_an_unbounded_wedge():
    # x1 + 2 x2 + 3 x3 <= 1 and x3 >= 0: the smallest x3 is 0, leaving x1 + 2 x2 <= 1
    W = Polytope([[1, 2, 3], [0, 0, -1]], [1, 0])
    ref = Polytope([[1, 2]], [1])
    for method in ("fourier", "cdd", "auto"):
        Q = W.project([0, 1], method=method)
        assert Q.equals(ref) and ref.equals(Q)
        assert Q.n_facets == 1 and not Q.is_bounded
    # onto x3 alone: any x3 >= 0 (x1 free to compensate)
    for method in ("fourier", "cdd"):
        assert W.project([2], method=method).equals(Polytope([[-1]], [0]))


def test_projection_of_an_unbounded_prism_keeps_the_bounded_part():
    # the triangle {x >= 0, y >= 0, x + y <= 1} times a free coordinate z
    T = Polytope([[-1, 0, 0], [0, -1, 0], [1, 1, 0]], [0, 0, 1])
    assert not T.is_bounded
    ref = Polytope.from_vertices([[0, 0], [1, 0], [0, 1]])
    for method in ("fourier", "cdd", "auto"):
        Q = T.project([0, 1], method=method)
        assert_polytopes_equal(Q, ref)
        assert Q.is_bounded and Q.n_vertices == 3


def test_projection_where_the_kept_coordinates_are_unconstrained():
    # |x3| <= 1 constrains only the eliminated coordinate: the projection onto (x1, x2) is R^2
    S = Polytope([[0, 0, 1], [0, 0, -1]], [1, 1])
    for method in ("fourier", "cdd", "auto"):
        Q = S.project([0, 1], method=method)
        assert Q.equals(Polytope.full(2)) and Q.n_facets == 0
    # and a box in (x1, x2) times a free x3, projected onto x3: R
    B = Polytope([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], [1, 1, 1, 1])
    for method in ("fourier", "cdd", "auto"):
        assert B.project([2], method=method).equals(Polytope.full(1))


def test_projection_of_flat_and_empty_sets():
    seg = Polytope.from_vertices([[0, 0, 0], [1, 2, 3]])
    for method in ("fourier", "vertex", "cdd"):
        Q = Polytope(seg.A, seg.b, seg.Ae, seg.be).project([1, 2], method=method)
        assert_polytopes_equal(Q, Polytope.from_vertices([[0, 0], [2, 3]]))
        assert Q.dim == 1
    E = Polytope.empty(4)
    for method in METHODS:
        Q = E.project([0, 2], method=method)
        assert Q.is_empty and Q.n == 2
    # an empty set whose emptiness only shows after elimination
    E2 = Polytope([[1, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1]], [-1, 0, 0, 5])
    for method in ("fourier", "cdd", "auto"):
        assert E2.project([2], method=method).is_empty


def test_projection_respects_the_order_of_dims():
    B = Polytope.box([0, 10, 20], [1, 11, 21])
    for method in METHODS:
        assert B.project([2, 0], method=method).equals(Polytope.box([20, 0], [21, 1]))


def test_projection_onto_all_coordinates_is_the_identity_up_to_order():
    P = Polytope.from_vertices([[0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 3]])
    for method in METHODS:
        Q = P.project([2, 0, 1], method=method)
        assert_polytopes_equal(
            Q, Polytope.from_vertices([[0, 0, 0], [0, 1, 0], [0, 0, 2], [3, 0, 0]])
        )


def test_rotated_cube_shadow():
    # the unit cube [-1,1]^3 rotated so that a body diagonal is the z axis projects onto
    # the (x, y) plane as a regular hexagon with circumradius sqrt(2) * sqrt(2/3) ... computed
    # here from the rotated corners themselves (their convex hull in the plane)
    import itertools

    C = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    z = np.ones(3) / math.sqrt(3)
    x = np.array([1.0, -1.0, 0]) / math.sqrt(2)
    y = np.cross(z, x)
    R = np.vstack([x, y, z])
    P = Polytope.box(-np.ones(3), np.ones(3)).affine_map(R)
    ref = Polytope.from_vertices((C @ R.T)[:, :2])
    for method in METHODS:
        Q = P.project([0, 1], method=method)
        assert_polytopes_equal(Q, ref)
        assert Q.n_vertices == 6
        # regular hexagon: the shadow's 6 outer corners are at distance 2*sqrt(2/3)
        assert np.allclose(np.linalg.norm(Q.vertices, axis=1), 2 * math.sqrt(2 / 3))


def test_module_function_and_bad_arguments():
    P = Polytope.box([0, 0, 0], [1, 1, 1])
    assert project(P, [1]).equals(Polytope.box([0], [1]))
    with pytest.raises(DimensionError):
        P.project([0, 0])
    with pytest.raises(DimensionError):
        P.project([3])
    with pytest.raises(DimensionError):
        P.project([])
    with pytest.raises(ValueError):
        P.project([0], method="simplex")
    from invsets import UnboundedSetError

    with pytest.raises(UnboundedSetError):
        Polytope([[1, 0, 0]], [1]).project([0], method="vertex")


@pytest.mark.parametrize("nx, nu", [(2, 1), (3, 2), (3, 1)])
def test_random_feedback_lifted_sets(nx, nu):
    # L = {(x, u) : x in X, K x + u in U}.  Onto x: X (take u = c - K x, c in U).  Onto u:
    # U ⊕ (-K X) = conv{c - K v : c vertex of U, v generating point of X}.
    rng = rng_for(6100 + 10 * nx + nu)
    Xpts = rng.standard_normal((nx + 4, nx))
    X = Polytope.from_vertices(Xpts)
    U = Polytope.box(-np.ones(nu), np.ones(nu))
    K = rng.standard_normal((nu, nx))
    A = np.vstack([np.hstack([X.A, np.zeros((X.A.shape[0], nu))]), np.hstack([U.A @ K, U.A])])
    b = np.concatenate([X.b, U.b])
    L = Polytope(A, b)
    ref_u = Polytope.from_vertices(
        (U.vertices[:, None, :] - (Xpts @ K.T)[None, :, :]).reshape(-1, nu)
    )
    x_dims, u_dims = list(range(nx)), list(range(nx, nx + nu))
    for method in METHODS:
        assert_polytopes_equal(L.project(x_dims, method=method), X, atol=1e-7)
        Qu = L.project(u_dims, method=method)
        assert_polytopes_equal(Qu, ref_u, atol=1e-7)
        assert Qu.n_facets == ref_u.n_facets


def test_auto_eliminates_one_variable_by_fourier_and_agrees_with_the_vertex_route(monkeypatch):
    """``auto`` uses Fourier-Motzkin for one elimination (a 7-D 𝒯 with 5831 vertices took 31 s and
    then failed in cddlib by the vertex route); the answer is the vertex route's."""
    import invsets.geometry.projection as proj

    rng = np.random.default_rng(11)
    A = rng.standard_normal((40, 4))
    P = Polytope(A / np.linalg.norm(A, axis=1)[:, None], rng.uniform(1, 2, 40))
    calls = []
    orig = proj._project_fourier
    monkeypatch.setattr(proj, "_project_fourier", lambda P, dims: calls.append(dims) or orig(P, dims))
    Q = P.project([0, 1, 3])
    assert calls == [[0, 1, 3]]
    assert Q.equals(P.project([0, 1, 3], method="vertex"))
