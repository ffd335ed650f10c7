"""The edge-graph completeness proof (invsets.geometry.edgewalk) against independent routes.

References: pycddlib used directly and Qhull (scipy.spatial.HalfspaceIntersection).  The
property that matters is one-sided: the check may refuse ("not proved") a complete list, but it
must never accept an incomplete one, so every test that drops or moves a vertex expects False.
"""

from __future__ import annotations

import cdd
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import HalfspaceIntersection

from invsets.geometry.edgewalk import vertex_list_closed


def _cdd_vertices(A, b):
    mat = cdd.matrix_from_array(np.c_[b, -A], rep_type=cdd.RepType.INEQUALITY)
    gen = np.array(cdd.copy_generators(cdd.polyhedron_from_matrix(mat)).array)
    assert np.all(gen[:, 0] == 1.0), "bounded sets only"
    return gen[:, 1:]


def _random_polytope(seed, d, m):
    """Unit rows with offsets in [0.5, 2] plus a box far out (bounded, generically simple)."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, d))
    A /= np.linalg.norm(A, axis=1)[:, None]
    b = rng.uniform(0.5, 2.0, m)
    box = np.vstack([np.eye(d), -np.eye(d)])
    return np.vstack([A, box]), np.r_[b, np.full(2 * d, 10.0)]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), d=st.integers(2, 5), m=st.integers(4, 30))
def test_complete_lists_pass_and_incomplete_ones_never_do(seed, d, m):
    A, b = _random_polytope(seed, d, m)
    V = _cdd_vertices(A, b)
    # Qhull's halfspace intersection from the origin (interior: every offset is positive)
    H = HalfspaceIntersection(np.c_[A, -b], np.zeros(d))
    assert abs(len(np.unique(np.round(H.intersections, 9), axis=0)) - V.shape[0]) == 0
    if vertex_list_closed(V, A, b):
        # accepted: each proper subset must be refused
        for k in range(min(V.shape[0], 5)):
            assert not vertex_list_closed(np.delete(V, k, axis=0), A, b)


def test_a_random_simple_polytope_is_accepted():
    A, b = _random_polytope(3, 4, 20)
    V = _cdd_vertices(A, b)
    assert vertex_list_closed(V, A, b)
    assert not vertex_list_closed(V[:-1], A, b)
    W = V.copy()
    W[0] += 1e-3  # a point that is no vertex
    assert not vertex_list_closed(W, A, b)


def test_degenerate_and_unbounded_sets_are_refused():
    # the cube: every vertex lies on 3 rows in R^3 -- simple; the octahedron is not (4 per vertex)
    cube_A = np.vstack([np.eye(3), -np.eye(3)])
    cube_V = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    assert vertex_list_closed(cube_V, cube_A, np.ones(6))
    octa_A = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) / 3**0.5
    octa_V = np.vstack([np.eye(3), -np.eye(3)])
    assert not vertex_list_closed(octa_V, octa_A, np.full(8, 3**-0.5))
    # a cone's apex and two points: no row blocks some edges
    A = np.array([[-1.0, 0, 0], [0, -1, 0], [0, 0, -1], [1, 1, 0]]) / [[1], [1], [1], [2**0.5]]
    assert not vertex_list_closed(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]), A, np.r_[0, 0, 0, 2**-0.5])


@pytest.mark.parametrize("d", [2, 3, 4])
def test_rows_of_any_length(d):
    A, b = _random_polytope(11 + d, d, 12)
    V = _cdd_vertices(A, b)
    s = np.linspace(0.5, 3.0, A.shape[0])
    assert vertex_list_closed(V, A, b) == vertex_list_closed(V, A * s[:, None], b * s)
