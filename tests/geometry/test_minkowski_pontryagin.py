"""Minkowski sums and Pontryagin differences.

References (by hand, from the definitions P ⊕ Q = {p + q} and
P ⊖ Q = {x : x + Q ⊆ P}):

* boxes: [a, b] ⊕ [c, d] = [a + c, b + d] and [a, b] ⊖ [c, d] = [a - c, b - d]
  (coordinatewise; empty when some a_i - c_i > b_i - d_i);
* for convex P: P ⊕ P = 2P; for bounded full-dimensional P: P ⊖ P = {0}
  (x + P ⊆ P forces h_P(u) + u.x <= h_P(u) for all u, i.e. x = 0);
* (P ⊖ Q) ⊕ Q ⊆ P always; (P ⊕ Q) ⊖ Q = P for convex P;
* the Minkowski sum of conv(X) and conv(Y) is conv{x + y} (built from the
  generating points, not from the sets' vertex lists).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_hexagon
from geom_helpers import rng_for

from invsets import Polytope, assert_polytopes_equal, minkowski_sum, pontryagin_difference


def _random_box(rng, n, width=(0.5, 3.0)):
    lo = rng.uniform(-2, 2, n)
    return lo, lo + rng.uniform(*width, n)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_box_identities(n):
    rng = rng_for(300 + n)
    for _ in range(4):
        a, b = _random_box(rng, n)
        c, d = _random_box(rng, n, width=(0.1, 0.4))
        c, d = c / 4, d / 4
        P, Q = Polytope.box(a, b), Polytope.box(c, d)
        S = P + Q
        assert_polytopes_equal(S, Polytope.box(a + c, b + d))
        assert S.n_facets == 2 * n and S.n_vertices == 2**n
        D = P - Q
        assert np.all(b - d > a - c)  # widths 0.5..3 vs at most 0.1: non-empty by construction
        assert_polytopes_equal(D, Polytope.box(a - c, b - d))
        # the function forms are the same operations
        assert minkowski_sum(P, Q).equals(S) and pontryagin_difference(P, Q).equals(D)
        assert (D + Q).issubset(P)
        assert_polytopes_equal(S - Q, P)


def test_box_difference_empty_and_degenerate():
    P = Polytope.box([0, 0], [1, 1])
    assert (P - Polytope.box([0, 0], [2, 0.5])).is_empty  # too wide in x
    # exactly as wide: the difference is a segment {0} x [0, 0.5]
    D = P - Polytope.box([0, 0], [1, 0.5])
    assert D.dim == 1 and D.equals(Polytope.from_vertices([[0, 0], [0, 0.5]]))
    # as large as P: a single point
    D2 = P - Polytope.box([0, 0], [1, 1])
    assert D2.dim == 0 and np.allclose(D2.vertices, [[0, 0]])


@pytest.mark.parametrize("d", [2, 3, 4])
def test_p_minus_p_is_the_origin(d):
    rng = rng_for(900 + d)
    X = rng.standard_normal((2 * d + 3, d)) + 5.0  # off the origin on purpose
    P = Polytope.from_vertices(X)
    D = P - P
    assert D.dim == 0
    assert np.allclose(D.vertices, np.zeros((1, d)), atol=1e-8)
    # and for an H-form polytope
    H = Polytope(P.A, P.b)
    assert np.allclose((H - H).vertices, np.zeros((1, d)), atol=1e-8)


def test_p_plus_p_is_2p_and_hexagon_sum():
    Hx = make_hexagon(1.0, "V")
    assert_polytopes_equal(Hx + Hx, 2 * Hx)
    assert (Hx + Hx).n_vertices == 6
    # hexagon ⊕ its copy rotated by 30 degrees is a 12-gon
    Hr = make_hexagon(1.0, "V", phase=np.pi / 6)
    S = Hx + Hr
    assert S.n_vertices == 12 and S.n_facets == 12
    # reference: the convex hull of all pairwise sums of the defining points
    ref = Polytope.from_vertices((Hx.vertices[:, None, :] + Hr.vertices[None, :, :]).reshape(-1, 2))
    assert S.volume() == pytest.approx(ref.volume())


@pytest.mark.parametrize("d", [2, 3])
def test_random_minkowski_sums_against_pairwise_sums(d):
    rng = rng_for(1200 + d)
    X = rng.standard_normal((d + 4, d))
    Y = 0.5 * rng.standard_normal((d + 3, d))
    P, Q = Polytope.from_vertices(X), Polytope.from_vertices(Y)
    ref = Polytope.from_vertices((X[:, None, :] + Y[None, :, :]).reshape(-1, d))
    assert_polytopes_equal(P + Q, ref, atol=1e-9)
    # H-forms go through the same vertex route (both bounded)
    assert_polytopes_equal(Polytope(P.A, P.b) + Polytope(Q.A, Q.b), ref, atol=1e-8)
    # (P ⊖ Q) ⊕ Q ⊆ P and (P ⊕ Q) ⊖ Q = P
    D = P - Q
    if not D.is_empty:
        assert (D + Q).issubset(P, tol=1e-8)
    assert_polytopes_equal((P + Q) - Q, P, atol=1e-8)


def test_pontryagin_with_a_flat_subtrahend():
    # [0,2]^2 ⊖ segment {(t, 0) : 0 <= t <= 1}: x + (t, 0) in the box for all t iff x1 in [0, 1]
    B = Polytope.box([0, 0], [2, 2])
    seg = Polytope.from_vertices([[0, 0], [1, 0]])
    assert_polytopes_equal(B - seg, Polytope.box([0, 0], [1, 2]))
    # a diagonal segment {(t, t)}: x1, x2 in [0, 1]
    diag = Polytope.from_vertices([[0, 0], [1, 1]])
    assert_polytopes_equal(B - diag, Polytope.box([0, 0], [1, 1]))
    # a point: a translate
    pt = Polytope.from_vertices([[0.5, -0.25]])
    assert_polytopes_equal(B - pt, Polytope.box([-0.5, 0.25], [1.5, 2.25]))


def test_pontryagin_of_flat_sets():
    # segment [0,2] x {0} ⊖ segment [0,1] x {0} = segment [0,1] x {0}
    S2 = Polytope.from_vertices([[0, 0], [2, 0]])
    S1 = Polytope.from_vertices([[0, 0], [1, 0]])
    D = S2 - S1
    assert D.dim == 1
    assert_polytopes_equal(D, S1)
    # a flat set minus a full-dimensional one is empty
    assert (S2 - Polytope.box([0, 0], [0.1, 0.1])).is_empty
    # a flat set minus a segment not parallel to it is empty
    assert (S2 - Polytope.from_vertices([[0, 0], [0, 0.1]])).is_empty
    # a triangle in R^3 minus a point of its plane: a translate
    T = Polytope.from_vertices([[0, 0, 1], [2, 0, 1], [0, 2, 1]])
    D3 = T - Polytope.from_vertices([[0.5, 0, 0]])
    assert_polytopes_equal(D3, T.translate([-0.5, 0, 0]))


def test_minkowski_with_flat_and_unbounded_sets():
    # two orthogonal segments make a rectangle
    S = Polytope.from_vertices([[0, 0], [2, 0]]) + Polytope.from_vertices([[0, 0], [0, 3]])
    assert_polytopes_equal(S, Polytope.box([0, 0], [2, 3]))
    # half-plane ⊕ box: the offset grows by the box's support in the normal direction
    H = Polytope([[1, 1]], [1])
    B = Polytope.box([-1, -2], [1, 2])
    assert (H + B).equals(Polytope([[1, 1]], [1 + 3]))  # h_B((1,1)) = 1 + 2
    # half-plane ⊖ box: the offset shrinks
    assert (H - B).equals(Polytope([[1, 1]], [1 - 3]))
    # box ⊖ half-plane: nothing bounded contains a half-plane translate
    assert (B - H).is_empty
    # a strip plus a segment across it
    St = Polytope([[1, 0], [-1, 0]], [1, 1])
    Sg = Polytope.from_vertices([[0, 0], [2, 0]])
    assert (St + Sg).equals(Polytope([[1, 0], [-1, 0]], [3, 1]))


def test_translation_scalar_and_sum_relations():
    rng = rng_for(4321)
    X = rng.standard_normal((7, 2))
    P = Polytope.from_vertices(X)
    t = np.array([3.0, -1.5])
    pt = Polytope.from_vertices([t])
    assert_polytopes_equal(P + pt, P.translate(t))
    assert_polytopes_equal(P + t, P.translate(t))
    assert_polytopes_equal(P - t, P.translate(-t))
    # (s + r) P = s P + r P for convex P and s, r >= 0
    assert_polytopes_equal(3.0 * P, 1.0 * P + 2.0 * P, atol=1e-8)


def test_empty_operands():
    B = Polytope.box([0, 0], [1, 1])
    E = Polytope.empty(2)
    assert (B + E).is_empty and (E + B).is_empty
    assert (E - B).is_empty
    assert (B - E).equals(Polytope.full(2))
