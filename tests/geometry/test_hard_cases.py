"""Degenerate inputs of the kind reported against other polytope toolkits.

* many nearly parallel tangent lines of a circle (every line is a facet; the
  depth by which each one cuts the polygon of its neighbours is computed in
  closed form, see ``geom_helpers.tangent_line_depths``);
* many points on a circle (every point is a vertex);
* tangent planes of a sphere in 3-D;
* a polytope that is a single point, given by inequalities only;
* P ⊖ P;
* projections where the kept coordinates are unconstrained;
* a shifted cone in R^4 (cddlib leaves rounding noise in its rays);
* rows with wildly different scales.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from geom_helpers import assert_same_rows, cdd_irredundant_count, rng_for, tangent_line_depths

from invsets import Polytope, Tolerance
from invsets.geometry.redundancy import naive_redundant_rows


def test_400_random_tangent_lines_are_all_facets():
    rng = rng_for(7)
    theta = np.sort(rng.uniform(0, 2 * np.pi, 400))
    depth = tangent_line_depths(theta)
    assert depth.min() > 1e-7  # every line cuts its neighbours' corner well above tolerance
    A = np.c_[np.cos(theta), np.sin(theta)]
    P = Polytope(A, np.ones(400))
    assert P.n_facets == 400
    assert P.n_vertices == 400  # a polygon has as many vertices as edges
    # the vertices: consecutive lines meet at distance 1/cos(gap/2) in the middle direction
    gap = np.diff(np.r_[theta, theta[0] + 2 * np.pi])
    mid = theta + gap / 2
    ref = np.c_[np.cos(mid), np.sin(mid)] / np.cos(gap / 2)[:, None]
    assert_same_rows(P.vertices, ref, atol=1e-9)
    # area of the tangential polygon: sum over edges of tan(gap/2) (unit inradius)
    assert P.volume() == pytest.approx(np.sum(np.tan(gap / 2)), rel=1e-12)


def test_1000_random_tangent_lines_with_closely_spaced_pairs():
    # with 1000 random angles some neighbours are 4e-6 apart; lines deeper than 1e-7 must stay,
    # lines shallower than the 1e-9 tolerance may go; facets and vertices must agree
    rng = rng_for(7)
    rng.uniform(0, 2 * np.pi, 400)  # the same stream as the 400-line case, then 1000 angles
    theta = np.sort(rng.uniform(0, 2 * np.pi, 1000))
    depth = tangent_line_depths(theta)
    deep = int(np.sum(depth > 1e-7))
    A = np.c_[np.cos(theta), np.sin(theta)]
    P = Polytope(A, np.ones(1000))
    assert deep <= P.n_facets <= 1000
    assert P.n_vertices == P.n_facets
    # the vertices are on the polygon: each on two lines, none outside any line
    V = P.vertices
    assert np.max(V @ A.T - 1) <= 1e-9
    assert np.all(np.sum(np.abs(V @ A.T - 1) <= 1e-9, axis=1) >= 2)


def test_evenly_spaced_tangent_lines_against_cddlib_and_naive_lp():
    n = 360
    theta = np.arange(n) * 2 * np.pi / n
    A = np.c_[np.cos(theta), np.sin(theta)]
    b = np.ones(n)
    P = Polytope(A, b)
    assert P.n_facets == n == P.n_vertices
    assert cdd_irredundant_count(A, b) == n
    assert len(naive_redundant_rows(A, b, Tolerance(), backend="highs")) == n
    # area of the regular n-gon with inradius 1: n tan(pi/n)
    assert P.volume() == pytest.approx(n * np.tan(np.pi / n), rel=1e-12)


def test_points_on_a_circle_are_all_vertices():
    rng = rng_for(3)
    theta = rng.uniform(0, 2 * np.pi, 200)
    X = np.c_[np.cos(theta), np.sin(theta)]
    s = np.sort(theta)
    gaps = np.diff(np.r_[s, s[0] + 2 * np.pi])
    # a point on the circle is at depth about gap_left * gap_right / 2 beyond its neighbours' chord
    assert np.min(gaps * np.roll(gaps, 1)) / 2 > 1e-8
    P = Polytope.from_vertices(X)
    assert P.n_vertices == 200
    assert P.n_facets == 200
    assert_same_rows(P.vertices, X, atol=0)
    # the H-form's vertices, through cddlib
    H = Polytope(P.A, P.b)
    assert H.n_vertices == 200
    assert_same_rows(H.vertices, X, atol=1e-8)


def test_tangent_planes_of_a_sphere():
    rng = rng_for(11)
    N = rng.standard_normal((300, 3))
    N /= np.linalg.norm(N, axis=1)[:, None]
    P = Polytope(N, np.ones(300))
    assert P.n_facets == 300 == cdd_irredundant_count(N, np.ones(300))
    assert P.is_bounded
    # Euler for a simple 3-polytope (random tangent planes are in general position): V = 2F - 4
    assert P.n_vertices == 2 * 300 - 4
    V = P.vertices
    assert np.max(V @ N.T - 1) <= 1e-9


@pytest.mark.parametrize("n", [2, 3, 4])
def test_a_single_point_given_by_inequalities(n):
    # x_i >= 0 for all i and sum x <= 0: only the origin; plus the same shifted by c
    c = np.arange(1, n + 1, dtype=float)
    A = np.vstack([-np.eye(n), np.ones((1, n))])
    b = np.concatenate([-c, [c.sum()]])
    P = Polytope(A, b)
    assert P.dim == 0 and P.n_facets == 0 and P.n_equalities == n
    assert_same_rows(P.vertices, [c], atol=1e-9)
    assert P.contains(c) and not P.contains(c + 1e-6)
    assert P.volume() == 0.0 and P.chebyshev_center()[1] == 0.0
    # as a V-set: the same point; P ⊖ P = {0}; P ⊕ P = {2c}
    assert (P - P).equals(Polytope.from_vertices([np.zeros(n)]))
    assert_same_rows((P + P).vertices, [2 * c], atol=1e-9)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_p_minus_p_for_boxes_simplices_and_flat_sets(d):
    for P in (
        Polytope.box(-np.arange(1, d + 1), np.ones(d)),
        Polytope.from_vertices(np.vstack([np.zeros(d), np.eye(d)]) + 3.0),
    ):
        D = P - P
        assert D.dim == 0 and np.allclose(D.vertices, 0, atol=1e-9)
    # a flat set: a segment minus itself is also the origin
    S = Polytope.from_vertices([np.zeros(d), np.ones(d)])
    D = S - S
    assert D.dim == 0 and np.allclose(D.vertices, 0, atol=1e-9)


def test_projection_onto_unconstrained_coordinates_of_a_high_dimensional_slab():
    # constraints only on x4, x5 (a box in those): projection onto (x1, x2, x3) is R^3
    A = np.zeros((4, 5))
    A[0, 3], A[1, 3], A[2, 4], A[3, 4] = 1, -1, 1, -1
    S = Polytope(A, np.ones(4))
    for method in ("fourier", "cdd", "auto"):
        Q = S.project([0, 1, 2], method=method)
        assert Q.equals(Polytope.full(3)) and Q.n_facets == 0
    # and onto (x1, x4): a strip in x4 only
    Q = S.project([0, 3], method="fourier")
    assert Q.equals(Polytope([[0, 1], [0, -1]], [1, 1]))


def test_shifted_cone_in_four_dimensions_has_its_apex_as_only_vertex():
    t = np.array([1.0, -2.0, 0.5, 3.0])
    rows = []
    for i in range(1, 4):
        for s in (1, -1):
            r = np.zeros(4)
            r[0], r[i] = -1, s
            rows.append(r)
    A = np.array(rows)
    K = Polytope(A, A @ t)
    V, R, L = K.generators()
    assert_same_rows(V, [t], atol=1e-9)
    assert R.shape[0] == 8 and L.shape[0] == 0
    # the 8 rays are (1, +-1, +-1, +-1) up to scale
    Rn = R / R[:, :1]
    assert_same_rows(
        Rn, [[1, a, b, c] for a in (1, -1) for b in (1, -1) for c in (1, -1)], atol=1e-9
    )


def test_rows_with_very_different_scales():
    # the same square written with rows scaled by 1e-6 .. 1e6: one set, 4 facets, same vertices
    base = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
    scales = np.array([1e-6, 1e6, 3.0, 1e3])
    P = Polytope(base * scales[:, None], np.ones(4) * scales)
    assert P.n_facets == 4
    assert_same_rows(P.vertices, [[1, 1], [1, -1], [-1, 1], [-1, -1]], atol=1e-9)
    assert P.volume() == pytest.approx(4.0)


def test_nearly_degenerate_vertex_with_many_planes_through_it():
    # 50 planes through the apex (0, 0, 1) of a pyramid over [-1,1]^2, all supporting it:
    # the apex is one vertex, only the 4 planes through base edges are facets
    angles = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    planes = np.c_[np.cos(angles), np.sin(angles), np.ones(50)]  # c.x + z <= 1 through the apex
    # keep only planes that contain the whole pyramid: |cos| + |sin| <= 1 fails except at axes
    pyramid = Polytope.from_vertices([[1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0], [0, 0, 1]])
    ok = np.abs(np.cos(angles)) + np.abs(np.sin(angles)) <= 1 + 1e-12
    A = np.vstack([pyramid.A, planes[~ok] * 0 + pyramid.A[:1], planes[ok]])
    b = np.concatenate([pyramid.b, pyramid.b[:1].repeat((~ok).sum()), np.ones(ok.sum())])
    P = Polytope(A, b)
    assert P.n_facets == 5 and P.n_vertices == 5
    assert P.equals(pyramid)


# --- thin slivers: width 1e-7 to 1e-8 against the tolerance 1e-9 ---------------------------------
# A set whose Chebyshev radius is below 10 * tol.bound(1 + |centre|) (5e-8 here) is flat by the
# tolerance policy of minimal(); its support function may then be off by up to its width, which
# is why the support checks of flattened slivers use 1e-7.
def _sliver_support_ok(P, X, atol):
    rng = np.random.default_rng(1)
    for u in rng.standard_normal((8, X.shape[1])):
        assert abs(P.support(u) - np.max(X @ u)) <= atol


@pytest.mark.parametrize("w", [1e-3, 1e-6, 1e-7])
def test_thin_triangle_in_h_form_is_bounded(w):
    # the triangle (0,0), (2, w), (2, -w) by its three facets: bounded with three vertices.
    # cddlib's float run reported a ray along the sliver for w = 1e-7, and the LP test of
    # boundedness (HiGHS feasibility tolerance 1e-7) agreed
    X = np.array([[0, 0], [2, w], [2, -w]])
    A = np.array([[-w, 2], [-w, -2], [1, 0]])
    b = np.array([0, 0, 2.0])
    assert np.allclose(
        X @ A.T - b, np.array([[0, 0, -2], [0, -4 * w, 0], [-4 * w, 0, 0]]) * [1, 1, 1], atol=1e-15
    )
    P = Polytope(A, b)
    assert P.is_bounded
    assert_same_rows(P.vertices, X, atol=1e-9)
    Q = Polytope(A, b)
    Q.generators()  # enumeration first, then boundedness from the generators
    assert Q.is_bounded and Q.n_vertices == 3
    _sliver_support_ok(P, X, 1e-9)


def test_thin_triangle_from_points_keeps_all_points_inside():
    # cddlib's V->H took this 6e-8-wide triangle for a segment (an equality through two of
    # the points), which excluded the third point
    X = np.array([[0, 0], [2, 3e-8], [2, -3e-8]])
    P = Polytope.from_vertices(X)
    H = Polytope(P.A, P.b, P.Ae, P.be)
    assert P.contains(X).all() and H.contains(X).all()
    _sliver_support_ok(H, X, 1e-7)  # flat by the policy: half-width 3e-8


def test_four_points_on_which_cddlib_reports_numerical_inconsistency():
    X = np.array([[-2.7578125, 2.65957634e-08], [-2.0, 0.0], [0.0, 0.0], [-2.75, 0.5]])
    P = Polytope.from_vertices(X)
    assert P.A.shape[0] >= 3  # an H-representation exists
    assert P.contains(X).all()
    assert (P & Polytope.box([-3, -1], [1, 1])).equals(P)
    _sliver_support_ok(Polytope(P.A, P.b, P.Ae, P.be), X, 1e-9)


def test_long_sliver_in_h_form_is_neither_empty_nor_a_point():
    # three nearly collinear points from (2,2) to (3,3), 1.2e-7 apart from the diagonal; the H-form
    # has rows scaled by 4e6 next to unit rows.  Flattening it took both long sides as equalities:
    # the set became empty (unscaled rows) or the single point (2,2) (scaled rows)
    X = np.array([[3.0, 2.99999988], [2.99999988, 2.99999988], [2.0, 2.0]])
    P = Polytope.from_vertices(X)
    H = Polytope(P.A, P.b, P.Ae, P.be)
    assert not H.is_empty
    assert H.dim >= 1
    V = H.vertices
    assert np.max(np.linalg.norm(V[:, None] - V[None], axis=2)) == pytest.approx(
        np.sqrt(2) * 0.99999988, rel=1e-6
    )
    _sliver_support_ok(H, X, 1e-7)  # within the flatness tolerance (10 tol x scale)


@pytest.mark.parametrize("t", [[0.0, 0.0], [2.0, 2.0]])
def test_image_under_an_ill_conditioned_map_is_bounded_and_complete(t):
    # M has cond 3e7: the inverse-map H-representation of the image is a sliver whose rows carry
    # errors of 3e-9 relative, enough to make it unbounded or to cut it in half
    M = np.array([[1.0, 0.99999988], [0.99999988, 0.99999988]])
    for X in (np.array([[1.0, 0], [0, 1], [0, 0]]), np.array([[-1.0, 0], [0, 1], [0, 0]])):
        T = Polytope.from_vertices(X)
        for S in (T, Polytope(T.A, T.b)):
            img = S.affine_map(M, t)
            mapped = X @ M.T + np.asarray(t)
            assert img.is_bounded
            assert img.contains(mapped).all()
            _sliver_support_ok(img, mapped, 1e-7)  # width 1.2e-7: flat by the policy


@pytest.mark.parametrize(
    "X",
    [
        [[1, 0], [1.00000001, 0], [0, 1], [0, 0]],  # two vertices 1e-8 apart
        [[1, 0], [1e-8, 0], [0, 1], [0, 0], [0, 0]],  # a point 1e-8 from a vertex, on an edge
        [[1, 1.00000001], [1, 0], [0, 0]],
    ],
    ids=["near-duplicate-vertex", "near-vertex-on-edge", "near-corner"],
)
def test_near_duplicate_points_keep_every_point_inside(X):
    # cddlib's V->H with its ~1e-7 tolerance put a facet 7e-9 (> the 1e-9 tolerance) inside a
    # vertex, so that P.issubset(P) was False; every input point must satisfy the facets
    X = np.asarray(X, float)
    P = Polytope.from_vertices(X)
    M = P.minimal()
    assert np.all((X @ M.A.T - M.b) <= 1e-9)
    assert P.issubset(P) and P.equals(P)
    assert P.contains(X).all()
    hull = P.convex_hull(Polytope.from_vertices([[1.0, 1.0]]))
    assert hull.equals(Polytope.from_vertices(np.vstack([X, [[1.0, 1.0]]])))
    assert P.issubset(hull)


@pytest.mark.parametrize("gap, empty", [(1.5e-7, True), (1e-6, True), (1e-10, False)])
def test_two_half_planes_a_hair_apart(gap, empty):
    """``x <= 0`` and ``x >= gap`` (with ``|y| <= 1000``): empty for a gap far above the rows'
    tolerance (1e-9 at these offsets), the segment ``x = gap/2`` for a gap below it.  The
    Chebyshev LP returns radius ``-gap/2`` in both cases (LazySets #2827 reported the first as
    "non-empty without vertices")."""
    P = Polytope.box([-1000, -1000], [0, 1000]) & Polytope.box([gap, -1000], [1000, 1000])
    assert P.is_empty is empty
    if empty:
        assert P.dim == -1 and P.n_vertices == 0 and not P.contains([gap / 2, 0])
    else:
        assert P.dim == 1
        V = P.vertices[np.argsort(P.vertices[:, 1])]
        assert np.allclose(V, [[gap / 2, -1000], [gap / 2, 1000]], atol=1e-9)


@pytest.mark.parametrize("widths", [(1e-6, 1e3, 1.0), (1e-3, 1e6, 1.0), (1e4, 1e-4, 1.0), (1e-5, 1e-5, 1e3)])
def test_boxes_with_extreme_aspect_ratios_keep_every_facet_and_vertex(widths):
    """A box with sides 1e-6 and 1e3 is a box: 6 facets, 8 vertices, its own support values and
    volume.  A threshold on the scale of the whole set merged the two sides of the thin slab
    (the set became unbounded) and merged vertices 1e-3 apart next to coordinates of 1e6."""
    w = np.array(widths)
    B = Polytope.box(np.zeros(3), w)
    assert B.is_bounded and B.dim == 3
    assert B.n_facets == 6 and B.n_vertices == 8
    for k in range(3):
        e = np.eye(3)[k]
        assert B.support(e) == pytest.approx(w[k], rel=1e-12)
        assert B.support(-e) == pytest.approx(0.0, abs=1e-12 * w.max())
    assert sorted(map(tuple, np.round(B.vertices / w))) == sorted(
        (a, b, c) for a in (0, 1) for b in (0, 1) for c in (0, 1))
    for method in ("qhull", "cone"):
        assert B.volume(method) == pytest.approx(float(np.prod(w)), rel=1e-9)


def test_lost_vertices_are_recovered_by_qhull_and_agree_with_exact_arithmetic(monkeypatch):
    """60 random tangent planes of the unit sphere, each with a twin turned by ~1e-6: cddlib's
    float enumeration returns only some of the vertices.  The repair by Qhull must give exactly
    the vertices of cddlib's exact (GMP) enumeration, without running it (in larger cases the
    exact run takes seconds to minutes: 1000 planes, 16 s against 0.06 s)."""
    from invsets.geometry import cddwrap

    rng = np.random.default_rng(3)
    A = rng.standard_normal((60, 3))
    A /= np.linalg.norm(A, axis=1)[:, None]
    A = np.vstack([A, A + 1e-6 * rng.standard_normal(A.shape)])
    A /= np.linalg.norm(A, axis=1)[:, None]
    b = np.ones(len(A))
    none = (np.zeros((0, 3)), np.zeros(0))
    V_float = cddwrap.h_to_v(A, b, *none, verify=False)[0]
    assert not cddwrap.vertices_complete(V_float, A, b)  # the fixture still defeats cddlib
    V_exact = np.array(cddwrap.exact_h_to_v(A, b, None, None)[0], dtype=float)

    def no_exact(*args, **kwargs):
        raise AssertionError("the exact enumeration should not be needed")

    monkeypatch.setattr(cddwrap, "exact_h_to_v", no_exact)
    V = cddwrap.h_to_v(A, b, *none)[0]
    assert len(V) == len(V_exact) == 236
    # the same points, up to the rounding of vertices that twin planes put 1e-8 apart
    d = np.linalg.norm(V[:, None, :] - V_exact[None, :, :], axis=2)
    assert d.min(axis=1).max() <= 1e-8 and d.min(axis=0).max() <= 1e-8
    R = np.abs(V @ A.T - b)
    assert np.max(V @ A.T - b) <= 1e-12  # inside every plane
    assert np.all(np.sum(R <= 1e-12, axis=1) >= 3)  # each on three planes: a vertex


@pytest.mark.parametrize("corner, width, dim", [(0.0, 1e-3, 2), (1e6, 1.0, 2), (1e6, 1e-3, 0), (1e8, 1.0, 0)])
def test_far_from_the_origin_flatness_follows_the_rows_offsets(corner, width, dim):
    """Thresholds are relative to the rows' offsets (guide, section 7): a square of side 1e-3 at
    (1e6, 1e6), whose rows are known to 1e-3, is a point, as is a unit square at (1e8, 1e8);
    whatever the verdict, dimension, vertices and volume agree (no Qhull error on two points)."""
    P = Polytope.box([corner, corner], [corner + width, corner + width])
    assert P.dim == dim
    assert P.n_vertices == (4 if dim == 2 else 1)
    assert P.volume() == pytest.approx(width**2 if dim == 2 else 0.0, rel=1e-9)
    assert P.contains([corner + width / 2, corner + width / 2])


@pytest.mark.parametrize("seed", [686, 1129])
def test_cone_volume_of_integer_polytopes_with_crowded_facets(seed):
    """4-D integer systems (as in test_geometry_properties) whose facets carry up to 13 vertices.
    cddlib's float facet offsets are only good to ~1e-9, which left 3 of 13 vertices off a facet
    and made the cone route 3.5 % low; its value must match the triangulation's."""
    rng = np.random.default_rng(seed)
    d, m = 4, int(rng.integers(6, 11))
    A = rng.integers(-3, 4, (m, d)).astype(float)
    c = rng.integers(-2, 3, d).astype(float)
    off = rng.integers(1, 5, m).astype(float)
    w = float(rng.integers(1, 4))
    P = Polytope(np.vstack([A, np.eye(d), -np.eye(d)]), np.concatenate([A @ c + off, c + w, -(c - w)]))
    assert P.volume("cone") == pytest.approx(P.volume("qhull"), rel=1e-12)


def test_preimage_and_slice_along_a_facet_of_a_triangle_from_vertices():
    """The top edge y = 3.5 of the triangle (0, 0), (0, 3.5), (-2.5, 3.5), reached as a preimage
    (z -> (z, 3.5)) and as a slice: the segment [-2.5, 0].  The facet normal computed from the
    vertices is (-1.9e-16, 1); its rounding residue, kept as a row -1.9e-16 z <= 0 and then
    normalised, cut the segment down to the point 0 (found by hypothesis)."""
    P = Polytope.from_vertices([[0, 3.5], [0, 0], [-2.5, 3.5]])
    for Q in (P.preimage(np.array([[1.0], [0.0]]), np.array([0.0, 3.5])), P.slice([1], [3.5])):
        assert Q.dim == 1
        assert sorted(Q.vertices.ravel().tolist()) == pytest.approx([-2.5, 0.0], abs=1e-12)
        assert Q.contains([[-1.0]]).all() and not Q.contains([[0.1]]).any()


def test_unbounded_sets_in_two_and_three_dimensions_raise_no_numpy_warnings():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # |x1 + x2| <= 5, x2 >= -6: Qhull's dual points at infinity made scipy divide by zero
        H = Polytope([[1.0, 1], [-1, -1], [0, -1]], [5, 5, 6])
        assert not H.is_bounded and H.n_facets == 3
        H3 = Polytope([[1.0, 1, 0], [-1, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], [5, 5, 6, 1, 1])
        assert not H3.is_bounded and H3.n_facets == 5


@pytest.mark.parametrize("d, m", [(4, 40), (5, 30)])
def test_vertices_agree_with_exact_arithmetic_when_cddlib_and_qhull_agree(d, m):
    """Random polytopes: the float vertices (accepted when cddlib and Qhull list the same points,
    without triangulating conv(V), which takes seconds in 6-D) are those of cddlib's exact run."""
    from invsets.geometry import cddwrap

    rng = np.random.default_rng(5 + d)
    A = rng.standard_normal((m, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    b = rng.uniform(1, 2, m)
    V = Polytope(A, b).vertices
    Vx = np.array(cddwrap.exact_h_to_v(A, b)[0], dtype=float)
    assert len(V) == len(Vx)
    d_min = np.linalg.norm(V[:, None, :] - Vx[None, :, :], axis=2)
    assert d_min.min(axis=1).max() <= 1e-9 and d_min.min(axis=0).max() <= 1e-9


def test_a_failed_cddlib_run_is_repaired_by_qhull_and_agrees_with_exact_arithmetic(monkeypatch):
    """A lifted set {(x, u)} in R^5 from the pre-sets of a 3-state, 2-input maximal control
    invariant set, on which cddlib's float double description raises "numerical inconsistency".
    Qhull's vertices (checked complete) replace the exact run, which took 0.7 s per set and 3.6 of
    the 3.8 s of the whole computation; they are the exact vertices up to 1e-9 (Qhull merges
    vertices closer than 1e-10, which the exact list keeps apart)."""
    import cdd

    from invsets.geometry import cddwrap

    data = np.load(Path(__file__).parent / "data" / "cdd_inconsistent_5d.npz")
    A, b = data["A"], data["b"]
    none = (np.zeros((0, 5)), np.zeros(0))
    with pytest.raises(RuntimeError):  # the fixture still defeats cddlib's float run
        cdd.copy_generators(cdd.polyhedron_from_matrix(cddwrap._h_matrix(A, b, *none)))
    V_exact = np.array(cddwrap.exact_h_to_v(A, b)[0], dtype=float)

    def no_exact(*args, **kwargs):
        raise AssertionError("the exact enumeration should not be needed")

    monkeypatch.setattr(cddwrap, "exact_h_to_v", no_exact)
    V = cddwrap.h_to_v(A, b, *none)[0]
    d = np.linalg.norm(V[:, None, :] - V_exact[None, :, :], axis=2)
    assert d.min(axis=1).max() <= 1e-9 and d.min(axis=0).max() <= 1e-9
    assert np.max(V @ A.T - b) <= 1e-9
