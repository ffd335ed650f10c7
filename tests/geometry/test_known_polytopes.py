"""Facet, vertex counts and volumes of polytopes known in closed form.

References (hand derivations, standard formulas):

* d-simplex conv{0, e_1..e_d} = {x >= 0, sum x <= 1}: d + 1 facets, d + 1
  vertices, volume 1/d! (iterated integral of the unit simplex).
* cube [-1, 1]^d: 2d facets (x_i = +-1), 2^d vertices (sign vectors), volume 2^d.
* cross-polytope conv{+-e_i}: one facet s @ x <= 1 per sign vector s (2^d),
  2d vertices, volume 2^d / d! (2^d orthants, each a simplex of volume 1/d!).
* regular hexagon of circumradius r: 6 facets, 6 vertices, area 3 sqrt(3)/2 r^2
  (six equilateral triangles of side r).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import cross_facts, cube_facts, known_sets, simplex_facts
from geom_helpers import assert_same_rows, rng_for
from scipy.spatial import ConvexHull

from invsets import Polytope

DIMS = [2, 3, 4, 5]
FAMILIES = {
    "simplex": simplex_facts,
    "cube": cube_facts,
    "cross": cross_facts,
}


def _make(family, d, rep, simplex, cube, cross_polytope):
    return {"simplex": simplex, "cube": cube, "cross": cross_polytope}[family](d, rep)


@pytest.mark.parametrize("rep", ["H", "V"])
@pytest.mark.parametrize("d", DIMS)
@pytest.mark.parametrize("family", list(FAMILIES))
def test_counts_and_volumes(family, d, rep, simplex, cube, cross_polytope):
    P = _make(family, d, rep, simplex, cube, cross_polytope)
    facts = FAMILIES[family](d)
    assert P.n == d and P.dim == d and P.is_full_dim
    assert P.is_bounded and not P.is_empty
    assert P.n_facets == facts["n_facets"]
    assert P.n_vertices == facts["n_vertices"]
    assert P.n_equalities == 0
    assert P.volume("qhull") == pytest.approx(facts["volume"], rel=1e-10)
    assert P.volume("cone") == pytest.approx(facts["volume"], rel=1e-10)
    assert P.volume("qhull") == pytest.approx(P.volume("cone"), rel=1e-10)


@pytest.mark.parametrize("d", DIMS)
def test_vertex_lists_match_the_definitions(d, simplex, cube, cross_polytope):
    import itertools

    # H-forms must enumerate exactly the points used to define the V-forms
    assert_same_rows(simplex(d, "H").vertices, np.vstack([np.zeros(d), np.eye(d)]), atol=1e-9)
    assert_same_rows(
        cube(d, "H").vertices, np.array(list(itertools.product([-1, 1], repeat=d))), atol=1e-9
    )
    assert_same_rows(cross_polytope(d, "H").vertices, np.vstack([np.eye(d), -np.eye(d)]), atol=1e-9)


@pytest.mark.parametrize("d", DIMS)
def test_facets_of_v_forms_are_the_defining_rows(d, simplex, cube, cross_polytope):
    import itertools

    # a facet row, scaled to unit norm, must be one of the defining inequalities
    def unit_rows(P):
        M = P.minimal()
        return np.hstack([M.A, M.b[:, None]])

    S = np.vstack(
        [np.hstack([-np.eye(d), np.zeros((d, 1))]), np.r_[np.ones(d), 1.0] / math.sqrt(d)]
    )
    assert_same_rows(unit_rows(simplex(d, "V")), S, atol=1e-9)
    C = np.vstack(
        [np.hstack([np.eye(d), np.ones((d, 1))]), np.hstack([-np.eye(d), np.ones((d, 1))])]
    )
    assert_same_rows(unit_rows(cube(d, "V")), C, atol=1e-9)
    signs = np.array(list(itertools.product([-1.0, 1.0], repeat=d)))
    X = np.hstack([signs, np.ones((2**d, 1))]) / math.sqrt(d)
    assert_same_rows(unit_rows(cross_polytope(d, "V")), X, atol=1e-9)


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
@pytest.mark.parametrize("rep", ["H", "V"])
def test_regular_hexagon(r, rep, hexagon):
    P = hexagon(r, rep, phase=0.3)
    assert (P.n_facets, P.n_vertices, P.dim) == (6, 6, 2)
    area = 3 * math.sqrt(3) / 2 * r**2
    assert P.volume() == pytest.approx(area, rel=1e-12)
    assert P.volume("cone") == pytest.approx(area, rel=1e-12)
    # every vertex at distance r from the centre, every facet at the apothem r*sqrt(3)/2
    assert np.allclose(np.linalg.norm(P.vertices, axis=1), r)
    M = P.minimal()
    assert np.allclose(M.b, r * math.sqrt(3) / 2)


@pytest.mark.parametrize("d", [6])
def test_six_dimensional_families(d, simplex, cube, cross_polytope):
    for P, facts in (
        (simplex(d, "H"), simplex_facts(d)),
        (cube(d, "V"), cube_facts(d)),
        (cross_polytope(d, "V"), cross_facts(d)),
    ):
        assert (P.n_facets, P.n_vertices) == (facts["n_facets"], facts["n_vertices"])
        assert P.volume() == pytest.approx(facts["volume"], rel=1e-9)
    # the cone route recurses over faces of faces, each face measured once (3^6 = 729 faces of
    # the cube; without the memo the cube took seconds, 11x more per dimension)
    assert simplex(d, "V").volume("cone") == pytest.approx(1 / math.factorial(d), rel=1e-9)
    for P, facts in ((cube(d, "V"), cube_facts(d)), (cross_polytope(d, "V"), cross_facts(d))):
        assert P.volume("cone") == pytest.approx(facts["volume"], rel=1e-9)


@pytest.mark.parametrize("k", [pytest.param(k, id=k.name) for k in known_sets()])
def test_catalogue_facts(k):
    P = k.P
    assert P.n == k.n
    assert P.dim == k.dim
    assert P.is_empty == (k.dim == -1)
    assert P.n_facets == k.n_facets
    assert P.n_equalities == k.n_equalities
    if k.n_vertices is None:
        assert not P.is_bounded
    else:
        assert P.is_bounded
        assert P.n_vertices == k.n_vertices
    for method in ("qhull", "cone"):
        v = P.volume(method)
        if math.isinf(k.volume):
            assert v == math.inf
        else:
            assert v == pytest.approx(k.volume, rel=1e-10, abs=1e-14)


def test_affine_images_scale_volume_by_the_determinant():
    # vol(M P + t) = |det M| vol(P) (change of variables); P the 3-cube of volume 8
    rng = rng_for(20261213)
    P = Polytope.box(-np.ones(3), np.ones(3))
    for _ in range(3):
        M = rng.standard_normal((3, 3))
        Q = P.affine_map(M, rng.standard_normal(3))
        ref = 8.0 * abs(np.linalg.det(M))
        assert Q.volume() == pytest.approx(ref, rel=1e-9)
        assert Q.volume("cone") == pytest.approx(ref, rel=1e-9)
        assert (Q.n_facets, Q.n_vertices) == (6, 8)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_random_hulls_volume_routes_agree(d):
    # random points: Qhull's own volume of the point cloud is the reference for both routes
    rng = rng_for(1000 + d)
    X = rng.standard_normal((3 * d if d < 5 else d + 5, d))
    P = Polytope.from_vertices(X)
    ref = ConvexHull(X).volume
    assert P.volume("qhull") == pytest.approx(ref, rel=1e-10)
    assert P.volume("cone") == pytest.approx(ref, rel=1e-9)
    # the H-form gives the same volume (vertices re-enumerated by cddlib)
    H = Polytope(P.A, P.b, P.Ae, P.be)
    assert H.volume("cone") == pytest.approx(ref, rel=1e-9)


def test_unknown_volume_method_is_rejected(unit_box):
    with pytest.raises(ValueError):
        unit_box.volume("monte-carlo")
