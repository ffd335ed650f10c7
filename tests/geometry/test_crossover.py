"""The crossover that finishes DAQP's uncertified LP answers (``lp._certify._crossover`` and
``_polish``, called by ``lp._daqp_backend._daqp_max``), checked against scipy's HiGHS called
directly and against hand-solved LPs."""

from __future__ import annotations

import numpy as np
import pytest
from geom_helpers import highs_max_tight, near_parallel_lp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lp_helpers import near_parallel_answers

import invsets.geometry.lp._daqp_backend as db
from invsets.geometry.lp._certify import _CERT_TOL, _certified, _crossover, _polish

pytestmark = pytest.mark.skipif(not db.available(), reason="DAQP not installed")


def _box(d):
    return np.vstack([np.eye(d), -np.eye(d)]), np.ones(2 * d)


def test_crossover_from_the_middle_of_a_facet_reaches_a_vertex():
    G, g = _box(3)
    a = np.array([1.0, 0.0, 0.0])  # max x1 over the cube: the whole facet x1 = 1 is optimal
    x = np.array([1.0, 0.2, -0.3])  # a point inside that facet, row 0 active
    B, Binv = _crossover(a, G, g, x, [0])
    assert 0 in B and len(set(B)) == 3
    np.testing.assert_allclose(Binv @ G[B], np.eye(3), atol=1e-12)
    v = Binv @ g[B]
    assert np.all(G @ v <= g + 1e-12) and v[0] == pytest.approx(1.0)  # a feasible vertex, same value
    val, xo, y = _polish(a, G, g, B, 6, Binv)
    assert val == pytest.approx(1.0) and _certified(a, G, g, xo, y, val, _CERT_TOL)


def test_crossover_with_no_active_row_starts_from_the_coordinates():
    G, g = _box(4)
    a = np.array([1.0, 2.0, -1.0, 0.5])
    B, Binv = _crossover(a, G, g, np.zeros(4), [])
    out = _polish(a, G, g, B, 8, Binv)
    assert out is not None and out[0] == pytest.approx(4.5)  # sum |a_i|


def test_crossover_refuses_an_unbounded_direction():
    G = np.array([[1.0, 0.0]])  # x1 <= 1 only: max x1 + x2 is unbounded
    assert _crossover(np.array([1.0, 1.0]), G, np.ones(1), np.array([1.0, 0.0]), [0]) is None


@pytest.mark.parametrize("d", [4, 5, 6])
def test_refused_daqp_answers_finished_by_the_crossover_agree_with_highs(d):
    # the crossover on its own (in _daqp_max the face LP goes first and finishes many of them):
    # from DAQP's point and active rows to a vertex, then the polish; whatever certifies is the
    # optimum, and the facade's answer (face LP, crossover or next back end) is too
    finished = 0
    for a, G, g, out in near_parallel_answers(1000 + d, d):
        assert out is not None
        x, y, refused = out
        best = highs_max_tight(a, G, g)
        if refused:
            vertex = _crossover(a, G, g, x, np.flatnonzero(y > 0.0))
            res = None if vertex is None else _polish(a, G, g, vertex[0], db._POLISH_PIVOTS * d, vertex[1])
            if res is not None:
                assert _certified(a, G, g, res[1], res[2], res[0], _CERT_TOL)
                assert res[0] == pytest.approx(best, abs=1e-8)
                finished += 1
        facade = db._daqp_max(a, G, g)
        if facade is not None:
            assert facade[0] == pytest.approx(best, abs=1e-8)
    assert finished >= 5, finished  # the crossover did run and certify (not a vacuous check)


def test_no_crossover_outside_its_dimensions(monkeypatch):
    calls = []
    monkeypatch.setattr(db, "_crossover", lambda *a: calls.append(a) or None)
    rng = np.random.default_rng(7)
    for d in (2, 3, 7, 8):
        for _ in range(10):
            db._daqp_max(*near_parallel_lp(rng, d, 40))
    assert calls == []
    assert not db.crossover_applies(3) and db.crossover_applies(4) and db.crossover_applies(6)
    assert not db.crossover_applies(7)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), d=st.integers(2, 6), k=st.integers(0, 3))
def test_crossover_and_polish_from_any_face_point_reach_the_optimum(seed, d, k):
    """From a point on ``k`` random facets of a random bounded polytope (not a vertex), the
    crossover reaches a feasible vertex no worse than the point, and whatever the polish then
    certifies is HiGHS's optimum."""
    rng = np.random.default_rng(seed)
    G = rng.standard_normal((4 * d, d))
    G = np.vstack([G, np.eye(d), -np.eye(d)])  # bounded
    G /= np.linalg.norm(G, axis=1)[:, None]
    g = 1.0 + rng.random(G.shape[0])
    a = rng.standard_normal(d)
    k = min(k, d - 1)
    # a point on k facets: from the origin (interior), walk to k rows in turn within their intersection
    x, active = np.zeros(d), []
    for _ in range(k):
        if active:
            Q, _ = np.linalg.qr(G[active].T, mode="complete")
            p = Q[:, len(active):] @ rng.standard_normal(d - len(active))
        else:
            p = rng.standard_normal(d)
        Gp = G @ p
        Gp[active] = 0.0
        up = np.flatnonzero(Gp > 1e-9)
        t = (g[up] - G[up] @ x) / Gp[up]
        j = int(up[t.argmin()])
        x = x + t.min() * p
        active.append(j)
    out = _crossover(a, G, g, x, active)
    assert out is not None
    B, Binv = out
    v = Binv @ g[B]
    assert np.all(G @ v <= g + 1e-9) and a @ v >= a @ x - 1e-9
    res = _polish(a, G, g, B, 10 * d, Binv)
    if res is not None:
        assert _certified(a, G, g, res[1], res[2], res[0], _CERT_TOL)
        assert res[0] == pytest.approx(highs_max_tight(a, G, g), abs=1e-8)


@pytest.mark.parametrize("d", [2, 3, 5, 8])
def test_max_linear_many_gives_what_max_linear_gives(d):
    """The batched LPs of one system (one DAQP loop, certificates checked together) against the
    LPs one by one, on systems of nearly parallel rows where DAQP's answers are often refused
    (crossover, cddlib or HiGHS decide those), and against HiGHS at tight tolerances."""
    from invsets.geometry.lp import count_lps, max_linear, max_linear_many

    rng = np.random.default_rng(500 + d)
    a0, G, g = near_parallel_lp(rng, d, 40)
    C = np.vstack([a0, G[:6] + 1e-7 * rng.standard_normal((6, d)), rng.standard_normal((5, d))])
    with count_lps() as many:
        batch = max_linear_many(C, G, g)
    with count_lps() as single:
        one = [max_linear(c, G, g) for c in C]
    assert many.total == single.total  # the same LPs, the same back ends
    for c, (v1, x1), (v2, x2) in zip(C, batch, one):
        assert v1 == v2 and np.array_equal(x1, x2)
        assert v1 == pytest.approx(highs_max_tight(c, G, g), abs=1e-8)


def test_certified_rows_is_certified_row_by_row():
    from invsets.geometry.lp._certify import _certified_rows

    rng = np.random.default_rng(3)
    G, g = _box(3)
    C = rng.standard_normal((6, 3))
    X = np.sign(C)  # the maximisers over the cube
    Y = np.hstack([np.maximum(C, 0), np.maximum(-C, 0)])  # exact multipliers
    vals = np.abs(C).sum(axis=1)
    X[1, 0] += 1e-6  # infeasible point
    Y[2, 0] += 1e-6  # residual in G^T y = a
    Y[3] = -Y[3]  # negative multipliers
    vals[4] += 1e-6  # value off
    got = _certified_rows(C, G, g, X, Y, vals, _CERT_TOL)
    want = [_certified(C[r], G, g, X[r], Y[r], vals[r], _CERT_TOL) for r in range(6)]
    assert got.tolist() == want == [True, False, False, False, False, True]
