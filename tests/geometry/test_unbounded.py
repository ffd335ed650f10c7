"""Unbounded polyhedra: half-planes, strips, cones, preimages under singular maps.

References: the generators are derived by hand.  For a polyhedron
``P = conv(V) + cone(R) + span(L)`` the tests check the defining property
directly -- every ``v + s r + t l`` (s >= 0) lies in P, the rays and lines are
recession directions of the inequalities (``A r <= 0``, ``A l = 0``) -- and
compare the spanned cones with the hand-derived ones.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from geom_helpers import rng_for

from invsets import Polytope, UnboundedSetError


def _span(M):
    """Orthogonal projector onto the row space of M (0 for no rows)."""
    M = np.atleast_2d(np.asarray(M, float))
    if M.size == 0:
        return 0.0
    Q, _ = np.linalg.qr(M.T)
    return Q @ Q.T


def _check_generators(P, lines, ray_cone):
    """Lines span the given space; rays (mod lines) generate the given cone (by membership)."""
    V, R, L = P.generators()
    assert V.shape[0] >= 1, (
        "a non-empty polyhedron needs at least one point in its V-representation"
    )
    assert np.allclose(_span(L), _span(lines)) if len(lines) else L.shape[0] == 0
    M = P.minimal()
    A = M.A
    # rays and lines are recession directions
    if R.shape[0]:
        assert np.all(R @ A.T <= 1e-9)
    if L.shape[0]:
        assert np.allclose(L @ A.T, 0, atol=1e-9)
        if M.Ae.shape[0]:
            assert np.allclose(L @ M.Ae.T, 0, atol=1e-9)
    # every generator combination is in P
    for v in V:
        assert P.contains(v)
        for r in R:
            assert P.contains(v + 7.5 * r)
        for line in L:
            assert P.contains(v + 11.0 * line) and P.contains(v - 11.0 * line)
    # the rays, modulo the lines, are the hand-derived extreme rays (up to positive scale)
    if ray_cone is not None:
        proj = np.eye(P.n) - (_span(L) if L.shape[0] else 0.0)
        got = {
            tuple(np.round(r / np.linalg.norm(r), 9))
            for r in (R @ proj)
            if np.linalg.norm(r) > 1e-12
        }
        want = {tuple(np.round(np.asarray(r, float) / np.linalg.norm(r), 9)) for r in ray_cone}
        assert got == want


def test_half_plane(half_plane):
    H = half_plane  # x1 + x2 <= 1
    assert not H.is_bounded and H.dim == 2 and H.n_facets == 1
    with pytest.raises(UnboundedSetError):
        _ = H.vertices
    with pytest.raises(UnboundedSetError):
        _ = H.n_vertices
    # lines: the boundary direction (1, -1); ray: the inward normal (-1, -1)
    _check_generators(H, lines=[[1, -1]], ray_cone=[[-1, -1]])
    assert H.volume() == math.inf and H.volume("cone") == math.inf
    assert H.support([1, 1]) == pytest.approx(1.0)
    assert H.support([1, 0]) == math.inf
    c, r = H.chebyshev_center()
    assert r == math.inf and H.contains(c)


def test_strip():
    S = Polytope([[1, 0], [-1, 0]], [1, 2])  # -2 <= x <= 1, y free
    assert not S.is_bounded and S.n_facets == 2
    with pytest.raises(UnboundedSetError):
        _ = S.vertices
    _check_generators(S, lines=[[0, 1]], ray_cone=[])
    V, R, L = S.generators()
    assert R.shape[0] == 0
    assert S.volume() == math.inf
    c, r = S.chebyshev_center()
    assert r == pytest.approx(1.5) and c[0] == pytest.approx(-0.5)


def test_preimage_under_a_singular_map_is_a_strip():
    # {x : x1 + x2 in [-1, 1]}: the map [1 1] has the null space (1, -1)
    Q = Polytope.box([-1], [1]).preimage([[1, 1]])
    assert Q.n == 2 and not Q.is_bounded
    with pytest.raises(UnboundedSetError):
        _ = Q.vertices
    _check_generators(Q, lines=[[1, -1]], ray_cone=[])
    assert Q.volume() == math.inf
    assert Q.contains([100.0, -99.5]) and not Q.contains([1.0, 0.5])


def test_preimage_of_a_cube_under_a_rank_deficient_square_map():
    # M maps R^3 onto the plane x3 = 0 (third column zero): the preimage is a prism along e3
    C = Polytope.box(-np.ones(3), np.ones(3))
    M = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 0]])
    Q = C.preimage(M)
    assert not Q.is_bounded and Q.dim == 3 and Q.n_facets == 4
    _check_generators(Q, lines=[[0, 0, 1]], ray_cone=[])
    assert Q.volume() == math.inf


def test_quadrant_cone_has_its_apex_as_vertex():
    # x >= 0, y >= 0: V = {origin}, rays e1 and e2, no line (homogeneous system)
    K = Polytope([[-1, 0], [0, -1]], [0, 0])
    assert not K.is_bounded
    V, R, L = K.generators()
    assert V.shape == (1, 2) and np.allclose(V, 0)
    _check_generators(K, lines=[], ray_cone=[[1, 0], [0, 1]])
    # support in a direction of the polar cone: attained at the apex
    assert K.support([-1, -2]) == pytest.approx(0.0)
    assert K.support([1, -1]) == math.inf


def test_support_of_a_cone_is_the_same_before_and_after_enumeration():
    # support() has two routes (LP, and generators when known); both must agree
    K1 = Polytope([[-1, 0, 0], [0, -1, 0], [0, 0, -1]], [0, 0, 0])
    K2 = Polytope([[-1, 0, 0], [0, -1, 0], [0, 0, -1]], [0, 0, 0])
    K2.generators()
    for d in ([-1, -1, -1], [-1, 0, -2], [1, -1, -1], [0, 0, 0]):
        assert K1.support(d) == K2.support(d)


def test_whole_space_and_lines():
    W = Polytope.full(2)
    V, R, L = W.generators()
    assert V.shape[0] == 1 and R.shape[0] == 0 and np.allclose(_span(L), np.eye(2))
    assert not W.is_bounded and W.volume() == math.inf and W.n_facets == 0
    assert W.support([1, 2]) == math.inf
    # a line in R^2 is unbounded and flat: volume 0, not inf
    line = Polytope(np.zeros((0, 2)), [], [[1, 1]], [1])
    assert not line.is_bounded and line.dim == 1 and line.n_equalities == 1
    _check_generators(line, lines=[[1, -1]], ray_cone=[])
    assert line.volume() == 0.0
    # a ray in R^2: x >= 0, y = 0
    ray = Polytope([[-1, 0]], [0], [[0, 1]], [0])
    _check_generators(ray, lines=[], ray_cone=[[1, 0]])
    assert ray.volume() == 0.0 and ray.dim == 1


def test_unbounded_sets_in_higher_dimensions():
    # the cone {x : x_1 >= |x_i| for i > 1} in R^4 (apex 0) shifted by t; and a slab
    t = np.array([1.0, -2.0, 0.5, 3.0])
    rows = []
    for i in range(1, 4):
        for s in (1, -1):
            r = np.zeros(4)
            r[0], r[i] = -1, s
            rows.append(r)
    A = np.array(rows)
    K = Polytope(A, A @ t)
    assert not K.is_bounded and K.n_facets == 6
    rays = [[1, a, b, c] for a in (1, -1) for b in (1, -1) for c in (1, -1)]
    _check_generators(K, lines=[], ray_cone=rays)
    V, _, _ = K.generators()
    assert np.allclose(V, t)  # the apex
    with pytest.raises(UnboundedSetError):
        _ = K.vertices
    assert K.volume() == math.inf


@pytest.mark.parametrize("n", [2, 3, 4])
def test_unbounded_random_systems_report_rays_consistently(n):
    # rows with normals confined to a half-space {a_1 > 0}: then -e_1 is a recession direction
    rng = rng_for(77 + n)
    A = rng.standard_normal((4 * n, n))
    A[:, 0] = np.abs(A[:, 0]) + 0.1
    b = rng.uniform(0.5, 2.0, 4 * n)
    P = Polytope(A, b)
    assert not P.is_bounded
    with pytest.raises(UnboundedSetError):
        _ = P.vertices
    V, R, L = P.generators()
    assert V.shape[0] >= 1 and R.shape[0] + L.shape[0] >= 1
    assert P.contains(V).all()
    far = V[0] - 1e3 * np.eye(n)[0]
    assert P.contains(far)
    assert P.volume() == math.inf
    assert P.support(-np.eye(n)[0]) == math.inf
    # bounded after intersecting with a box
    B = P & Polytope.box(-5 * np.ones(n), 5 * np.ones(n))
    assert B.is_bounded and B.n_vertices >= n + 1


def test_unbounded_set_intersected_with_box_becomes_bounded(half_plane):
    B = half_plane & Polytope.box([-2, -2], [2, 2])
    # x1 + x2 <= 1 cuts the corner (2, 2): vertices (-2,-2), (2,-2), (2,-1), (-1,2), (-2,2)
    assert B.is_bounded and B.n_vertices == 5 and B.n_facets == 5
    assert B.volume() == pytest.approx(16 - 4.5)
