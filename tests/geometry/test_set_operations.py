"""slice, translate, scaling, convex hull, support function, Chebyshev centre, contains,
intersection, affine maps and preimages, inclusion.

References: closed forms worked out by hand next to each test (support
function of a box, simplex and cross-polytope; inradius of a triangle and of
the standard simplex; slices of a cube and of a simplex) and HiGHS LPs on the
defining inequalities.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_cross_polytope, make_cube, make_hexagon, make_simplex
from geom_helpers import assert_same_rows, box_support, lp_inradius, lp_support, rng_for

from invsets import (
    Polytope,
    affine_map,
    assert_polytopes_equal,
    chebyshev_center,
    contains,
    convex_hull,
    intersection,
    issubset,
    preimage,
    slice_set,
    support,
)


# --- slice -----------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [-1.0, -0.3, 0.0, 0.5, 1.0])
def test_slice_of_a_cube_is_a_square(value):
    C = make_cube(3, "H")
    S = C.slice([2], [value])
    assert S.n == 2
    assert_polytopes_equal(S, Polytope.box([-1, -1], [1, 1]))
    assert S.n_facets == 4 and S.volume() == pytest.approx(4.0)
    # V-form cube, slicing another coordinate
    assert_polytopes_equal(make_cube(3, "V").slice([0], [value]), Polytope.box([-1, -1], [1, 1]))


def test_slice_outside_is_empty_and_slices_of_a_simplex():
    C = make_cube(3, "H")
    assert C.slice([1], [1.01]).is_empty
    # {x >= 0, sum x <= 1} at x3 = t: {x1, x2 >= 0, x1 + x2 <= 1 - t}, area (1 - t)^2 / 2
    S = make_simplex(3, "V")
    for t in (0.0, 0.25, 0.5, 0.9):
        T = S.slice([2], [t])
        assert T.n_vertices == 3
        assert T.volume() == pytest.approx((1 - t) ** 2 / 2)
        assert_same_rows(T.vertices, [[0, 0], [1 - t, 0], [0, 1 - t]], atol=1e-12)
    # at t = 1 only the apex remains
    assert S.slice([2], [1.0]).dim == 0
    # slicing two coordinates of the 4-simplex: a triangle of legs 1 - a - b
    T2 = make_simplex(4, "H").slice([0, 3], [0.1, 0.2])
    assert T2.n == 2 and T2.volume() == pytest.approx(0.7**2 / 2)
    assert slice_set(S, [2], [0.5]).equals(S.slice([2], [0.5]))


def test_slice_of_a_cross_polytope_and_of_a_flat_set():
    # |x| + |y| + |z| <= 1 at z = 0.5: the diamond |x| + |y| <= 0.5, area 2 * 0.5^2
    X = make_cross_polytope(3, "V").slice([2], [0.5])
    assert X.n_vertices == 4 and X.volume() == pytest.approx(0.5)
    # the triangle in the plane z = 1, sliced at z = 1: the triangle itself; at z = 0: empty
    T = Polytope.from_vertices([[0, 0, 1], [1, 0, 1], [0, 1, 1]])
    assert T.slice([2], [1.0]).equals(Polytope.from_vertices([[0, 0], [1, 0], [0, 1]]))
    assert T.slice([2], [0.0]).is_empty


# --- translate and scaling -------------------------------------------------------------------
def test_translate_boxes_and_unbounded_sets():
    B = Polytope.box([0, 1, 2], [1, 3, 5])
    t = np.array([1.5, -2.0, 0.25])
    assert_polytopes_equal(B.translate(t), Polytope.box([1.5, -1.0, 2.25], [2.5, 1.0, 5.25]))
    assert_polytopes_equal(B + t, B.translate(t))
    assert_polytopes_equal(t + B, B.translate(t))
    H = Polytope([[1, 1]], [1])  # x1 + x2 <= 1, shifted by (2, 3): x1 + x2 <= 6
    assert H.translate([2, 3]).equals(Polytope([[1, 1]], [6]))
    V = Polytope.from_vertices([[0, 0], [1, 0]])
    assert_same_rows(V.translate([1, 1]).vertices, [[1, 1], [2, 1]], atol=1e-12)


@pytest.mark.parametrize("s", [2.0, 0.5, -1.0, -3.0])
def test_scalar_multiplication(s):
    B = Polytope.box([0, 1], [1, 3])
    lo, hi = (
        np.minimum(s * np.array([0, 1]), s * np.array([1, 3])),
        np.maximum(s * np.array([0, 1]), s * np.array([1, 3])),
    )
    assert_polytopes_equal(s * B, Polytope.box(lo, hi))
    assert_polytopes_equal(B * s, s * B)
    # vol(sP) = |s|^d vol(P)
    S = make_simplex(3, "V")
    assert (s * S).volume() == pytest.approx(abs(s) ** 3 / 6)


def test_scaling_by_zero_gives_the_origin():
    Z = 0 * make_hexagon(2.0, "V")
    assert Z.dim == 0 and np.allclose(Z.vertices, [[0, 0]])


# --- convex hull -----------------------------------------------------------------------------
def test_convex_hull_of_bounded_sets():
    A = Polytope.box([0, 0], [1, 1])
    B = Polytope.box([3, 0], [4, 1])
    assert_polytopes_equal(A.convex_hull(B), Polytope.box([0, 0], [4, 1]))
    assert_polytopes_equal(convex_hull(A, B), Polytope.box([0, 0], [4, 1]))
    # three points: a triangle
    pts = [Polytope.from_vertices([p]) for p in ([0, 0], [2, 0], [0, 2])]
    T = pts[0].convex_hull(*pts[1:])
    assert T.n_vertices == 3 and T.volume() == pytest.approx(2.0)
    # a segment and a point off its line
    H = Polytope.from_vertices([[0, 0], [1, 0]]).convex_hull(Polytope.from_vertices([[0.5, 1]]))
    assert H.n_vertices == 3 and H.volume() == pytest.approx(0.5)
    # hull with a subset is the set itself
    assert_polytopes_equal(A.convex_hull(Polytope.box([0.2, 0.2], [0.4, 0.4])), A)


def test_convex_hull_with_unbounded_sets():
    # the (closed) hull of a half-plane {x1 <= 1} and the point (5, 0) is {x1 <= 5}
    H = Polytope([[1, 0]], [1])
    assert H.convex_hull(Polytope.from_vertices([[5, 0]])).equals(Polytope([[1, 0]], [5]))
    # quadrant x, y >= 0 with the point (-1, -1): {x >= -1, y >= -1} (apex moves to (-1,-1))
    K = Polytope([[-1, 0], [0, -1]], [0, 0])
    Hk = K.convex_hull(Polytope.from_vertices([[-1, -1]]))
    assert Hk.equals(Polytope([[-1, 0], [0, -1]], [1, 1]))
    # the quadrant alone is its own hull (its apex must not be forgotten)
    assert K.convex_hull().equals(K) and K.equals(K.convex_hull())
    assert K.convex_hull().contains([0, 0]) and not K.convex_hull().contains([-0.1, 0.5])
    # two parallel lines y = 0 and y = 1: the closed strip 0 <= y <= 1
    L0 = Polytope(np.zeros((0, 2)), [], [[0, 1]], [0])
    L1 = Polytope(np.zeros((0, 2)), [], [[0, 1]], [1])
    assert L0.convex_hull(L1).equals(Polytope([[0, 1], [0, -1]], [1, 0]))
    # two opposite rays from the origin: the line y = 0
    R1 = Polytope([[-1, 0]], [0], [[0, 1]], [0])
    R2 = Polytope([[1, 0]], [0], [[0, 1]], [0])
    assert R1.convex_hull(R2).equals(Polytope(np.zeros((0, 2)), [], [[0, 1]], [0]))


# --- support function ------------------------------------------------------------------------
def test_support_function_closed_forms():
    rng = rng_for(555)
    lo, hi = np.array([-1.0, 0.5, 2.0]), np.array([0.5, 2.0, 3.0])
    B = Polytope.box(lo, hi)
    S = make_simplex(3, "H")
    X = make_cross_polytope(3, "V")
    Hx = make_hexagon(2.0, "H")
    for _ in range(10):
        d = rng.standard_normal(3)
        assert B.support(d) == pytest.approx(box_support(lo, hi, d), abs=1e-12)
        # simplex conv{0, e_i}: max(0, max_i d_i)
        assert S.support(d) == pytest.approx(max(0.0, d.max()), abs=1e-12)
        # cross-polytope conv{+-e_i}: max_i |d_i| (the l-infinity norm, dual of l1)
        assert X.support(d) == pytest.approx(np.abs(d).max(), abs=1e-12)
        # hexagon: max over its vertices 2 (cos k pi/3, sin k pi/3)
        u = d[:2]
        t = np.arange(6) * np.pi / 3
        assert Hx.support(u) == pytest.approx(
            np.max(2 * (np.cos(t) * u[0] + np.sin(t) * u[1])), abs=1e-12
        )
        assert support(B, d) == B.support(d)


def test_support_function_against_highs_on_random_systems():
    rng = rng_for(556)
    for d in (2, 3, 4):
        A = rng.standard_normal((6 * d, d))
        b = rng.uniform(0.5, 1.5, 6 * d)
        P = Polytope(A, b)
        for _ in range(5):
            u = rng.standard_normal(d)
            ref = lp_support(A, b, u)
            got = P.support(u)
            assert (
                got == pytest.approx(ref, rel=1e-9, abs=1e-12) if np.isfinite(ref) else got == ref
            )


def test_support_on_flat_unbounded_and_empty_sets():
    seg = Polytope.from_vertices([[0, 0], [1, 1]])
    assert seg.support([1, -1]) == pytest.approx(0.0, abs=1e-12)
    assert seg.support([1, 2]) == pytest.approx(3.0)
    H = Polytope([[1, 0]], [1])
    assert H.support([1, 0]) == pytest.approx(1.0)
    assert H.support([0, 1]) == math.inf and H.support([-1, 0]) == math.inf
    assert Polytope.empty(2).support([1, 0]) == -math.inf


# --- Chebyshev centre ------------------------------------------------------------------------
def test_chebyshev_centre_of_known_sets():
    c, r = Polytope.box([0, 0], [2, 4]).chebyshev_center()
    # radius = half the short side; the centre is any point with x1 = 1, 1 <= x2 <= 3
    assert r == pytest.approx(1.0)
    assert c[0] == pytest.approx(1.0) and 1 - 1e-9 <= c[1] <= 3 + 1e-9
    # right triangle with legs 3, 4: r = (3 + 4 - 5) / 2 = 1, centre (1, 1)
    c, r = Polytope.from_vertices([[0, 0], [3, 0], [0, 4]]).chebyshev_center()
    assert r == pytest.approx(1.0) and np.allclose(c, [1, 1])
    # regular hexagon of circumradius 2: the apothem sqrt(3), centre 0
    c, r = make_hexagon(2.0, "V").chebyshev_center()
    assert r == pytest.approx(math.sqrt(3)) and np.allclose(c, 0, atol=1e-9)
    # standard d-simplex: centre (r, ..., r) with (1 - d r)/sqrt(d) = r, so r = 1/(d + sqrt d)
    for d in (2, 3, 5):
        c, r = make_simplex(d, "H").chebyshev_center()
        assert r == pytest.approx(1 / (d + math.sqrt(d)))
        assert np.allclose(c, r)
    # cube [0,2]^3: r = 1 at (1,1,1)
    c, r = chebyshev_center(Polytope.box([0, 0, 0], [2, 2, 2]))
    assert r == pytest.approx(1.0) and np.allclose(c, 1.0)


def test_chebyshev_centre_against_highs():
    rng = rng_for(557)
    for d in (2, 3, 4, 5):
        A = rng.standard_normal((5 * d, d))
        b = rng.uniform(0.5, 1.5, 5 * d)
        P = Polytope(A, b) & Polytope.box(-2 * np.ones(d), 2 * np.ones(d))
        _, r_ref = lp_inradius(P.A, P.b)
        c, r = P.chebyshev_center()
        assert r == pytest.approx(r_ref, rel=1e-7)
        # the ball of radius r about c lies inside every facet
        M = P.minimal()
        assert np.all(M.A @ c + r <= M.b + 1e-7)


def test_chebyshev_centre_of_the_cached_set_is_not_writable_through_the_result():
    P = Polytope.box([0, 0], [2, 4])
    c, r = P.chebyshev_center()
    c[:] = 100.0  # a copy: the set does not change
    c2, r2 = P.chebyshev_center()
    assert c2[0] == pytest.approx(1.0) and r2 == pytest.approx(1.0)


# --- contains --------------------------------------------------------------------------------
def test_contains_types_single_point_and_arrays(unit_box):
    r = unit_box.contains([0.5, 0.5])
    assert type(r) is bool and r is True
    assert unit_box.contains([1.5, 0.5]) is False
    arr = unit_box.contains([[0.5, 0.5], [1.5, 0.5], [1.0, 1.0]])
    assert isinstance(arr, np.ndarray) and arr.dtype == bool and arr.shape == (3,)
    assert arr.tolist() == [True, False, True]
    assert unit_box.contains(np.zeros((0, 2))).shape == (0,)
    assert contains(unit_box, [0.5, 0.5]) is True
    assert [0.5, 0.5] in unit_box and [2, 2] not in unit_box
    # V-form and flat sets return the same types
    seg = Polytope.from_vertices([[0, 0], [1, 1]])
    assert type(seg.contains([0.5, 0.5])) is bool
    assert seg.contains(np.array([[0.5, 0.5], [0.5, 0.6]])).tolist() == [True, False]


def test_contains_boundary_and_tolerance(unit_box):
    assert unit_box.contains([1.0 + 1e-12, 0.5])  # within the default 1e-9
    assert not unit_box.contains([1.0 + 1e-6, 0.5])
    assert unit_box.contains([1.0 + 1e-6, 0.5], tol=1e-5)
    # the tolerance is a distance: a row scaled by 1000 does not shrink it
    B1000 = Polytope(
        1000 * np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]]), 1000 * np.array([1.0, 0, 1, 0])
    )
    assert B1000.contains([1.0 + 1e-10, 0.5]) and not B1000.contains([1.0 + 1e-7, 0.5])


# --- intersection, affine maps, preimages, inclusion -----------------------------------------
def test_intersection_of_known_sets():
    A = Polytope.box([0, 0], [2, 2])
    B = Polytope.box([1, 1], [3, 3])
    assert_polytopes_equal(A & B, Polytope.box([1, 1], [2, 2]))
    assert_polytopes_equal(
        intersection(A, B, Polytope.box([0, 1.5], [5, 5])), Polytope.box([1, 1.5], [2, 2])
    )
    # touching boxes meet in a segment
    E = A & Polytope.box([2, 0], [3, 2])
    assert E.dim == 1 and E.equals(Polytope.from_vertices([[2, 0], [2, 2]]))
    # triangle ∩ square: (0,0), (1,0), (1,1), (0,1) is inside the big triangle
    T = Polytope.from_vertices([[0, 0], [3, 0], [0, 3]])
    assert_polytopes_equal(T & Polytope.box([0, 0], [1, 1]), Polytope.box([0, 0], [1, 1]))
    # hexagon ∩ its rotation by 30 degrees: a 12-gon
    H0, H1 = make_hexagon(1.0, "V"), make_hexagon(1.0, "V", phase=np.pi / 6)
    assert (H0 & H1).n_vertices == 12


def test_affine_maps_with_hand_derived_images():
    B = Polytope.box([-1, -1], [1, 1])
    # onto a line: x1 + x2 ranges over [-2, 2]
    L = B.affine_map([[1, 1]])
    assert L.n == 1
    assert_same_rows(L.vertices, [[-2], [2]], atol=1e-12)
    assert affine_map(B, [[1, 1]]).equals(L)
    # a singular square map: the segment from (-2, -2) to (2, 2)
    S = B.affine_map([[1, 1], [1, 1]])
    assert S.dim == 1
    assert_same_rows(S.vertices, [[-2, -2], [2, 2]], atol=1e-12)
    # an embedding into R^3: a flat parallelogram
    Emb = B.affine_map([[1, 0], [0, 1], [1, 1]], [0, 0, 5])
    assert Emb.dim == 2 and Emb.n_vertices == 4
    assert Emb.contains([1, 1, 7]) and not Emb.contains([1, 1, 6])
    # @ operator and translation
    assert_polytopes_equal(np.array([[2.0, 0], [0, 1]]) @ B, Polytope.box([-2, -1], [2, 1]))
    assert_polytopes_equal(B.affine_map(np.eye(2), [1, 0]), Polytope.box([0, -1], [2, 1]))


def test_affine_maps_of_unbounded_sets():
    H = Polytope([[1, 0]], [1])  # x1 <= 1
    # rotation by 90 degrees: x2 <= 1
    assert H.affine_map([[0, -1], [1, 0]]).equals(Polytope([[0, 1]], [1]))
    # onto x1: (-inf, 1]; onto x2: R
    assert H.affine_map([[1, 0]]).equals(Polytope([[1]], [1]))
    assert H.affine_map([[0, 1]]).equals(Polytope.full(1))
    # squash x2: the half-line {x1 <= 1, x2 = 0}
    assert H.affine_map([[1, 0], [0, 0]]).equals(Polytope([[1, 0]], [1], [[0, 1]], [0]))
    # the strip |x1 + x2| <= 1 mapped by x1 + x2: [-1, 1]
    St = Polytope([[1, 1], [-1, -1]], [1, 1])
    assert St.affine_map([[1, 1]]).equals(Polytope.box([-1], [1]))


def test_preimages():
    B = Polytope.box([-1, -1], [1, 1])
    assert_polytopes_equal(B.preimage([[2, 0], [0, 2]]), Polytope.box([-0.5, -0.5], [0.5, 0.5]))
    assert_polytopes_equal(preimage(B, np.eye(2), [1, 0]), Polytope.box([-2, -1], [0, 1]))
    # from R^3 to R^2 by dropping x3: a prism
    Pr = B.preimage([[1, 0, 0], [0, 1, 0]])
    assert Pr.n == 3 and not Pr.is_bounded and Pr.contains([0.5, 0.5, 1e6])


def test_issubset_and_equals():
    B = Polytope.box([-1, -1], [1, 1])
    small = Polytope.box([0, 0], [1, 1])
    assert small.issubset(B) and not B.issubset(small)
    assert issubset(small, B)
    assert Polytope.from_vertices([[0, 0], [1, 1]]).issubset(B)
    assert not B.issubset(Polytope.from_vertices([[0, 0], [1, 1]]))
    H = Polytope([[1, 0]], [1])
    assert B.issubset(H) and not H.issubset(B) and H.issubset(Polytope.full(2))
    assert not Polytope.full(2).issubset(H)
    # the tolerance: 1e-12 beyond is inside, 1e-6 is not
    assert Polytope.box([0, 0], [1 + 1e-12, 1]).issubset(small)
    assert not Polytope.box([0, 0], [1 + 1e-6, 1]).issubset(small)
    assert Polytope.box([0, 0], [1 + 1e-6, 1]).issubset(small, tol=1e-5)
    # set equality is representation independent
    assert B.equals(Polytope.from_vertices([[-1, -1], [1, -1], [1, 1], [-1, 1]]))
    assert not B.equals(small)
