"""The sets of chapter 4 against the thesis' published counts, inclusions, certificates, and
property tests on random minimum-phase systems."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from invsets import (
    AssumptionError,
    Polytope,
    SlidingDesign,
    certify_invariance,
    equivalent_constraint_set,
    inclusion_margin,
    invariant_sliding_domain,
    reduced_invariant_sliding_domain,
    sliding_domain_projection,
    steady_state_sets,
)
from invsets.examples import mimo, siso

TOLS = [1e-4, 1e-5, 1e-6, 1e-7]


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


@pytest.mark.parametrize("tol", TOLS)
def test_siso_counts_from_the_thesis(tol):
    # section 4.4.1: "T ... described by 12 inequalities or 20 vertices whereas S̄ ... by 6 inequalities or 6 vertices"
    ex = siso()
    T = invariant_sliding_domain(ex.design, ex.X, ex.U, tol=tol)
    Sb = reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, tol=tol)
    assert (T.n, T.n_facets, T.n_vertices) == (3, 12, 20)
    assert (Sb.n, Sb.n_facets, Sb.n_vertices) == (2, 6, 6)


@pytest.mark.parametrize("tol", TOLS)
def test_mimo_counts_from_the_thesis(tol):
    # section 4.4.2: "S̄ is determined by 8 constraints, ... T requires a larger number of 16 constraints"
    ex = mimo()
    assert invariant_sliding_domain(ex.design, ex.X, ex.U, tol=tol).n_facets == 16
    assert reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, tol=tol).n_facets == 8


def _strict_chain(sets, tol=1e-5):
    for outer, inner in zip(sets, sets[1:]):
        assert inclusion_margin(inner, outer) >= -tol
        assert inclusion_margin(outer, inner) < -tol  # strict


def test_siso_inclusions_fig_4_2():
    ex = siso()
    T = invariant_sliding_domain(ex.design, ex.X, ex.U)
    S = sliding_domain_projection(T, ex.design)
    _strict_chain([ex.X, S, reduced_invariant_sliding_domain(ex.design, ex.X, ex.U)])
    # projection by an independent route: vertices of T projected and hulled
    assert S.equals(Polytope.from_vertices(T.vertices[:, :2]), tol=1e-9)


def test_mimo_inclusions_fig_4_5():
    ex = mimo()
    d = ex.design
    T = invariant_sliding_domain(d, ex.X, ex.U)
    S = sliding_domain_projection(T, d)
    ss = steady_state_sets(d, ex.X, ex.U)
    _strict_chain([ex.X, S, reduced_invariant_sliding_domain(d, ex.X, ex.U), ss.X])
    assert S.equals(sliding_domain_projection(T, d, method="vertex"), tol=1e-9)
    # 𝒬ˢˢ is the segment-product [N; M; I] r: its dimension is m and it satisfies (4.17)
    assert ss.Q.dim == d.m and ss.X.dim == d.m
    for q in ss.Q.vertices:
        x, u, y = q[:3], q[3:5], q[5:]
        np.testing.assert_allclose(d.A @ x + d.B @ u, x, atol=1e-9)
        np.testing.assert_allclose(d.C @ x, y, atol=1e-9)


def test_siso_sbar_is_the_slice_of_T_on_its_surface():
    # last paragraph of section 4.3.2: {x : [x; H^-1 G x] in T} = S̄ (up to the tolerance of both sets)
    ex = siso()
    d = ex.design
    T = invariant_sliding_domain(d, ex.X, ex.U)
    M = np.vstack([np.eye(2), np.linalg.solve(d.H, d.G)])
    lifted = T.preimage(M)
    Sb = reduced_invariant_sliding_domain(d, ex.X, ex.U)
    assert lifted.n_facets == Sb.n_facets
    assert lifted.equals(Sb, tol=1e-5)


def test_exact_contractive_sets_are_certified_and_inside():
    ex = siso()
    d = ex.design
    exd = d.exact()
    T = invariant_sliding_domain(d, ex.X, ex.U)
    for lam in (0.9, 0.99):
        Tl, info = invariant_sliding_domain(d, ex.X, ex.U, contraction=lam, exact=True, info=True)
        assert info.reason == "finitely determined"
        assert certify_invariance(Tl, np.array(exd.A_eq, dtype=object)).invariant
        assert Tl.issubset(T, tol=1e-9)
        Sl = reduced_invariant_sliding_domain(d, ex.X, ex.U, contraction=lam, exact=True)
        assert certify_invariance(Sl, np.array(exd.Abar_eq, dtype=object)).invariant
    # the float tolerance set is invariant only up to about its tolerance
    c = certify_invariance(T, d.A_eq)
    assert not c.invariant and 0 < c.max_violation < 1e-5


def test_origin_must_be_interior():
    ex = siso()
    with pytest.raises(AssumptionError, match="origin"):
        invariant_sliding_domain(ex.design, Polytope.box([0.1, -1], [1, 1]), ex.U)


# ---- property tests on random minimum-phase systems -------------------------------------------

def _random_system(seed: int, n: int, rel_deg: int, unstable: bool):
    """Controllable canonical form of (z - z1)...(z - z_{n-d}) / den(z): minimum phase by construction."""
    rng = np.random.default_rng(seed)
    radius = 1.4 if unstable else 0.9
    poles = rng.uniform(-radius, radius, n)
    zeros = rng.uniform(-0.8, 0.8, n - rel_deg)
    den = np.poly(poles)  # monic, descending
    num = np.poly(zeros) if zeros.size else np.array([1.0])
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1] = -den[1:][::-1]
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = np.zeros((1, n))
    C[0, : num.size] = num[::-1]
    alphas = np.poly(rng.uniform(-0.7, 0.7, rel_deg - 1))[::-1] if rel_deg > 1 else np.array([1.0])
    return A, B, C, [list(alphas)]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # each example costs ~1 s: no shrinking
@given(seed=st.integers(0, 10_000), n=st.integers(2, 4), unstable=st.booleans(), data=st.data())
def test_random_systems_sets_are_admissible_invariant_and_maximal(seed, n, unstable, data):
    rel_deg = data.draw(st.integers(1, n))
    print(f"seed={seed} n={n} d={rel_deg} unstable={unstable}")
    A, B, C, alphas = _random_system(seed, n, rel_deg, unstable)
    d = SlidingDesign(A, B, C, alphas)
    X = Polytope.box(-np.ones(n), np.ones(n))
    U = Polytope.box([-1.0], [1.0])
    Sb, info = reduced_invariant_sliding_domain(d, X, U, info=True, max_iter=300)
    assert info.converged
    Xeq = X & U.preimage(d.Kbar)
    # admissible: inside the constraints
    assert Sb.issubset(Xeq, tol=1e-9)
    # invariant up to the stopping tolerance (exactly when finitely determined)
    cert = certify_invariance(Sb, d.Abar_eq)
    assert cert.max_violation <= 1e-5
    # maximal: points just outside leave X̄ᵉᵠ within the horizon the iteration used
    c, _ = Sb.chebyshev_center()
    for v in Sb.vertices[:12]:
        x = c + (1 + 1e-3) * (v - c)
        if Sb.contains(x):
            continue
        traj = [x]
        for _ in range(info.iterations):
            traj.append(d.Abar_eq @ traj[-1])
        assert not np.all(Xeq.contains(np.array(traj), tol=1e-9))
    # exactly invariant λ-contractive version, certified in rational arithmetic
    exd = d.exact()
    Sl = reduced_invariant_sliding_domain(d, X, U, contraction=0.95, exact=True, max_iter=300)
    assert certify_invariance(Sl, np.array(exd.Abar_eq, dtype=object)).invariant
    assert Sl.issubset(Sb, tol=1e-6)


def test_equivalent_constraint_set_definition():
    ex = siso()
    d = ex.design
    W = equivalent_constraint_set(d, ex.X, ex.U)
    rng = np.random.default_rng(5)
    w = rng.uniform(-1.5, 1.5, size=(500, 3))
    expect = np.all(np.abs(w[:, :2]) <= 1, axis=1) & (np.abs(w[:, :2] @ d.K.T + w[:, 2:] @ d.L.T) <= 1).ravel()
    assert np.array_equal(W.contains(w), expect)


def test_a_flat_or_empty_constraint_set_is_named_as_such():
    """A box of half-width 1e-8 is flat under the tolerance policy: the message says so instead of
    claiming that the origin is not inside (audit)."""
    from invsets import AssumptionError, Polytope, examples, reduced_invariant_sliding_domain

    ex = examples.siso()
    with pytest.raises(AssumptionError, match="X is flat"):
        reduced_invariant_sliding_domain(ex.design, Polytope.box([-1e-8] * 2, [1e-8] * 2), ex.U)
    with pytest.raises(AssumptionError, match="U is empty"):
        reduced_invariant_sliding_domain(ex.design, ex.X, Polytope.empty(1))


def test_the_tolerance_warning_gives_a_relative_figure_for_small_sets():
    """tol is a distance: for constraints of half-width 1e-5 the default 1e-6 leaves a defect of
    about 15 % of the set's size, and the warning says so (audit); for the thesis' sets it does not."""
    from invsets import FiniteDeterminationWarning, Polytope, examples, reduced_invariant_sliding_domain

    ex = examples.siso()
    with pytest.warns(FiniteDeterminationWarning, match=r"of the set's inradius"):
        reduced_invariant_sliding_domain(ex.design, Polytope.box([-1e-5] * 2, [1e-5] * 2),
                                         Polytope.box([-1e-5], [1e-5]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reduced_invariant_sliding_domain(ex.design, ex.X, ex.U)
    assert caught and all("inradius" not in str(w.message) for w in caught)
