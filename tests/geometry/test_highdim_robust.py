"""Vertex/facet conversion in 4-D and 5-D on nearly degenerate point sets (issue 14).

The case of the issue: ``P`` the hull of 13 random points, ``Q = 0.05 *`` the hull of 6, and
``(P ⊖ Q) ⊕ Q``: the Minkowski sum lists 2500-4200 pairwise vertex sums, many nearly coincident,
on which Qhull's default merging stops with a topology error and cddlib's float double
description took 20 s and lost facets.  Every result is checked against routes that do not go
through the code under test: numpy evaluation of the inequalities on the points, support
functions as plain maxima over vertex lists, and the rank of the points on each facet.
"""

from __future__ import annotations

import numpy as np
import pytest

from invsets import Polytope
from invsets.geometry.operations import convex_hull

# the 5-D cases take 10-20 s each on the 2-core machine (Qhull's hull of 2500-4200 points and the
# checks): one runs by default, the other nine with ``./test.sh -m slow``
CASES = ([(4, s) for s in range(10)] + [(5, 0)]
         + [pytest.param(5, s, marks=pytest.mark.slow) for s in range(1, 10)])


def _sets(n, seed):
    rng = np.random.default_rng(seed)
    P = Polytope.from_vertices(rng.normal(size=(13, n)))
    Q = 0.05 * Polytope.from_vertices(rng.normal(size=(6, n)))
    return P, Q, rng


def _unit(A, b):
    nr = np.linalg.norm(A, axis=1)
    return A / nr[:, None], b / nr


def _support(A, b, d):
    """max d . x over {A x <= b} by scipy's HiGHS (an LP outside the toolkit)."""
    from scipy.optimize import linprog

    r = linprog(-d, A_ub=A, b_ub=b, bounds=[(None, None)] * d.size, method="highs")
    assert r.status == 0
    return -r.fun


def _facets_are_facets(A, b, pts):
    """Every point satisfies every row, and every row passes through n affinely independent points."""
    n = pts.shape[1]
    scale = 1.0 + np.abs(pts).max()
    Au, bu = _unit(A, b)
    assert (pts @ Au.T - bu).max() <= 1e-8 * scale
    for a, bi in zip(Au, bu):
        on = pts[np.abs(pts @ a - bi) <= 1e-8 * scale]
        assert on.shape[0] >= n
        assert np.linalg.matrix_rank(on[1:] - on[0], tol=1e-6 * scale) == n - 1


@pytest.mark.parametrize(("n", "seed"), CASES)
def test_difference_then_sum_in_4d_and_5d(n, seed):
    P, Q, rng = _sets(n, seed)
    D = P - Q
    VD, VQ, VP = D.vertices, Q.vertices, P.vertices
    sums = (VD[:, None, :] + VQ[None, :, :]).reshape(-1, n)
    Pa, Pb = _unit(P.A, P.b)
    # P ⊖ Q: every vertex of D plus every point of Q stays in P (numpy on P's rows)
    assert (sums @ Pa.T - Pb).max() <= 1e-9
    S = D + Q
    M = S.minimal()
    assert S.n_facets == M.A.shape[0] > 0
    _facets_are_facets(M.A, M.b, sums)
    # the same set as conv(sums): support functions, LP on S's rows vs maxima over the points
    for d in rng.normal(size=(30, n)):
        assert _support(S.A, S.b, d) == pytest.approx((sums @ d).max(), rel=1e-8, abs=1e-9)
    assert S.issubset(P)
    assert D.issubset(P) == bool((VD @ Pa.T - Pb).max() <= 1e-9)
    # vertices of the sum (through the H-representation) are points of the vertex sums
    VS = S.vertices
    dist = np.linalg.norm(VS[:, None, :] - sums[None, :, :], axis=2).min(axis=1)
    assert dist.max() <= 1e-7
    # convex hull and projection of the same sets, against maxima over vertex lists
    t = np.full(n, 0.3)
    H = convex_hull(P, Polytope.from_vertices(sums + t))
    W = np.vstack([VP, sums + t])
    for d in rng.normal(size=(10, n)):
        assert H.support(d) == pytest.approx((W @ d).max(), rel=1e-8, abs=1e-9)
    Pr = S.project([0, 1, 2])
    for d in rng.normal(size=(10, 3)):
        assert Pr.support(d) == pytest.approx((sums[:, :3] @ d).max(), rel=1e-8, abs=1e-9)


def test_qhull_failure_on_point_sets_is_a_project_error_without_qhull_internals(monkeypatch):
    """When every route fails, the error says what happened in the project's terms."""
    from scipy.spatial import QhullError

    from invsets.errors import SolverError
    from invsets.geometry import qhull

    def boom(*a, **k):
        raise QhullError("QH6271 qhull topology error (qh_check_dupridge): wide merge")

    monkeypatch.setattr(qhull, "_convex_hull", boom)
    V = np.random.default_rng(1).normal(size=(40, 4))
    with pytest.raises(SolverError) as exc:
        qhull._qhull_hrep(V)
    msg = str(exc.value)
    assert "QH6271" not in msg and "convex hull of 40 points in 4-D" in msg
