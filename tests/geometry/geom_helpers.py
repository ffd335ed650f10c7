"""Independent reference routes for the geometry tests.

Nothing here calls :mod:`invsets`: the references come from cddlib used
directly (through pycddlib, with its own redundancy removal), from Qhull
(``scipy.spatial``), from HiGHS (``scipy.optimize.linprog``) or from closed
formulas.
"""

from __future__ import annotations

import cdd
import numpy as np
from scipy.optimize import linear_sum_assignment, linprog
from scipy.spatial import ConvexHull


def rng_for(seed: int) -> np.random.Generator:
    """A numpy Generator; the seed is printed so that a failure can be replayed."""
    print(f"numpy seed = {seed}")
    return np.random.default_rng(seed)


def unit_rows(A, b):
    """``(A, b)`` with every row scaled to unit Euclidean norm."""
    nr = np.linalg.norm(A, axis=1)
    return A / nr[:, None], b / nr


def random_offset_system(seed: int, m: int, d: int):
    """``m`` unit rows in ``R^d`` with normals from a normal draw and offsets uniform in [1, 2]
    (many redundant rows): the benchmark's random-offset family."""
    rng = rng_for(seed)
    return unit_rows(rng.standard_normal((m, d)), rng.uniform(1.0, 2.0, m))


def fake_minrep(monkeypatch, module, mask):
    """Make ``module``'s DAQP (``module._daqp``) answer every ``minrep`` call with ``mask``
    (0 = kept), so that a test can hand the certificates a chosen, possibly wrong, verdict."""
    class Fake:
        @staticmethod
        def minrep(A, b):
            return np.asarray(mask, dtype=np.int32)

    monkeypatch.setattr(module, "_daqp", Fake)


def assert_same_rows(X, Y, atol=1e-7):
    """``X`` and ``Y`` hold the same points up to a permutation of the rows (and ``atol``)."""
    X, Y = np.atleast_2d(np.asarray(X, float)), np.atleast_2d(np.asarray(Y, float))
    assert X.shape == Y.shape, (
        f"{X.shape[0]} points vs {Y.shape[0]} points (shapes {X.shape}, {Y.shape})"
    )
    if X.shape[0] == 0:
        return
    D = np.linalg.norm(X[:, None, :] - Y[None, :, :], axis=2)
    r, c = linear_sum_assignment(D)
    worst = D[r, c].max()
    assert worst <= atol, f"point sets differ: worst matched distance {worst:.3g} > {atol:.3g}"


def cdd_matrix(A, b, lin=()):
    A, b = np.asarray(A, float), np.asarray(b, float)
    return cdd.matrix_from_array(
        np.hstack([b[:, None], -A]), rep_type=cdd.RepType.INEQUALITY, lin_set=lin
    )


def cdd_irredundant_count(A, b) -> int:
    """Number of rows of ``A x <= b`` that cddlib's ``redundant_rows`` keeps."""
    mat = cdd_matrix(A, b)
    return A.shape[0] - len(cdd.redundant_rows(mat))


def cdd_canonical(A, b):
    """cddlib's canonical form: ``(number of inequality rows, number of equality rows)``."""
    mat = cdd_matrix(A, b)
    cdd.matrix_canonicalize(mat)
    n_rows = len(mat.array)
    n_lin = len(mat.lin_set)
    return n_rows - n_lin, n_lin


def hull_hrep(V):
    """Qhull facets of a full-dimensional ``conv(V)``: unit rows ``(A, b)``, coplanar merged."""
    eq = ConvexHull(V).equations
    A, b = eq[:, :-1], -eq[:, -1]
    # triangulated facets of one face share (up to rounding) one hyperplane
    key = np.round(np.hstack([A, b[:, None]]), 8)
    _, idx = np.unique(key, axis=0, return_index=True)
    return A[np.sort(idx)], b[np.sort(idx)]


def hull_contains(V, X, margin=0.0):
    """Membership in ``conv(V)`` (Qhull facets) for points at least ``margin`` inside."""
    A, b = hull_hrep(V)
    return np.all(np.atleast_2d(X) @ A.T - b <= -margin, axis=1)


def hull_distance_to_boundary(V, X):
    """Signed distance of the points to the boundary of ``conv(V)`` (positive inside)."""
    A, b = hull_hrep(V)
    return np.min(b - np.atleast_2d(X) @ A.T, axis=1)


def lp_is_extreme(V, i) -> bool:
    """Whether ``V[i]`` is outside the convex hull of the other points (HiGHS feasibility LP)."""
    others = np.delete(V, i, axis=0)
    k = others.shape[0]
    # lambda >= 0, sum lambda = 1, others^T lambda = V[i]
    A_eq = np.vstack([others.T, np.ones((1, k))])
    b_eq = np.concatenate([V[i], [1.0]])
    res = linprog(np.zeros(k), A_eq=A_eq, b_eq=b_eq, bounds=(0, None), method="highs")
    return res.status == 2  # infeasible: not a convex combination of the others


def lp_inradius(A, b):
    """Largest ball in ``{x : A x <= b}`` (HiGHS): ``(center, radius)``."""
    A, b = np.asarray(A, float), np.asarray(b, float)
    norms = np.linalg.norm(A, axis=1)
    n = A.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    res = linprog(
        c,
        A_ub=np.hstack([A, norms[:, None]]),
        b_ub=b,
        bounds=[(None, None)] * n + [(0, None)],
        method="highs",
    )
    assert res.status == 0, res.message
    return res.x[:n], res.x[-1]


def lp_support(A, b, d, Ae=None, be=None):
    """``max d @ x`` over ``{A x <= b, Ae x = be}`` with HiGHS (``inf`` if unbounded)."""
    kw = {}
    if Ae is not None and len(Ae):
        kw = dict(A_eq=Ae, b_eq=be)
    res = linprog(-np.asarray(d, float), A_ub=A, b_ub=b, bounds=(None, None), method="highs", **kw)
    if res.status == 3:
        return np.inf
    assert res.status == 0, res.message
    return -res.fun


def box_support(lo, hi, d):
    """Support function of a box, by the formula ``sum_i max(lo_i d_i, hi_i d_i)``."""
    lo, hi, d = (np.asarray(x, float) for x in (lo, hi, d))
    return float(np.sum(np.maximum(lo * d, hi * d)))


def tangent_line_depths(theta):
    """For the tangent lines ``cos t x + sin t y <= 1`` (angles sorted, spanning the circle),
    how far each line cuts into the polygon of its two neighbours (0 would mean redundant).

    The neighbours at angles a < c meet at distance ``1 / cos((c - a)/2)`` in direction
    ``(a + c)/2``; the line at angle t is at ``cos(t - (a + c)/2) / cos((c - a)/2) - 1`` there.
    """
    t = np.asarray(theta, float)
    a, c = np.roll(t, 1), np.roll(t, -1)
    a = np.where(a > t, a - 2 * np.pi, a)
    c = np.where(c < t, c + 2 * np.pi, c)
    return np.cos(t - (a + c) / 2) / np.cos((c - a) / 2) - 1


def highs_max_tight(a, G, g):
    """``max a . x  s.t.  G x <= g`` by scipy's HiGHS at tight tolerances (at its default 1e-7 it
    stops up to ~1e-7 below the optimum of nearly degenerate LPs); the LP must have an optimum."""
    res = linprog(-a, A_ub=G, b_ub=g, bounds=(None, None), method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0, res.message
    return -res.fun


def near_parallel_lp(rng, d, m):
    """Families of nearly parallel unit rows (as an MPI iteration leaves them), a box around them,
    and an objective within 1e-7 of one of them: DAQP's proximal LP iterations stop inside the
    optimal face there, with multipliers that miss a 1e-9 certificate.  ``(a, G, g)``."""
    base = rng.standard_normal((m // 4, d))
    G = np.vstack([base + 1e-6 * rng.standard_normal(base.shape) for _ in range(4)])
    G = np.vstack([G, np.eye(d), -np.eye(d)])
    G /= np.linalg.norm(G, axis=1)[:, None]
    g = 1.0 + 0.01 * rng.random(G.shape[0])
    a = G[0] + 1e-7 * rng.standard_normal(d)
    return a, np.ascontiguousarray(G), g
