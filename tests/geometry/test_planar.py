"""Polygon vertices by angular order (invsets.geometry.planar) against Qhull and cddlib.

The references are independent of the code under test: Qhull's convex hull of the generating
points (scipy.spatial.ConvexHull) for the vertices, and pycddlib used directly.  The refusals
(``None``) are checked on sets where the angular route must not answer: unbounded sets, a
redundant row, nearly parallel neighbours.
"""

from __future__ import annotations

import cdd
import numpy as np
import pytest
from geom_helpers import unit_rows
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, cKDTree

from invsets import Polytope
from invsets.geometry.planar import polygon_vertices


def _hull_rows(P):
    """Unit facet rows of Qhull's hull of the points P (rows ``a x <= b``), merged duplicates."""
    h = ConvexHull(P)
    A, b = h.equations[:, :2], -h.equations[:, 2]
    A, b = unit_rows(A, b)
    key = np.round(A, 12)
    _, first = np.unique(key, axis=0, return_index=True)
    return A[first], b[first], P[h.vertices]


def _same_points(V, W, tol):
    return V.shape == W.shape and cKDTree(W).query(V)[0].max() <= tol and cKDTree(V).query(W)[0].max() <= tol


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(3, 60), scale=st.floats(1e-3, 1e3))
def test_vertices_of_random_polygons_match_qhull(seed, k, scale):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(k, 2)) * scale + rng.normal(size=2) * scale
    A, b, W = _hull_rows(P)
    V = polygon_vertices(A, b)
    if V is None:  # refused (nearly parallel neighbours): allowed, never a wrong answer
        return
    assert _same_points(V, W, 1e-9 * (1 + np.abs(W).max()))
    # counter-clockwise: positive signed area (shoelace)
    area = 0.5 * np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
    assert area > 0
    np.testing.assert_allclose(area, ConvexHull(W).volume, rtol=1e-9)


def test_regular_polygon_against_cddlib():
    t = 2 * np.pi * np.arange(17) / 17
    A = np.c_[np.cos(t), np.sin(t)]
    b = np.full(17, 2.0)
    mat = cdd.matrix_from_array(np.c_[b, -A], rep_type=cdd.RepType.INEQUALITY)
    gen = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(mat)).array)
    W = gen[:, 1:]
    V = polygon_vertices(A, b)
    assert _same_points(V, W, 1e-12)


@pytest.mark.parametrize(
    "A, b",
    [
        ([[1, 0], [0, 1], [-1, 0]], [1, 1, 1]),  # a half strip: unbounded (gap of pi)
        ([[1, 0], [0, 1]], [1, 1]),  # two rows
        ([[1, 0], [0, 1], [-1, 0], [0, -1], [1, 1]], [1, 1, 1, 1, 5]),  # x + y <= 5 is redundant
        ([[1, 0], [np.cos(1e-9), np.sin(1e-9)], [0, 1], [-1, 0], [0, -1]], [1, 1, 1, 1, 1]),  # near-parallel
    ],
)
def test_refusals(A, b):
    A, b = unit_rows(np.array(A, dtype=float), np.array(b, dtype=float))
    assert polygon_vertices(A, b) is None


def test_polytope_vertices_take_the_planar_route_and_agree_with_cddlib():
    # a 2-D polytope's vertices (through the planar route) against cddlib's on the same rows
    rng = np.random.default_rng(5)
    P = Polytope.from_vertices(rng.normal(size=(30, 2)))
    H = Polytope(P.A, P.b)  # an H-polytope: its vertices come from its canonical rows
    V = H.vertices
    A, b = H.minimal().A, H.minimal().b
    assert polygon_vertices(A, b) is not None
    mat = cdd.matrix_from_array(np.c_[b, -A], rep_type=cdd.RepType.INEQUALITY)
    W = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(mat)).array)[:, 1:]
    assert _same_points(V, W, 1e-9)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(3, 40))
def test_merge_consecutive_matches_the_kd_tree_merge(seed, k):
    # a convex polygon in angular order with some vertices repeated up to rounding: merging
    # neighbours gives the same points as the k-d tree merge of any point set (qhull._unique_points)
    from invsets.geometry.planar import merge_consecutive
    from invsets.geometry.qhull import _unique_points

    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, k))
    V = np.c_[np.cos(t), np.sin(t)] * rng.uniform(0.1, 100)
    rep = rng.random(k) < 0.3
    W = np.repeat(V, np.where(rep, 2, 1), axis=0)
    W = W + rng.normal(scale=1e-13, size=W.shape) * (1 + np.abs(W).max())
    got, ref = merge_consecutive(W, 1e-9), _unique_points(W, 1e-9)
    assert got.shape == ref.shape
    assert _same_points(got, ref, 1e-11 * (1 + np.abs(W).max()))
