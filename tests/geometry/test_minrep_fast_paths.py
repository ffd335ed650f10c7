"""The lean certificate paths of :mod:`invsets.geometry.minrep` and their neighbours.

Every certificate the fast paths accept is checked here by an independent route (scipy's HiGHS
on the same rows): a row proved a facet by a walked witness ray is not implied by the other kept
rows, a row proved redundant by a DAQP multiplier vector or a transferred basis is implied.  Wrong
classifications fed in place of ``daqp.minrep`` must be caught on the per-row LP path and on the
batched path.  Also: the direct DAQP Chebyshev ball against HiGHS, the fast ``Polytope(A, b)``
constructor against the validating one, and the BLAS thread count after ``minimal()``.
"""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import assert_same_rows, fake_minrep, random_offset_system, rng_for, unit_rows
from scipy.optimize import linprog

from invsets import DEFAULT_TOL, Polytope
from invsets.errors import DimensionError, NonFiniteError
from invsets.geometry import minrep
from invsets.geometry.chebyshev import chebyshev_ball
from invsets.geometry.lp import count_lps
from invsets.geometry.redundancy import naive_redundant_rows


def _highs_max(a, G, g):
    res = linprog(-a, A_ub=G, b_ub=g, bounds=(None, None), method="highs")
    assert res.status in (0, 3)
    return np.inf if res.status == 3 else -res.fun


def _kept(A, b):
    import daqp

    red = np.asarray(daqp.minrep(np.ascontiguousarray(A), np.ascontiguousarray(b)))
    return np.flatnonzero(red == 0), np.flatnonzero(red != 0)


def _redundant_claimed_kept(monkeypatch, seed, m, d, count):
    """A random-offset system whose DAQP classification (faked) keeps ``count`` redundant rows
    besides the irredundant ones: ``(A, b)``."""
    A, b = random_offset_system(seed, m, d)
    K, R = _kept(A, b)
    mask = np.ones(m, dtype=int)
    mask[K] = 0
    mask[R[:count]] = 0
    fake_minrep(monkeypatch, minrep, mask)
    return A, b


@pytest.mark.parametrize("d, m", [(3, 120), (4, 150), (5, 200), (6, 200)])
def test_walked_witness_rays_prove_facets(d, m):
    A, b = random_offset_system(7100 + d, m, d)
    y0, _ = chebyshev_ball(A, b)
    K, _ = _kept(A, b)
    AK, bK = A[K], b[K]
    tK = np.full(K.size, DEFAULT_TOL.atol)
    wit, h, th = minrep._kept_witnessed(AK, bK - AK @ y0, tK, blocks=True)
    todo = np.flatnonzero(~wit)
    assert todo.size > 5  # the random-offset family leaves small facets the plain rays miss
    walked = minrep._walked_witnesses(AK, bK, y0, tK, todo, h[todo], th[todo])
    assert not np.any(walked & wit)
    assert walked.sum() >= todo.size // 3  # the walk proves a good part of them
    for j in np.flatnonzero(walked | wit):
        others = np.delete(np.arange(K.size), j)
        # a facet: over the other kept rows, a_j x exceeds b_j by more than the threshold
        assert _highs_max(AK[j], AK[others], bK[others]) > bK[j] + tK[j]


@pytest.mark.parametrize("d, m", [(2, 80), (4, 100), (4, 400), (6, 300)])
def test_removed_row_certificates_prove_redundancy(d, m):
    A, b = random_offset_system(7200 + d + m, m, d)
    K, R = _kept(A, b)
    bound = b[R] + DEFAULT_TOL.bound(b[R])
    proved = minrep._removed_by_lps(A[K], b[K], A[R], bound)
    assert proved.sum() >= 0.9 * R.size
    for i in np.flatnonzero(proved):
        assert _highs_max(A[R[i]], A[K], b[K]) <= bound[i] + 1e-9


def test_transferred_bases_prove_families_of_nearly_parallel_rows():
    # three rows turned slightly away from each facet normal of a cube, each redundant: one LP's
    # basis proves its neighbours (fewer LPs than rows), and every proof holds by HiGHS
    from invsets.geometry.lp import count_lps

    d = 4
    rng = rng_for(7301)
    G = np.vstack([np.eye(d), -np.eye(d)])
    g = np.ones(2 * d)
    rows, offs = [], []
    for i in range(2 * d):
        for k in range(1, 4):
            a = G[i] + 1e-3 * k * rng.standard_normal(d)
            a /= np.linalg.norm(a)
            rows.append(a)
            offs.append(_highs_max(a, G, g) + 1e-4)
    AR, bR = np.array(rows), np.array(offs)
    with count_lps() as c:
        proved = minrep._removed_by_lps(G, g, AR, bR)
    assert proved.all()
    assert c.total < AR.shape[0]
    for a, bd in zip(AR, bR, strict=True):
        assert _highs_max(a, G, g) <= bd


@pytest.mark.parametrize("m", [40, 400])
def test_a_removed_facet_is_caught_on_both_paths(monkeypatch, m):
    # DAQP's true classification with one facet flipped to "redundant": the per-row LPs (40 rows)
    # and the batched dual simplex (400 rows) must both catch it; the repair round puts the
    # facet back, and the rows are the naive baseline's
    A, b = random_offset_system(7400 + m, m, 4)
    K, _ = _kept(A, b)
    mask = np.ones(m, dtype=int)
    mask[K] = 0
    mask[K[0]] = 1
    fake_minrep(monkeypatch, minrep, mask)
    rounds = []
    certify = minrep._certify
    monkeypatch.setattr(minrep, "_certify", lambda *a, **k: rounds.append(k) or certify(*a, **k))
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    assert [r["repaired"] for r in rounds] == [False, True]
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))


@pytest.mark.parametrize("m", [40, 400])
def test_kept_redundant_rows_are_dropped_on_both_paths(monkeypatch, m):
    # five redundant rows claimed as kept: they get no witness, their LPs show them implied, and
    # the rows left are the naive baseline's
    A, b = _redundant_claimed_kept(monkeypatch, 7500 + m, m, 4, 5)
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))


@pytest.mark.parametrize("seed", range(6))
def test_chebyshev_ball_against_highs(seed):
    rng = rng_for(7600 + seed)
    d = 2 + seed % 5
    A, b = unit_rows(rng.standard_normal((30, d)), rng.uniform(-0.3, 2.0, 30))
    y, r = chebyshev_ball(A, b)
    c = np.zeros(d + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([A, np.ones((30, 1))]), b_ub=b,
                  bounds=[(None, None)] * d + [(0, None)], method="highs")
    if res.status == 2:
        assert y is None
        return
    assert res.status == 0
    assert r == pytest.approx(-res.fun, rel=1e-7, abs=1e-9)
    assert np.all(A @ y + r <= b + 1e-8)


def test_chebyshev_ball_of_an_empty_set_and_an_unbounded_one():
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    assert chebyshev_ball(A, np.array([-1.0, -1.0]))[0] is None  # x <= -1 and x >= 1
    y, r = chebyshev_ball(np.array([[1.0, 0.0]]), np.array([1.0]))
    assert r == np.inf


def test_fast_constructor_equals_the_validating_path():
    rng = rng_for(7700)
    A, b = rng.standard_normal((7, 3)), rng.standard_normal(7)
    P = Polytope(A, b)
    Q = Polytope(A.tolist(), b.tolist())  # lists: the validating path
    assert P == Q
    assert P.A is not A and not P.A.flags.writeable and not P.Ae.flags.writeable
    A[0, 0] = 99.0  # the set keeps its own copy
    assert P.A[0, 0] != 99.0
    assert P.Ae.shape == (0, 3) and P.be.shape == (0,)
    bad = np.ones((2, 2))
    bad[1, 1] = np.nan
    with pytest.raises(NonFiniteError):
        Polytope(bad, np.ones(2))
    with pytest.raises(NonFiniteError):
        Polytope(np.ones((2, 2)), np.array([1.0, np.inf]))
    with pytest.raises(DimensionError):
        Polytope(np.ones((2, 2)), np.ones(3))
    with pytest.raises(DimensionError):
        Polytope(np.ones((2, 0)), np.ones(2))


def test_minimal_leaves_the_blas_thread_count_as_it_was():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    before = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    A, b = random_offset_system(7800, 300, 5)
    keep = Polytope(A, b).minimal()
    after = [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
    assert after == before
    assert keep.A.shape[0] == naive_redundant_rows(A, b, DEFAULT_TOL).size
    # the libraries minrep limits (found once; threadpool_info may list more loaded since)
    limited = [c.get_num_threads() for c in minrep._blas_libs()]
    with minrep._one_blas_thread():
        with minrep._one_blas_thread():  # nested: one limit
            inner = [c.get_num_threads() for c in minrep._blas_libs()]
        assert all(k == 1 for k in inner)
        assert all(c.get_num_threads() == 1 for c in minrep._blas_libs())
    assert [c.get_num_threads() for c in minrep._blas_libs()] == limited


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6])
def test_same_rows_as_the_naive_baseline_on_the_benchmark_families(n):
    # the two families of benchmarks/geometry.py, small sizes, fresh seeds
    for m, seed in ((20, 7900 + n), (60, 7950 + n)):
        rng = rng_for(seed)
        A = rng.standard_normal((m, n))
        A /= np.linalg.norm(A, axis=1)[:, None]
        for b in (np.ones(m), rng.uniform(1.0, 2.0, m)):
            P = Polytope(A, b).minimal()
            keep = naive_redundant_rows(A, b, DEFAULT_TOL)
            assert P.A.shape[0] == keep.size
            assert_same_rows(np.hstack([P.A, P.b[:, None]]), np.hstack([A[keep], b[keep, None]]), atol=1e-12)


def test_kept_redundant_rows_go_together_when_their_certificates_allow(monkeypatch):
    # five redundant rows claimed as kept, 40 rows: their DAQP LPs (own row raised) carry Farkas
    # certificates that lean on proved facets only, so all five go at once -- no LP one at a time
    # (the sequential loop asks RowLPs.max) -- and the rows are the naive baseline's
    A, b = _redundant_claimed_kept(monkeypatch, 7540, 40, 4, 5)
    one_by_one = []
    rmax = minrep.RowLPs.max
    monkeypatch.setattr(minrep.RowLPs, "max", lambda self, *a, **k: one_by_one.append(a) or rmax(self, *a, **k))
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    assert len(one_by_one) <= 1  # at most one left whose certificate leaned on an unproved row


def test_implied_together_refuses_certificates_on_unproved_rows():
    # a square with its right side twice (x <= 1 and x <= 1 + 1e-12): each copy's certificate
    # leans on the other; with neither proved, neither may go together
    G = np.array([[1.0, 0], [1.0, 0], [-1, 0], [0, 1], [0, -1]])
    g = np.array([1.0, 1.0 + 1e-12, 1, 1, 1])
    thr = np.full(5, 1e-9)
    Y = np.zeros((2, 5))
    Y[0, 1] = 1.0  # row 0 implied by row 1
    Y[1, 0] = 1.0  # row 1 implied by row 0
    wit = np.array([False, False, True, True, True])
    assert minrep._implied_together(G, g, thr, np.array([0, 1]), Y, wit).size == 0
    wit[1] = True  # row 1 proved to stay: row 0 may go on its certificate
    np.testing.assert_array_equal(minrep._implied_together(G, g, thr, np.array([0]), Y[:1], wit), [0])


@pytest.mark.parametrize("seed", range(6))
def test_polygons_are_certified_by_vertex_arithmetic(monkeypatch, seed):
    # 2-D: DAQP's classification certified without LPs (_certify_planar); the rows are the naive
    # baseline's, and a wrong classification (a facet removed) is refused by the planar check and
    # repaired by the general certificates
    A, b = random_offset_system(7600 + seed, 60, 2)
    y0, _ = chebyshev_ball(A, b)
    K, _ = _kept(A, b)
    mask = np.ones(60, dtype=int)
    mask[K] = 0
    assert minrep._certify_planar(A, b, mask == 0, DEFAULT_TOL) is not None
    with count_lps() as c:
        fake_minrep(monkeypatch, minrep, mask)
        keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    assert c.total == 0
    mask[K[0]] = 1
    assert minrep._certify_planar(A, b, mask == 0, DEFAULT_TOL) is None
    fake_minrep(monkeypatch, minrep, mask)
    np.testing.assert_array_equal(minrep.certified_minrep(A, b, y0, DEFAULT_TOL), naive_redundant_rows(A, b, DEFAULT_TOL))


def test_planar_certificates_of_boxes_and_triangles():
    # parallel (box) or opening (triangle) neighbours: without the row the set is unbounded, so
    # the row stays with no witness point; a redundant row is removed; no LP at all
    box = np.vstack([np.eye(2), -np.eye(2), [[1.0, 1.0]]])
    A, b = unit_rows(box, np.array([3.0, 4.0, 1.0, 2.0, 10.0]))
    keep = minrep._certify_planar(A, b, np.array([True, True, True, True, False]), DEFAULT_TOL)
    np.testing.assert_array_equal(keep, [0, 1, 2, 3])
    tri_A, tri_b = unit_rows(np.array([[1.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]), np.array([1.0, 0.0, 0.0]))
    np.testing.assert_array_equal(minrep._certify_planar(tri_A, tri_b, np.ones(3, dtype=bool), DEFAULT_TOL),
                                  [0, 1, 2])
    # a classification that keeps the redundant row: its neighbours meet inside it, so it goes
    np.testing.assert_array_equal(minrep._certify_planar(A, b, np.ones(5, dtype=bool), DEFAULT_TOL), [0, 1, 2, 3])


def test_planar_peeling_of_converging_rows_matches_the_lp_route():
    # an MPI-like family: rows turning towards a limit direction with converging offsets (all
    # facets), every other one also given shifted out by 0.05 (redundant, next to its original in
    # the angular order), and a box; DAQP (faked) keeps them all: the planar peeling drops the
    # implied rows and gives the naive LP route's rows, with no LP
    k = np.arange(20)
    t = 0.3 + 0.5 * 0.7**k
    A = np.c_[np.cos(t), np.sin(t)]
    b = 1.0 + 0.2 * 0.6**k
    A, b = np.vstack([A, A[::2]]), np.r_[b, b[::2] + 0.05]
    A = np.vstack([A, [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]]])
    b = np.r_[b, 2.0, 2.0, 3.0, 3.0]
    keep = minrep._certify_planar(A, b, np.ones(A.shape[0], dtype=bool), DEFAULT_TOL)
    assert keep is not None
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))


def test_implied_together_composes_chains_of_certificates():
    # x <= 1 (a proved facet), and three copies x <= 1 + 3e-10, 1 + 2e-10, 1 + 1e-10 whose LPs'
    # certificates point each to the next copy and the last to the facet: composed, every copy
    # leans on the facet alone and all three go together; a broken link (a certificate that
    # does not hold) keeps its row and the rows leaning on it for the one-by-one LPs
    G = np.array([[1.0, 0], [1.0, 0], [1.0, 0], [1.0, 0], [-1.0, 0], [0, 1.0], [0, -1.0]])
    g = np.array([1.0, 1 + 3e-10, 1 + 2e-10, 1 + 1e-10, 1.0, 1.0, 1.0])
    thr = np.full(7, 1e-9)
    wit = np.array([True, False, False, False, True, True, True])
    rows = np.array([1, 2, 3])
    Y = np.zeros((3, 7))
    Y[0, 2] = Y[1, 3] = Y[2, 0] = 1.0
    np.testing.assert_array_equal(minrep._implied_together(G, g, thr, rows, Y, wit), [1, 2, 3])
    Y[1, 3] = 0.5  # row 2's certificate no longer reproduces its normal: rows 1 and 2 stay
    np.testing.assert_array_equal(minrep._implied_together(G, g, thr, rows, Y, wit), [3])


@pytest.mark.parametrize("d, m", [(7, 60), (8, 90), (8, 400)])
def test_removed_facets_in_high_dimension_are_caught_before_the_kept_rows(monkeypatch, d, m):
    # from 7 variables on the removed rows are certified first, against every kept row: a facet
    # DAQP removed sends the classification to the repair round before any kept row gets its
    # certificate (no witness ray, LP or RowLPs query of the first round), and the rows kept in
    # the end are the naive baseline's
    A, b = random_offset_system(7700 + d + m, m, d)
    K, _ = _kept(A, b)
    mask = np.ones(m, dtype=int)
    mask[K] = 0
    mask[K[:2]] = 1
    fake_minrep(monkeypatch, minrep, mask)
    rounds, witnessed = [], []
    certify, rays = minrep._certify, minrep._kept_witnessed
    monkeypatch.setattr(minrep, "_certify", lambda *a, **k: rounds.append(k) or certify(*a, **k))
    monkeypatch.setattr(minrep, "_kept_witnessed",
                        lambda *a, **k: witnessed.append(rounds[-1]["repaired"]) or rays(*a, **k))
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    assert len(rounds) >= 2 and not rounds[0]["repaired"] and all(r["repaired"] for r in rounds[1:])
    assert False not in witnessed  # the first round stopped at the removed rows
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))


@pytest.mark.parametrize("d", [7, 8, 9])
def test_early_certificates_leaning_on_dropped_kept_rows_are_redone(monkeypatch, d):
    # redundant rows claimed as kept (the kept rows' LPs drop them) and the removed rows proved
    # first against every kept row; the early certificates of some removed rows are made to lean
    # on a claimed row (a positive multiplier on it): exactly those rows must be decided again,
    # over the rows that stay, and the result is the naive baseline's
    A, b = random_offset_system(7800 + d, 80, d)
    K, R = _kept(A, b)
    claimed = R[: R.size // 2]  # redundant rows claimed as kept
    mask = np.ones(A.shape[0], dtype=int)
    mask[K] = 0
    mask[claimed] = 0
    fake_minrep(monkeypatch, minrep, mask)
    kept_rows = np.flatnonzero(mask == 0)
    lean_on = int(np.searchsorted(kept_rows, claimed[0]))  # its position among the kept rows
    calls = []
    removed_rows = minrep._removed_rows

    def spied(AK, bK, AR, bR, y0, iters):
        out = removed_rows(AK, bK, AR, bR, y0, iters)
        calls.append(AR.copy())
        if len(calls) == 1 and out is not None and not isinstance(out[0], str):
            out[1][::2, lean_on] += 1e-3  # every other certificate now leans on a dropped row
        return out

    monkeypatch.setattr(minrep, "_removed_rows", spied)
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    removed = np.flatnonzero(mask == 1)
    assert len(calls) == 2
    np.testing.assert_array_equal(calls[0], A[removed])  # first against every kept row
    np.testing.assert_array_equal(calls[1], A[removed[::2]])  # then only the rows leaning on it


@pytest.mark.parametrize("m", [40, 120])
def test_no_lp_is_asked_of_daqp_twice(monkeypatch, m):
    # kept rows whose DAQP answers prove nothing go to the one-at-a-time loop (here all of them:
    # no certificates taken together); the loop's first LP is the one DAQP answered already, and
    # that answer is finished, not asked for again -- and the rows are the naive baseline's
    import daqp

    A, b = _redundant_claimed_kept(monkeypatch, 7600 + m, m, 5, 4)
    monkeypatch.setattr(minrep, "_implied_together", lambda *args: np.zeros(0, dtype=int))
    monkeypatch.setattr(minrep, "_walk_pays", lambda r, k: False)  # more rows for the LPs
    seen, repeated = set(), []
    solve = daqp.solve

    def counted(H, f, A_, bu, bl=None, sense=None, **kw):
        key = (np.asarray(f).tobytes(), np.asarray(A_).tobytes(), np.asarray(bu).tobytes(),
               None if sense is None else np.asarray(sense).tobytes())
        if key in seen:
            repeated.append(key)
        seen.add(key)
        return solve(H, f, A_, bu, bl, sense, **kw)

    monkeypatch.setattr(daqp, "solve", counted)
    y0, _ = chebyshev_ball(A, b)
    keep = minrep.certified_minrep(A, b, y0, DEFAULT_TOL)
    np.testing.assert_array_equal(keep, naive_redundant_rows(A, b, DEFAULT_TOL))
    assert seen and not repeated
