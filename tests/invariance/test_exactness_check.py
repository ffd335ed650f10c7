"""The exactness check at the end of the MPI iteration (``finitely determined`` against
``tolerance`` when a unit eigenvalue leaves rows dropped with a zero cut): the tight LP duals of
the rows dropped without a clear margin (``_exactness.NearRows.hold``) must decide as the independent route
does -- the vertices of the final set (cddlib, Qhull or the edge-graph proof) checked against
every successor row."""

from __future__ import annotations

import numpy as np
import pytest

import invsets.invariance._mpi_float as mf
from invsets.invariance._exactness import NearRows
from invsets import (
    Polytope,
    SlidingDesign,
    max_positive_invariant,
)
from invsets.examples import mimo, siso


def _box(n, lo=-1.0, hi=1.0):
    return Polytope.box([lo] * n, [hi] * n)


def test_near_rows_hold_on_a_box_by_hand():
    G = np.vstack([np.eye(2), -np.eye(2)])
    g = np.ones(4)
    d = np.array([1.0, 1.0]) / np.sqrt(2.0)
    # a facet and the diagonal row through the corner (1, 1) hold; either one moved in by 1e-10 does not
    def hold(*rows):
        near = NearRows(1e-6)
        near.rows = list(rows)
        return near.hold(G, g)

    assert hold((np.array([1.0, 0.0]), 1.0, 1e-12))
    assert hold((d, np.sqrt(2.0), 1e-12))
    assert not hold((np.array([1.0, 0.0]), 1.0 - 1e-10, 1e-12))
    assert not hold((d, np.sqrt(2.0) - 1e-10, 1e-12))
    assert not hold((np.array([1.0, 0.0]), 1.0, 1e-12), (d, 1.0, 1e-12))
    # what the iterations record: near drops only, nothing once a nearly constant row appears
    near = NearRows(1e-6)
    near.dropped(np.array([1.0, 0.0]), 1.0, -1e-3, 1.0)  # a clear margin: not recorded
    near.dropped(d, np.sqrt(2.0), 0.0, 2.0)
    assert len(near.rows) == 1 and near.rows[0][2] == pytest.approx(0.5e-12) and near.hold(G, g)
    near.constant_rows(np.array([1e-12]))
    assert not near.usable and not near.hold(G, g)


def _unit_eigenvalue_system(rng, n):
    """``A = T diag(1, B) T^-1`` with ``B`` stable: the MPI set of a box is finitely determined or
    not depending on the box and ``T``."""
    B = rng.uniform(-0.6, 0.6, (n - 1, n - 1))
    B *= 0.8 / max(1e-9, np.abs(np.linalg.eigvals(B)).max())
    J = np.zeros((n, n))
    J[0, 0] = 1.0
    J[1:, 1:] = B
    if rng.random() < 0.5:
        return J  # the unit direction along a coordinate: the box is invariant along it
    T = np.eye(n) + 0.3 * rng.standard_normal((n, n))
    return T @ J @ np.linalg.inv(T)


def _cases():
    rng = np.random.default_rng(20261224)
    for i in range(24):
        n = 2 + i % 3
        yield f"random n={n} #{i}", _unit_eigenvalue_system(rng, n), _box(n)
    for ex in (siso(), mimo()):
        d = ex.design
        yield "thesis T", d.A_eq, ex.X.preimage(np.hstack([np.eye(d.n), np.zeros((d.n, d.m))])) & \
            ex.U.preimage(np.hstack([d.K, d.L]))
        yield "thesis S", d.Abar_eq, ex.X & ex.U.preimage(d.Kbar)
    # a two-input design of benchmarks/invsets.py's kind (4-D 𝒯, 2-D 𝒮̄), hand-built: x+ = A x + B u
    d = SlidingDesign([[0.5, 0.2], [0.0, 0.4]], [[1.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]],
                      [[1.0], [1.0]])
    X, U = _box(2), _box(2, -0.3, 0.3)
    yield "two-input T", d.A_eq, X.preimage(np.hstack([np.eye(2), np.zeros((2, 2))])) & \
        U.preimage(np.hstack([d.K, d.L]))
    yield "two-input S", d.Abar_eq, X & U.preimage(d.Kbar)


CASES = list(_cases())


@pytest.mark.parametrize("name,A,X", CASES, ids=[c[0] for c in CASES])
def test_lp_check_decides_as_the_vertices_do(monkeypatch, name, A, X):
    O, inf = max_positive_invariant(A, X, info=True, warn=False)
    with monkeypatch.context() as m:
        m.setattr(NearRows, "hold", lambda self, G, g: False)  # the vertex route alone
        O2, inf2 = max_positive_invariant(A, X, info=True, warn=False)
    assert inf.reason == inf2.reason, name
    assert O.equals(O2)
    if inf.reason == "finitely determined" and O.is_bounded and not O.is_empty:
        # the independent route: every successor row on every vertex of the result
        V = O.vertices
        assert np.max((V @ A.T) @ O.A.T - O.b) <= 1e-9 * (1.0 + np.abs(O.b).max())


def test_the_lp_check_is_the_one_that_decides_somewhere(monkeypatch):
    """The comparison above is not vacuous: on these cases the LP check proves exactness at least
    a few times (and then no vertex enumeration runs)."""
    calls = {"lp": 0, "proved": 0, "vertex": 0}
    real_near, real_vertex = NearRows.hold, mf._vertex_violation

    def near(self, G, g):
        calls["lp"] += 1
        ok = real_near(self, G, g)
        calls["proved"] += ok
        return ok

    def vertex(*a, **k):
        calls["vertex"] += 1
        return real_vertex(*a, **k)

    monkeypatch.setattr(NearRows, "hold", near)
    monkeypatch.setattr(mf, "_vertex_violation", vertex)
    for _, A, X in CASES:
        max_positive_invariant(A, X, info=True, warn=False)
    assert calls["proved"] >= 3, calls
    assert calls["vertex"] == calls["lp"] - calls["proved"], calls


def _support_highs(a, G, g):
    from scipy.optimize import linprog

    res = linprog(-a, A_ub=G, b_ub=g, bounds=(None, None), method="highs",
                  options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
    assert res.status == 0, res.message
    return -res.fun


@pytest.mark.parametrize("n", [5, 6, 7])
def test_exact_stops_beyond_four_states_hold_by_independent_lps(n):
    """Beyond four states there is no vertex check: an exact stop there rests on the LP check
    alone, so every such claim is checked row by row by scipy's HiGHS (a route outside the code
    under test): ``max (a_i A) x`` over the result is at most ``b_i`` to 1e-9."""
    rng = np.random.default_rng(7000 + n)
    exact = 0
    for _ in range(8):
        A = _unit_eigenvalue_system(rng, n)
        O, inf = max_positive_invariant(A, _box(n), info=True, warn=False)
        if inf.reason != "finitely determined":
            continue
        exact += 1
        G, g = O.A, O.b
        for i in range(G.shape[0]):
            assert _support_highs(G[i] @ A, G, g) <= g[i] + 1e-9 * (1.0 + abs(g[i]))
    assert exact >= 2, exact  # the check did claim exact stops here (not a vacuous test)
