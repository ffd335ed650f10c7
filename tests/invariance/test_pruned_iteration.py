"""The LP-saving refinements of the MPI iteration (row dropping, witnesses, warm-started HiGHS),
checked against independent routes: a brute-force intersection of preimages, scipy's HiGHS called
directly, and the invariance defect measured by LPs outside the code under test."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import invsets.geometry.lp as lp
from invsets import Polytope, max_positive_invariant
from invsets.geometry.lp import count_lps, max_linear, solve_lp
from invsets.geometry.support_oracle import SupportOracle


def _support(a, G, g):
    res = linprog(-a, A_ub=G, b_ub=g, bounds=(None, None), method="highs")
    assert res.status in (0, 3), res.message
    return np.inf if res.status == 3 else -res.fun


def _brute_force(A, X, K):
    """``{x : A^k x in X, k = 0..K}`` with no redundancy logic at all."""
    rows, offs, M = [X.A], [X.b], np.eye(A.shape[0])
    for _ in range(K):
        M = A @ M
        rows.append(X.A @ M)
        offs.append(X.b)
    return Polytope(np.vstack(rows), np.concatenate(offs))


def _random_stable(rng, n, rho):
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    J = np.diag(rng.uniform(-rho, rho, n)) + np.diag(rng.uniform(-0.5, 0.5, n - 1), 1)
    return Q @ J @ Q.T


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 7), seed=st.integers(0, 10_000))
def test_stable_systems_match_brute_force(n, seed):
    rng = np.random.default_rng(seed)
    A = _random_stable(rng, n, 0.9)
    X = Polytope.box(-rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n))
    O, inf = max_positive_invariant(A, X, info=True, warn=False)
    assert inf.converged and inf.reason in ("finitely determined", "tolerance")
    # the brute-force intersection with a few more steps than the iteration needed
    B = _brute_force(A, X, inf.iterations + 5)
    assert O.equals(B, tol=1e-6)
    # invariance defect, measured by scipy LPs, is within the reported bound
    G, g = np.asarray(O.A), np.asarray(O.b)
    defect = max(_support(a @ A, G, g) - b for a, b in zip(G, g))
    assert defect <= max(inf.max_violation, 0.0) + 1e-7


def test_unit_eigenvalue_defect_is_bounded_by_max_violation():
    # the thesis' SISO 𝒮̄ (4.16): the sliding variable is conserved, so the stop uses the tolerance
    from invsets import reduced_invariant_sliding_domain
    from invsets.examples import siso

    ex = siso()
    O, inf = reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, info=True, warn=False, tol=1e-6)
    assert inf.reason == "tolerance" and 0 < inf.max_violation <= 1e-6
    A = ex.design.Abar_eq
    G, g = np.asarray(O.A), np.asarray(O.b)
    defect = max(_support(a @ A, G, g) - b for a, b in zip(G, g))
    assert 0 < defect <= inf.max_violation + 1e-8
    # and it contains the exact iterates (brute force, many more steps than the iteration took)
    Xeq = ex.X & ex.U.preimage(ex.design.Kbar)
    assert _brute_force(A, Xeq, 3 * inf.iterations).issubset(O, tol=1e-9)


def test_row_dropping_solves_fewer_lps_than_rows_tested():
    # an 8-state chain: the plain method tests all 16 rows per step; the toolkit solves fewer LPs
    rng = np.random.default_rng(3)
    A = _random_stable(rng, 8, 0.8)
    X = Polytope.box(-np.ones(8), np.ones(8))
    O, inf = max_positive_invariant(A, X, info=True, warn=False)
    assert inf.n_lps < 16 * inf.iterations


@pytest.mark.parametrize("seed", range(5))
def test_support_oracle_matches_scipy_as_rows_arrive(seed):
    rng = np.random.default_rng(seed)
    d = 8
    G = np.vstack([np.eye(d), -np.eye(d)])
    g = np.ones(2 * d)
    P = SupportOracle(G, g)
    for step in range(6):
        for key in range(4):
            a = rng.standard_normal(d)
            val, x = P.max(a, key)
            assert val == pytest.approx(_support(a, P.G, P.g), rel=1e-7, abs=1e-7)
            assert np.max(P.G @ x - P.g) <= 1e-7
        Gn = rng.standard_normal((10, d))
        Gn /= np.linalg.norm(Gn, axis=1)[:, None]
        P.add_rows(Gn, rng.uniform(0.3, 1.0, 10))
    assert P.G.shape[0] == 2 * d + 60


def test_support_oracle_falls_back_when_highs_fails(monkeypatch):
    import invsets.geometry.support_oracle as support

    monkeypatch.setattr(support, "_highspy_solve", lambda *a: None)
    P = SupportOracle(np.vstack([np.eye(2), -np.eye(2)]), np.ones(4))
    val, x = P.max(np.array([1.0, 2.0]), key=0)
    assert val == pytest.approx(3.0) and P.n_fallbacks == 1
    # unbounded: a halfplane only
    Q = SupportOracle(np.array([[1.0, 0.0]]), np.array([1.0]))
    assert Q.max(np.array([0.0, 1.0]))[0] == np.inf


def test_large_lps_go_to_highspy_and_agree_with_scipy(monkeypatch):
    monkeypatch.setattr(lp._daqp_backend, "_daqp", None)  # the chain behind DAQP (DAQP itself: test_lp_daqp.py)
    rng = np.random.default_rng(7)
    d, m = 8, 80
    G = rng.standard_normal((m, d))
    G /= np.linalg.norm(G, axis=1)[:, None]
    g = rng.uniform(0.5, 1.5, m)
    with count_lps() as c:
        for _ in range(5):
            a = rng.standard_normal(d)
            val, x = max_linear(a, G, g)
            assert val == pytest.approx(_support(a, G, g), rel=1e-7, abs=1e-7)
            assert np.max(G @ x - g) <= 1e-7
        r = solve_lp(-a, G, g)
        assert r.backend == "highspy" and -r.fun == pytest.approx(_support(a, G, g), rel=1e-7)
    assert c.by_backend["highspy"] == 6 and c.by_backend["cdd"] == 0
    # verdicts other than "optimal" are never taken from the highspy path
    r = solve_lp(np.zeros(d), np.vstack([G, -G]), np.concatenate([g, -g - 1.0]))
    assert r.status == "infeasible" and r.backend == "highs"
    assert lp._use_highspy(8, 40) and not lp._use_highspy(8, 39) and not lp._use_highspy(4, 150)


def _brute_force_affine(A, c, X, K):
    """``{x : A^k x + c_k in X, k = 0..K}``, ``c_k = sum_{j<k} A^j c``."""
    rows, offs, M, ck = [X.A], [X.b], np.eye(A.shape[0]), np.zeros(A.shape[0])
    for _ in range(K):
        M, ck = A @ M, A @ ck + c
        rows.append(X.A @ M)
        offs.append(X.b - X.A @ ck)
    return Polytope(np.vstack(rows), np.concatenate(offs))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 6), seed=st.integers(0, 10_000))
def test_symmetric_iterations_match_brute_force_and_the_unsymmetric_route(n, seed):
    # X symmetric about the fixed point s of x+ = A x + c: every iterate is symmetric about s, and
    # the iteration decides one row of each mirror pair.  References: the brute-force intersection
    # and the same iteration with the symmetry switched off.
    import invsets.invariance._mpi_float as engine
    import invsets.invariance.mpi as mpi

    rng = np.random.default_rng(seed)
    A = _random_stable(rng, n, 0.9)
    c = rng.uniform(-0.3, 0.3, n)
    s = np.linalg.solve(np.eye(n) - A, c)
    h = rng.uniform(0.5, 2, n)
    X = Polytope.box(s - h, s + h)
    F, f = np.asarray(X.A), np.asarray(X.b)
    mirror, centre = mpi._symmetry(A, c, F, F, f)
    assert mirror is not None and np.allclose(centre, s, atol=1e-9)
    with count_lps() as sym:
        O, inf = max_positive_invariant(A, X, c, info=True, warn=False)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(engine, "_symmetry", lambda *a: (None, None))  # the float engine's own name
        with count_lps() as plain:
            O2, inf2 = max_positive_invariant(A, X, c, info=True, warn=False)
    assert inf.converged and inf2.converged
    assert O.equals(O2, tol=1e-7)
    assert O.equals(_brute_force_affine(A, c, X, inf.iterations + 5), tol=1e-6)
    assert sym.total <= plain.total


def test_no_symmetry_is_claimed_about_a_point_that_is_not_a_fixed_point():
    import invsets.invariance.mpi as mpi

    A = np.array([[0.5, 0.2], [0.0, 0.6]])
    X = Polytope.box([-1, -1], [1, 1])  # symmetric about 0 ...
    c = np.array([0.1, 0.0])  # ... but the fixed point is not 0
    F, f = np.asarray(X.A), np.asarray(X.b)
    assert mpi._symmetry(A, c, F, F, f) == (None, None)
    assert mpi._symmetry(A, np.zeros(2), F, F, f)[0] is not None
    O = max_positive_invariant(A, X, c, warn=False)
    assert O.equals(_brute_force_affine(A, c, X, 30), tol=1e-6)


@pytest.mark.parametrize("reduce_rows", [0, 10**9])
def test_redundancy_removal_inside_the_iteration_does_not_change_the_set(monkeypatch, reduce_rows):
    """The iteration drops redundant rows once the iterate holds more than ``_REDUCE_ROWS`` rows
    (and 4x the rows after the last removal).  Forced at every chance (0) or never (10**9), the
    set equals the brute-force intersection of preimages and the rows kept grow as expected."""
    import invsets.invariance._mpi_float as engine

    monkeypatch.setattr(engine, "_REDUCE_ROWS", reduce_rows)
    n = 5
    Q, _ = np.linalg.qr(np.random.default_rng(7).standard_normal((n, n)))
    A = Q @ (0.9 * np.eye(n) + 0.3 * np.eye(n, k=1)) @ Q.T  # slow, non-normal: ~50 steps, ~200 facets
    X = Polytope.box(-np.ones(n), np.ones(n))
    O, inf = max_positive_invariant(A, X, info=True, warn=False)
    assert inf.converged
    hist = np.array(inf.facets_per_iteration)
    if reduce_rows == 0:
        assert np.any(np.diff(hist) < 0)  # rows were removed along the way
    else:
        assert np.all(np.diff(hist) >= 0)
    assert O.equals(_brute_force(A, X, inf.iterations + 5), tol=1e-6)
