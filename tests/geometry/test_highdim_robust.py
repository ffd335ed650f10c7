"""Vertex/facet conversion in 4-D and 5-D on nearly degenerate point sets (issue 14).

The case of the issue: ``P`` the hull of 13 random points, ``Q = 0.05 *`` the hull of 6, and
``(P ⊖ Q) ⊕ Q``: the Minkowski sum lists 2500-4500 pairwise vertex sums whose hull has
1100-2200 facets, most of them non-simplicial (Qhull triangulates them into up to 65 000
simplices); Qhull's default merging stops with a topology error on 5-D seeds 5 and 9, and
cddlib's float double description took 20 s and lost facets.  Each of the 20 seeded cases runs
⊖, ⊕, the irredundant facets and their count, the vertices, ``issubset`` both ways, a convex hull
and a projection (:func:`_operations`), and checks every result by routes that do not go through
the code under test (:func:`_check`): numpy evaluation of inequalities on points, support
functions as maxima over point lists against scipy's HiGHS on the computed rows, scipy's Qhull
called directly (the reference facets of ``P``, the vertices of ``P ⊖ Q`` from those facets, the
vertices of every computed H-representation by halfspace intersection), the rank of the points
on each facet, and the exact facet count of ``P`` by cddlib in rational arithmetic.

Measured (``python tests/geometry/test_highdim_robust.py`` prints each case's wall and CPU
seconds for the operations and for the checks, and the load average; 2-core machine shared with
other sessions).  Load average 0.6-0.85: 4-D cases, operations 0.07-0.13 s, checks 0.2-0.4 s;
5-D cases, operations 1.3-2.1 s, checks 1.2-1.9 s (2.6-4.0 s a case).  Load average 3.7-5.0:
5-D operations 3.4-4.9 s, checks 3.2-4.9 s.  In pytest at load about 2: 3.3-5.2 s per 5-D case.
Before (load about 4): 7-29 s per 5-D case, nine of them marked slow.  About two thirds of the
operations' time is Qhull's hull of the 2500-4500 sums and of the 3600 points of the convex hull
(0.7-1.0 s each at low load), and about two thirds of the checks' is scipy's halfspace
intersections (the completeness of the facets).
"""

from __future__ import annotations

from fractions import Fraction
from types import SimpleNamespace

import numpy as np
import pytest

from invsets import Polytope
from invsets.geometry.operations import convex_hull

CASES = [(4, s) for s in range(10)] + [(5, s) for s in range(10)]


def _sets(n, seed):
    rng = np.random.default_rng(seed)
    Pp = rng.normal(size=(13, n))
    Qp = rng.normal(size=(6, n))
    return Pp, Qp, rng


def _operations(n, seed):
    """Every operation under test, evaluated (the lazy representations forced)."""
    Pp, Qp, rng = _sets(n, seed)
    P = Polytope.from_vertices(Pp)
    Q = 0.05 * Polytope.from_vertices(Qp)
    D = P - Q
    VD, VQ, VP = D.vertices, Q.vertices, P.vertices
    DM = D.minimal()
    sums = (VD[:, None, :] + VQ[None, :, :]).reshape(-1, n)
    S = D + Q
    M = S.minimal()
    t = np.full(n, 0.3)
    H = convex_hull(P, Polytope.from_vertices(sums + t))
    HM = H.minimal()
    Pr = S.project([0, 1, 2])
    PrM = Pr.minimal()
    dirs_S, dirs_H, dirs_Pr = rng.normal(size=(30, n)), rng.normal(size=(10, n)), rng.normal(size=(10, 3))
    return SimpleNamespace(
        n=n, Pp=Pp, Qp=Qp, P=P, Q=Q, D=D, S=S, VD=VD, VQ=VQ, VP=VP, DM=DM, sums=sums, t=t,
        P_nf=P.n_facets, D_nf=D.n_facets, S_nf=S.n_facets, H_nf=H.n_facets, Pr_nf=Pr.n_facets,
        M=M, VS=S.vertices, HM=HM, PrM=PrM,
        S_in_P=S.issubset(P), D_in_P=D.issubset(P), P_in_S=P.issubset(S),
        dirs_S=dirs_S, dirs_H=dirs_H, dirs_Pr=dirs_Pr,
        h_H=np.array([H.support(d) for d in dirs_H]), h_Pr=np.array([Pr.support(d) for d in dirs_Pr]),
    )


# -- independent routes ---------------------------------------------------------------------------

def _unit(A, b):
    nr = np.linalg.norm(A, axis=1)
    return A / nr[:, None], b / nr


def _support(A, b, d):
    """max d . x over {A x <= b} by scipy's HiGHS (an LP outside the toolkit)."""
    from scipy.optimize import linprog

    r = linprog(-d, A_ub=A, b_ub=b, bounds=[(None, None)] * d.size, method="highs-ds",
                options={"presolve": False})
    assert r.status == 0
    return -r.fun


def _halfspace_vertices(A, b, interior):
    """Vertices of {A x <= b} (unit rows) by scipy's Qhull (halfspace intersection).

    Qhull's default merging fails on some of these duals (the vertices of a Minkowski sum lie on
    many facets); pre-merging (C-1e-13) or wide merges (Q12) then work.  A joggled run (QJ, the
    last resort) also returns intersections of nearly dependent rows far from any vertex: only
    the feasible points whose active rows have rank n are kept."""
    from scipy.spatial import HalfspaceIntersection, QhullError

    hs = np.hstack([A, -b[:, None]])
    for opts in (None, "C-1e-13", "Q12"):
        try:
            return HalfspaceIntersection(hs, interior, qhull_options=opts).intersections
        except QhullError:
            pass
    X = HalfspaceIntersection(hs, interior, qhull_options="QJ").intersections
    scale = 1.0 + np.abs(b).max()
    R = X @ A.T - b
    X, R = X[R.max(axis=1) <= 1e-8 * scale], R[R.max(axis=1) <= 1e-8 * scale]
    n = A.shape[1]
    return np.array([x for x, r in zip(X, R)
                     if np.linalg.matrix_rank(A[np.abs(r) <= 1e-8 * scale], tol=1e-6) == n]).reshape(-1, n)


def _same_points(X, Y, tol):
    """Every point of each set within tol of a point of the other."""
    from scipy.spatial import cKDTree

    return (cKDTree(Y).query(X)[0].max() <= tol) and (cKDTree(X).query(Y)[0].max() <= tol)


def _check_facets(A, b, pts):
    """The rows (A, b) are exactly the facets of conv(pts) (a full-dimensional point set): every
    point satisfies every row; the points on each row span a hyperplane (a facet, not a redundant
    row); no two rows pass through the same points (one facet listed twice); and every vertex of
    {A x <= b}, by scipy's halfspace intersection, is one of the points (no facet missing).
    Returns those vertices."""
    from scipy.spatial import cKDTree

    n = pts.shape[1]
    scale = 1.0 + np.abs(pts).max()
    tol = 1e-8 * scale
    Au, bu = _unit(A, b)
    rows, points = [], []
    for s in range(0, Au.shape[0], 128):  # blocks of rows: every point against every row
        R = pts @ Au[s:s + 128].T - bu[s:s + 128]
        assert R.max() <= tol
        p, r = np.nonzero(np.abs(R) <= tol)
        points.append(p)
        rows.append(r + s)
    rows, points = np.concatenate(rows), np.concatenate(points)
    m = Au.shape[0]
    # the spread of the points on each row: the eigenvalues of their scatter matrix (the squared
    # singular values of the centred points), all rows at once; n - 1 of them above (1e-6 scale)^2
    cnt = np.bincount(rows, minlength=m).astype(float)
    assert cnt.min() >= n
    X = pts[points]
    s1 = np.stack([np.bincount(rows, X[:, i], minlength=m) for i in range(n)], axis=1)
    s2 = np.stack([np.bincount(rows, X[:, i] * X[:, j], minlength=m) for i in range(n) for j in range(n)],
                  axis=1).reshape(m, n, n)
    scatter = s2 - s1[:, :, None] * s1[:, None, :] / cnt[:, None, None]
    ev = np.linalg.eigvalsh(scatter)
    assert ev[:, 1].min() > (1e-6 * scale) ** 2  # rank n - 1 (ev[:, 0] is ~0: the normal)
    # a facet listed twice: two rows through exactly the same points
    order = np.lexsort((points, rows))
    on_sets = np.split(points[order], np.cumsum(np.bincount(rows, minlength=m))[:-1])
    assert len({s.tobytes() for s in on_sets}) == m
    V = _halfspace_vertices(Au, bu, pts.mean(axis=0))
    assert cKDTree(pts).query(V)[0].max() <= 1e-7 * scale
    return V


def _reference_facets(pts):
    """Unit facet rows of conv(pts) for points in general position, from scipy's ConvexHull."""
    from scipy.spatial import ConvexHull

    eq = ConvexHull(pts).equations
    eq = eq[np.unique(np.round(eq, 12), axis=0, return_index=True)[1]]
    return eq[:, :-1], -eq[:, -1]


def _exact_facet_count(pts):
    """Number of facets of conv(pts) by cddlib in rational arithmetic."""
    import cdd
    import cdd.gmp

    rows = [[Fraction(1)] + [Fraction(float(x)) for x in p] for p in pts]
    mat = cdd.gmp.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)
    ineq = cdd.gmp.copy_inequalities(cdd.gmp.polyhedron_from_matrix(mat))
    return sum(1 for r in ineq.array if any(x != 0 for x in r[1:]))


def _check(o):
    n, sums = o.n, o.sums
    # P: its facet count, exactly
    assert o.P_nf == _exact_facet_count(o.Pp)
    # Q = 0.05 conv(Qp): its vertices are 0.05 times the extreme points of Qp (scipy)
    from scipy.spatial import ConvexHull

    assert _same_points(o.VQ, 0.05 * o.Qp[ConvexHull(o.Qp).vertices], 1e-12)
    # P ⊖ Q from P's reference facets: {x : a x <= b - max_q a q} (numpy over Q's points), whose
    # vertices (scipy's halfspace intersection) are D's vertices
    Ar, br = _reference_facets(o.Pp)
    bd = br - (0.05 * o.Qp @ Ar.T).max(axis=0)
    from scipy.optimize import linprog

    cheb = linprog(np.r_[np.zeros(n), -1.0], A_ub=np.hstack([Ar, np.ones((Ar.shape[0], 1))]), b_ub=bd,
                   bounds=[(None, None)] * n + [(0, None)], method="highs")
    assert cheb.status == 0 and cheb.x[-1] > 1e-6
    VDr = _halfspace_vertices(Ar, bd, cheb.x[:n])
    assert _same_points(o.VD, VDr, 1e-7)
    assert o.D_nf == o.DM.A.shape[0]
    _check_facets(o.DM.A, o.DM.b, o.VD)
    # P ⊖ Q: every vertex of D plus every point of Q stays in P (numpy on P's rows)
    Pa, Pb = _unit(o.P.A, o.P.b)
    assert (sums @ Pa.T - Pb).max() <= 1e-9
    assert (sums @ Ar.T - br).max() <= 1e-9
    # P ⊕ Q: the rows of S.minimal() are exactly the facets of conv(sums), so n_facets is right;
    # S's vertices are those of its rows (halfspace intersection) and are points of the sums
    M = o.M
    assert o.S_nf == M.A.shape[0] > 0
    XS = _check_facets(M.A, M.b, sums)
    scale = 1.0 + np.abs(sums).max()
    assert _same_points(o.VS, XS, 1e-7 * scale)
    from scipy.spatial import cKDTree

    assert cKDTree(sums).query(o.VS)[0].max() <= 1e-7
    # the same set as conv(sums): support functions, LP on S's rows vs maxima over the points
    for d in o.dirs_S:
        assert _support(o.S.A, o.S.b, d) == pytest.approx((sums @ d).max(), rel=1e-8, abs=1e-9)
    # issubset: S ⊆ P (the opening of P lies in P); D ⊆ P as numpy says; P ⊆ S decided by the
    # largest violation of P's points on the facets of conv(sums) (just checked), far from 0
    assert o.S_in_P
    VDa = (o.VD @ Pa.T - Pb).max()
    assert o.D_in_P == bool(VDa <= 1e-9)
    Mu, mu = _unit(M.A, M.b)
    worst = float((o.Pp @ Mu.T - mu).max())
    assert abs(worst) > 1e-6
    assert o.P_in_S == (worst < 0)
    # convex hull of P and S + t: its facets from the points, supports against maxima
    W = np.vstack([o.Pp, sums + o.t])
    assert o.H_nf == o.HM.A.shape[0]
    _check_facets(o.HM.A, o.HM.b, W)
    assert o.h_H == pytest.approx((W @ o.dirs_H.T).max(axis=0), rel=1e-8, abs=1e-9)
    # projection onto the first three coordinates: the facets and supports of the projected sums
    Y = sums[:, :3]
    assert o.Pr_nf == o.PrM.A.shape[0]
    _check_facets(o.PrM.A, o.PrM.b, Y)
    assert o.h_Pr == pytest.approx((Y @ o.dirs_Pr.T).max(axis=0), rel=1e-8, abs=1e-9)


@pytest.mark.parametrize(("n", "seed"), CASES)
def test_difference_then_sum_in_4d_and_5d(n, seed):
    _check(_operations(n, seed))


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


if __name__ == "__main__":  # timings of the operations and of the checks, case by case
    import time

    for n, seed in CASES:
        t0, c0 = time.perf_counter(), time.process_time()
        o = _operations(n, seed)
        t1, c1 = time.perf_counter(), time.process_time()
        _check(o)
        t2, c2 = time.perf_counter(), time.process_time()
        with open("/proc/loadavg") as f:
            load = f.read().split()[0]
        print(f"n={n} seed={seed}: {o.sums.shape[0]} sums, {o.S_nf} facets; operations {t1 - t0:.2f} s "
              f"(cpu {c1 - c0:.2f}), checks {t2 - t1:.2f} s (cpu {c2 - c1:.2f}), load {load}", flush=True)
