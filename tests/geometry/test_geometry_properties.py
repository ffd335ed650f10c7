"""Property-based tests (hypothesis) on random polytopes in 2-4 dimensions.

Two families of inputs:

* convex hulls of random point clouds on a half-integer grid (duplicates,
  collinear and coplanar points are frequent, which is the point), filtered
  to full-dimensional clouds with some room inside;
* random integer halfspace systems around a box (rows may repeat, vanish or
  pass through vertices).

Grid data keeps every decision away from the tolerance: distances between
the objects involved are rational with small denominators, so they are 0 or
clearly larger than 1e-9.

References (independent of invsets): Qhull facets of the cloud
(``geom_helpers.hull_hrep``), HiGHS LPs (extremality of a point, inradius),
cddlib's ``redundant_rows`` called directly, plain numpy evaluation of the
defining inequalities.
"""

from __future__ import annotations

import numpy as np
from geom_helpers import (
    assert_same_rows,
    cdd_irredundant_count,
    hull_distance_to_boundary,
    hull_hrep,
    lp_inradius,
    lp_is_extreme,
)
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial import ConvexHull, QhullError

from invsets import Polytope

SETTINGS = settings(max_examples=30, deadline=None)
HALF = st.integers(-8, 8).map(lambda v: v / 2.0)


@st.composite
def clouds(draw, dims=(2, 3, 4)):
    """A full-dimensional point cloud X on the half-integer grid, with its Qhull hull."""
    d = draw(st.sampled_from(dims))
    k = draw(st.integers(d + 1, 3 * d + 2))
    X = draw(hnp.arrays(np.float64, (k, d), elements=HALF))
    try:
        hull = ConvexHull(X)
    except QhullError:
        assume(False)
    # enough room inside: the centroid of the hull's vertices at least 0.05 from its boundary
    c = X[hull.vertices].mean(axis=0)
    assume(hull_distance_to_boundary(X, c)[0] > 0.05)
    return X


@st.composite
def halfspace_systems(draw):
    """Integer rows a @ x <= a @ c + offset around the box c + [-w, w]^d (always bounded)."""
    d = draw(st.integers(2, 4))
    m = draw(st.integers(0, 10))
    A = draw(hnp.arrays(np.float64, (m, d), elements=st.integers(-3, 3).map(float)))
    c = draw(hnp.arrays(np.float64, (d,), elements=st.integers(-2, 2).map(float)))
    off = draw(hnp.arrays(np.float64, (m,), elements=st.integers(1, 4).map(float)))
    w = float(draw(st.integers(1, 3)))
    A = np.vstack([A, np.eye(d), -np.eye(d)])
    b = np.concatenate([A[:m] @ c + off, c + w, -(c - w)])
    return A, b, c


def _extreme_points(X):
    """Distinct points of X that are not convex combinations of the others (HiGHS LPs)."""
    U = np.unique(X, axis=0)
    return U[[i for i in range(U.shape[0]) if lp_is_extreme(U, i)]]


@SETTINGS
@given(clouds())
def test_vertices_are_the_extreme_points_and_are_contained(X):
    P = Polytope.from_vertices(X)
    ref = _extreme_points(X)
    assert_same_rows(P.vertices, ref, atol=1e-12)
    H = Polytope(P.A, P.b, P.Ae, P.be)  # through cddlib's facets and back
    assert_same_rows(H.vertices, ref, atol=1e-9)
    assert P.contains(ref).all() and H.contains(ref).all()
    assert P.contains(X).all()
    # pushed out by 1% from an interior point, no vertex is contained any more (each lies on a
    # facet, and c is inside, so c + 1.01 (v - c) is beyond that facet by 0.01 dist(c, facet))
    c = ref.mean(axis=0)
    W = c + 1.01 * (ref - c)
    assert not P.contains(W).any()
    assert not H.contains(W).any()
    # facet count: Qhull's facets (coplanar triangles merged)
    assert P.n_facets == hull_hrep(X)[0].shape[0]


@SETTINGS
@given(clouds(), st.data())
def test_intersection_contains_exactly_the_points_of_both(X, data):
    d = X.shape[1]
    Y = data.draw(hnp.arrays(np.float64, (X.shape[0], d), elements=HALF))
    try:
        ConvexHull(Y)
    except QhullError:
        assume(False)
    P, Q = Polytope.from_vertices(X), Polytope.from_vertices(Y)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    Z = rng.uniform(-4.5, 4.5, (200, d))
    dX, dY = hull_distance_to_boundary(X, Z), hull_distance_to_boundary(Y, Z)
    clear = (np.abs(dX) > 1e-6) & (np.abs(dY) > 1e-6)
    inboth = (dX > 0) & (dY > 0)
    R = P & Q
    got = R.contains(Z)
    assert np.array_equal(got[clear], inboth[clear])
    assert np.array_equal(got, P.contains(Z) & Q.contains(Z))
    if not R.is_empty:
        assert P.contains(R.vertices).all() and Q.contains(R.vertices).all()
        assert R.issubset(P) and R.issubset(Q)


@SETTINGS
@given(clouds(), st.data())
def test_affine_image_contains_the_mapped_vertices(X, data):
    d = X.shape[1]
    k = data.draw(st.integers(1, d + 1))
    M = data.draw(hnp.arrays(np.float64, (k, d), elements=st.integers(-2, 2).map(float)))
    t = data.draw(hnp.arrays(np.float64, (k,), elements=HALF))
    P = Polytope.from_vertices(X)
    img = P.affine_map(M, t)
    mapped = X @ M.T + t
    assert img.n == k
    assert img.contains(mapped).all()
    # the image is the convex hull of the mapped points: its vertices are among them
    for v in img.vertices:
        assert np.min(np.linalg.norm(mapped - v, axis=1)) <= 1e-9
    # and the support functions agree in random directions
    rng = np.random.default_rng(0)
    for u in rng.standard_normal((5, k)):
        assert abs(img.support(u) - np.max(mapped @ u)) <= 1e-9 * (1 + np.abs(mapped @ u).max())


@SETTINGS
@given(clouds(), st.data())
def test_preimage_membership_matches_the_mapped_point(X, data):
    d = X.shape[1]
    k = data.draw(st.integers(1, d + 1))
    M = data.draw(hnp.arrays(np.float64, (d, k), elements=st.integers(-2, 2).map(float)))
    t = data.draw(hnp.arrays(np.float64, (d,), elements=HALF))
    P = Polytope.from_vertices(X)
    Q = P.preimage(M, t)
    assert Q.n == k
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    Z = rng.uniform(-3, 3, (150, k))
    image = Z @ M.T + t
    dist = hull_distance_to_boundary(X, image)
    clear = np.abs(dist) > 1e-6
    assert np.array_equal(Q.contains(Z)[clear], (dist > 0)[clear])
    assert np.array_equal(Q.contains(Z), P.contains(image))


@SETTINGS
@given(clouds())
def test_chebyshev_centre_is_inside_with_the_lp_inradius(X):
    P = Polytope.from_vertices(X)
    c, r = P.chebyshev_center()
    assert r > 0 and P.contains(c)
    A, b = hull_hrep(X)
    _, r_ref = lp_inradius(A, b)
    assert abs(r - r_ref) <= 1e-7 * (1 + r_ref)
    # the ball lies inside every Qhull facet
    assert np.all(A @ c + r <= b + 1e-7)


@SETTINGS
@given(clouds(dims=(2, 3)), st.data())
def test_issubset_is_consistent_with_vertices_and_hulls(X, data):
    d = X.shape[1]
    Y = data.draw(hnp.arrays(np.float64, (d + 2, d), elements=HALF))
    P = Polytope.from_vertices(X)
    Q = Polytope.from_vertices(Y)
    # reference: conv(Y) ⊆ conv(X) iff every point of Y satisfies X's Qhull facets
    A, b = hull_hrep(X)
    inside = bool(np.all(Y @ A.T - b <= 1e-7))
    assert Q.issubset(P) == inside
    hull = P.convex_hull(Q)
    assert P.issubset(hull) and Q.issubset(hull)
    assert (P & Q).issubset(P) and (P & Q).issubset(Q)
    assert P.issubset(P) and P.equals(Polytope(P.A, P.b))
    assert hull.equals(Polytope.from_vertices(np.vstack([X, Y])))


@SETTINGS
@given(halfspace_systems())
def test_random_halfspace_systems(system):
    A, b, c = system
    P = Polytope(A, b)
    assert P.is_bounded and P.dim == A.shape[1]
    # irredundant rows: cddlib's own redundancy removal on the same matrix
    assert P.n_facets == cdd_irredundant_count(A, b)
    V = P.vertices
    assert np.all(V @ A.T - b <= 1e-9)  # every vertex satisfies the defining rows
    assert np.all(
        np.sum(np.abs(V @ A.T - b) <= 1e-9, axis=1) >= A.shape[1]
    )  # and is on >= d of them
    assert P.contains(c) and P.contains(V).all()
    W = c + 1.01 * (V - c)
    assert not P.contains(W).any()
    # round trip through the vertices
    Q = Polytope.from_vertices(V)
    assert Q.equals(P) and P.equals(Q)
    cc, r = P.chebyshev_center()
    r_ref = lp_inradius(A, b)[1]
    assert abs(r - r_ref) <= 1e-7 * (1 + r_ref)
    assert P.contains(cc)
    assert P.volume() > 0 and abs(P.volume() - P.volume("cone")) <= 1e-9 * P.volume()
