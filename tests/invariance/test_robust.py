"""Robust invariant sets (invsets.invariance.robust): the maximal robust positive invariant set,
the outer ε-approximation of the minimal one, and the robust pre-set.

Every expected value comes from outside the code under test: closed forms derived by hand for
scalar systems (the derivations are in the comments), the nominal MPI set for W = {0},
brute-force intersections of the tightened rows with support functions taken by LPs of the
geometry layer, robust invariance checked on the vertices of the set and of W, maximality by
searching disturbance sequences of W's vertices, and support-function series for the mRPI set.
"""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from invsets import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    FiniteDeterminationWarning,
    NonFiniteError,
    NotConvergedError,
    ParameterError,
    Polytope,
    UnboundedSetError,
    max_positive_invariant,
    pre_set,
)
from invsets.invariance.robust import (
    MinimalRPIInfo,
    RobustInvariantSetInfo,
    max_robust_positive_invariant,
    min_robust_invariant_outer,
    robust_pre_set,
)

I1 = Polytope.box([-1], [1])
BOX2 = Polytope.box([-1, -1], [1, 1])


def mrpi(*args, **kw):
    kw.setdefault("warn", False)
    return max_robust_positive_invariant(*args, **kw)


# -- independent routes -----------------------------------------------------------------------
def scalar_symmetric_radius(a, wbar):
    """x+ = a x + w, |w| <= wbar, X = [-1, 1]: the step-k condition is
    |a^k x + sum_{i<k} a^i w_i| <= 1 for all |w_i| <= wbar, i.e. (worst case w_i = ±wbar sign(a^i))
    |a|^k |x| <= 1 - wbar S_k with S_k = sum_{i<k} |a|^i = (1 - |a|^k) / (1 - |a|).  Hence
    O_inf = {|x| <= r}, r = min_k (1 - wbar (1 - |a|^k)/(1 - |a|)) / |a|^k, empty when r < 0.
    The minimum is taken over the k with |a|^k >= 1e-6 (later terms lose all digits to rounding;
    for the cases below the minimum is attained much earlier); a = 0 constrains x at k = 0 only."""
    b = abs(a)
    ks = [0] + [k for k in range(1, 200) if b**k >= 1e-6]
    return min((1 - wbar * (1 - b**k) / (1 - b)) / b**k for k in ks)


def scalar_interval(a, wlo, whi, xlo, xhi, K=200):
    """x+ = a x + w, w in [wlo, whi], X = [xlo, xhi]: the disturbance part d_k = sum_{i<k} a^i w_i
    ranges over [dmin_k, dmax_k] (each term independently at an end of a^i [wlo, whi]), and the
    step-k condition a^k x + d in X for all d is a^k x in [xlo - dmin_k, xhi - dmax_k].  Returns the
    interval intersected over k <= K, or None when it is empty."""
    lo, hi = xlo, xhi
    dmin = dmax = 0.0
    for k in range(1, K + 1):
        t = (a ** (k - 1) * wlo, a ** (k - 1) * whi)
        dmin, dmax = dmin + min(t), dmax + max(t)
        L, U = xlo - dmin, xhi - dmax
        if L > U:
            return None
        ak = a**k
        if ak > 0:
            lo, hi = max(lo, L / ak), min(hi, U / ak)
        elif ak < 0:
            lo, hi = max(lo, U / ak), min(hi, L / ak)
        if lo > hi:
            return None
    return lo, hi


def brute_force_mrpi(A, X, W, K, c=None):
    """The intersection of the tightened rows for k = 0..K, support functions by LP (W.support)."""
    n = A.shape[0]
    c = np.zeros(n) if c is None else np.asarray(c, float)
    F, f = np.asarray(X.A), np.asarray(X.b)
    rows, offs = [F], [f]
    M, ck, sig = np.eye(n), np.zeros(n), np.zeros(F.shape[0])
    for _ in range(K):
        sig = sig + np.array([W.support(r) for r in F @ M])
        ck = A @ ck + c
        M = A @ M
        rows.append(F @ M)
        offs.append(f - F @ ck - sig)
    return Polytope(np.vstack(rows), np.concatenate(offs))


def robust_vertex_defect(O, A, W, c=None):
    """Largest normalised violation of O's rows by A v + c + w over the vertices v of O, w of W
    (a polytope maps into a convex set iff its vertices do; the image of v is affine in w)."""
    c = np.zeros(A.shape[0]) if c is None else np.asarray(c, float)
    V, Wv = O.vertices, W.vertices
    img = ((V @ A.T + c)[:, None, :] + Wv[None, :, :]).reshape(-1, A.shape[0])
    G, g = np.asarray(O.A), np.asarray(O.b)
    nr = np.linalg.norm(G, axis=1)
    return float(np.max((img @ G.T - g) / nr))


def leaves_X(x0, A, c, Wv, X, N, margin=1e-9):
    """Does some sequence of vertices of W (length <= N) drive x0 out of X?  Exhaustive search."""
    G, g = np.asarray(X.A), np.asarray(X.b)
    nr = np.linalg.norm(G, axis=1)
    S = np.atleast_2d(x0)
    for _ in range(N + 1):
        if np.any((S @ G.T - g) / nr > margin):
            return True
        S = ((S @ A.T + c)[:, None, :] + Wv[None, :, :]).reshape(-1, A.shape[0])
    return False


# -- scalar systems: closed forms ---------------------------------------------------------------
@pytest.mark.parametrize("a, wbar", [(0.5, 0.3), (-0.5, 0.45), (0.8, 0.1), (0.5, 0.5), (0.0, 0.9)])
def test_scalar_symmetric_closed_form(a, wbar):
    # for wbar <= 1 - |a| the minimum is at k = 0 (the bound a^-k (1 - wbar/(1-|a|)) + wbar/(1-|a|)
    # increases with k), so O_inf = X; wbar = 1 - |a| is the limiting case (every bound equals 1)
    r = scalar_symmetric_radius(a, wbar)
    assert r == pytest.approx(1.0)
    O, inf = mrpi([[a]], I1, Polytope.box([-wbar], [wbar]), info=True)
    assert O.equals(Polytope.box([-r], [r]))
    assert inf.reason == "finitely determined" and inf.converged


@pytest.mark.parametrize("a, wbar, k_empty", [(0.5, 0.6, 3), (-0.8, 0.3, 5), (0.9, 0.5, 3)])
def test_scalar_symmetric_too_large_disturbance_is_empty(a, wbar, k_empty):
    # wbar > 1 - |a|: the bound (1 - wbar S_k)/|a|^k turns negative once S_k > 1/wbar.  For
    # a = 0.5, wbar = 0.6: S = 1, 1.5, 1.75 for k = 1, 2, 3 against 1/0.6 = 1.67: empty at k = 3;
    # a = -0.8, wbar = 0.3: S = 1, 1.8, 2.44, 2.95, 3.36 against 3.33: k = 5;
    # a = 0.9, wbar = 0.5: S = 1, 1.9, 2.71 against 2: k = 3
    S = [(1 - abs(a) ** k) / (1 - abs(a)) for k in range(10)]
    assert min(k for k in range(10) if S[k] > 1 / wbar) == k_empty
    assert scalar_symmetric_radius(a, wbar) < 0
    O, inf = mrpi([[a]], I1, Polytope.box([-wbar], [wbar]), info=True)
    assert inf.reason == "empty" and O.is_empty and O.n == 1
    assert inf.iterations >= k_empty


def test_scalar_asymmetric_hand_values():
    # x+ = -0.5 x + w, |w| <= 0.25, X = [-1, 2].  Step 1: -0.5 x + w in [-1, 2] for |w| <= 0.25
    # gives -0.5 x in [-0.75, 1.75], x in [-3.5, 1.5]; step 2 (d in [-0.375, 0.375]): x in
    # [-2.5, 6.5]; step 3: x in [-12.5, 4.5]; later steps are looser.  O_inf = [-1, 1.5].
    O = mrpi([[-0.5]], Polytope.box([-1], [2]), Polytope.box([-0.25], [0.25]))
    assert O.equals(Polytope.box([-1], [1.5]))
    assert scalar_interval(-0.5, -0.25, 0.25, -1, 2) == pytest.approx((-1, 1.5))
    # a biased disturbance, 0 on the boundary of W: x+ = -0.5 x + w, w in [0, 0.6], X = [-1, 1].
    # Step 1: -0.5 x in [-1, 0.4], x >= -0.8; step 2: d in [-0.3, 0.6], 0.25 x in [-0.7, 0.4],
    # x <= 1.6; step 3: d in [-0.3, 0.75], x in [-2, 5.6].  O_inf = [-0.8, 1].
    O = mrpi([[-0.5]], I1, Polytope.box([0.0], [0.6]))
    assert O.equals(Polytope.box([-0.8], [1.0]))
    assert scalar_interval(-0.5, 0.0, 0.6, -1, 1) == pytest.approx((-0.8, 1.0))


@pytest.mark.parametrize("a, wlo, whi, xlo, xhi, c", [
    (0.7, -0.1, 0.2, -1.0, 1.0, 0.0),
    (-0.9, -0.02, 0.05, -1.0, 3.0, 0.0),
    (0.6, 0.1, 0.3, -2.0, 1.0, -0.2),    # the affine term c shifts W: w + c in [-0.1, 0.1]
    (-0.3, -0.5, -0.2, -1.0, 1.0, 0.1),
])
def test_scalar_interval_formula(a, wlo, whi, xlo, xhi, c):
    ref = scalar_interval(a, wlo + c, whi + c, xlo, xhi)
    O, inf = mrpi([[a]], Polytope.box([xlo], [xhi]), Polytope.box([wlo], [whi]), [c], info=True)
    assert inf.converged
    if ref is None:
        assert O.is_empty
    else:
        assert O.equals(Polytope.box([ref[0]], [ref[1]]), tol=1e-8)


# -- W = {0}: the nominal MPI set ---------------------------------------------------------------
@pytest.mark.parametrize("A, X, c", [
    (np.array([[0.5, 1.0], [0.0, 0.5]]), BOX2, None),
    (np.array([[0.9, 0.3], [-0.3, 0.8]]), BOX2, np.array([0.02, -0.01])),
    (np.array([[0.6, 0.5, 0.0], [0.0, 0.7, 0.4], [-0.2, 0.0, 0.8]]),
     Polytope.box([-1, -2, -1], [1, 1, 2]), None),
])
@pytest.mark.parametrize("zero", ["point", "flat box"])
def test_zero_disturbance_is_the_nominal_mpi_set(A, X, c, zero):
    n = A.shape[0]
    W0 = Polytope.from_vertices(np.zeros((1, n))) if zero == "point" else Polytope.box(np.zeros(n), np.zeros(n))
    O, inf = mrpi(A, X, W0, c, info=True)
    N, ninf = max_positive_invariant(A, X, c, info=True, warn=False)
    assert O.equals(N, tol=1e-8)
    assert O.n_facets == N.n_facets
    assert inf.reason == ninf.reason == "finitely determined"


# -- a 2-D case by brute force ------------------------------------------------------------------
A2 = np.array([[0.8, 0.3], [-0.3, 0.7]])
C2 = np.array([0.05, 0.0])
# a triangle with the origin at a vertex (not in the interior)
W2 = Polytope.from_vertices([[0.0, 0.0], [0.1, 0.0], [0.0, 0.08]])


def test_two_dimensional_case_by_brute_force():
    O, inf = mrpi(A2, BOX2, W2, C2, info=True)
    assert inf.reason == "finitely determined"
    assert not O.is_empty and O.issubset(BOX2)
    assert O.equals(brute_force_mrpi(A2, BOX2, W2, inf.iterations + 10, C2), tol=1e-8)
    # robust invariance: every vertex v of O and every vertex w of W give A v + c + w in O
    img = ((O.vertices @ A2.T + C2)[:, None, :] + W2.vertices[None]).reshape(-1, 2)
    assert np.all(O.contains(img, tol=1e-9))
    assert robust_vertex_defect(O, A2, W2, C2) <= 1e-9
    # maximality: a point 1e-3 outside any facet leaves X for some disturbance sequence of W's
    # vertices within the horizon the iteration used (the facet is a row of step <= iterations)
    V = O.vertices
    G, g = np.asarray(O.A), np.asarray(O.b)
    for a, b in zip(G, g):
        on = V[np.abs(V @ a - b) <= 1e-9 * (1 + abs(b))]
        p = on.mean(axis=0) + 1e-3 * a / np.linalg.norm(a)
        assert not O.contains(p)
        assert leaves_X(p, A2, C2, W2.vertices, BOX2, inf.iterations)
    # and the points 1e-3 inside, at the facet centres, never do (horizon + 2 steps)
    for a, b in zip(G, g):
        on = V[np.abs(V @ a - b) <= 1e-9 * (1 + abs(b))]
        p = on.mean(axis=0) - 1e-3 * a / np.linalg.norm(a)
        assert not leaves_X(p, A2, C2, W2.vertices, BOX2, inf.iterations + 2)


def test_robust_set_shrinks_with_the_disturbance():
    A = np.array([[0.5, 1.0], [0.0, 0.5]])
    sets = [mrpi(A, BOX2, Polytope.box([-w, -w], [w, w])) for w in (0.0, 0.02, 0.05, 0.1)]
    for big, small in zip(sets, sets[1:]):
        assert small.issubset(big) and not big.issubset(small)


def test_empty_when_the_disturbance_is_too_large():
    # x2+ = 0.5 x2 + w2 needs |x2| <= 1 and 0.5 |x2| + 0.6 <= 1 ... and 0.6 S_k <= 1 with
    # S_k -> 2: impossible from k = 3 on (as in the scalar case); the result is a status
    A = np.array([[0.5, 1.0], [0.0, 0.5]])
    O, inf = mrpi(A, BOX2, Polytope.box([-0.6, -0.6], [0.6, 0.6]), info=True)
    assert inf.reason == "empty" and O.is_empty and O.n == 2 and inf.converged
    # an equality constraint the disturbance does not respect: empty at once
    Xeq = Polytope([[1, 0], [-1, 0]], [1, 1], [[0, 1]], [0])
    O, inf = mrpi(0.5 * np.eye(2), Xeq, Polytope.box([-0.1, -0.1], [0.1, 0.1]), info=True)
    assert inf.reason == "empty" and O.is_empty
    # an empty X
    O, inf = mrpi(0.5 * np.eye(2), Polytope.empty(2), Polytope.box([0, 0], [0.1, 0.1]), info=True)
    assert inf.reason == "empty" and inf.iterations == 0 and O.is_empty


def test_info_fields_and_tolerance_semantics():
    A = np.array([[0.5, 1.0], [0.0, 0.5]])
    W = Polytope.box([-0.05, -0.05], [0.05, 0.05])
    O, inf = mrpi(A, BOX2, W, info=True)
    assert inf.converged and inf.reason == "finitely determined" and inf.exactly_invariant
    assert inf.determinedness_index == inf.iterations - 1
    assert inf.max_violation <= 1e-10 and inf.n_lps > 0 and inf.tol == 1e-6
    assert isinstance(inf, RobustInvariantSetInfo) and inf.unit_eigenvalues == inf.unstable_eigenvalues == ()
    assert len(inf.facets_per_iteration) == inf.iterations
    assert max_robust_positive_invariant(A, BOX2, W).equals(O)  # default: a Polytope only


def test_max_iter_is_an_outer_approximation_with_a_warning():
    A = np.array([[0.9, 0.3], [-0.3, 0.8]])
    W = Polytope.box([-0.05, -0.05], [0.05, 0.05])
    full = mrpi(A, BOX2, W)
    with pytest.warns(FiniteDeterminationWarning, match="outer approximation"):
        O, inf = max_robust_positive_invariant(A, BOX2, W, max_iter=1, info=True)
    assert inf.reason == "max_iter" and not inf.converged and inf.max_violation > 1e-6
    assert full.issubset(O) and not O.issubset(full)


def test_eigenvalue_one_warns_and_is_handled():
    # x1+ = x1, x2+ = 0.5 x2 + w2 with |w2| <= 0.1: x1 is unaffected and for x2 the bound
    # 0.8 2^k + 0.2 is smallest at k = 0, so O_inf = X; the stop is exact (checked on vertices)
    A = np.diag([1.0, 0.5])
    W = Polytope.box([0.0, -0.1], [0.0, 0.1])
    with pytest.warns(FiniteDeterminationWarning, match="modulus >= 1"):
        O, inf = max_robust_positive_invariant(A, BOX2, W, info=True)
    assert O.equals(BOX2) and inf.reason == "finitely determined"
    assert inf.unit_eigenvalues == (1 + 0j,)
    # a disturbance along the conserved direction: the tightening 0.1 k grows without bound
    O, inf = mrpi(np.eye(2), BOX2, Polytope.box([-0.1, -0.1], [0.1, 0.1]), info=True)
    assert inf.reason == "empty" and O.is_empty
    # x2+ = 2 x2 with no disturbance on x2: O_inf = [-1, 1] x {0} (x1 as in the first case) is not
    # finitely determined; the rows |x2| <= 2^-k cut by 2^-k, so the last one added is k = 19
    # (2^-19 > 1e-6 = tol) and the row of k = 20 is dropped with the violation 2^-20
    with pytest.warns(FiniteDeterminationWarning, match="tolerance.*modulus >= 1"):
        O, inf = max_robust_positive_invariant(np.diag([0.5, 2.0]), BOX2, Polytope.box([-0.1, 0], [0.1, 0]),
                                               info=True)
    assert inf.reason == "tolerance" and inf.iterations == 20
    assert inf.max_violation == pytest.approx(2.0**-20)
    assert O.equals(Polytope.box([-1, -(2.0**-19)], [1, 2.0**-19]), tol=1e-12)
    assert inf.unstable_eigenvalues == (2 + 0j,)


def test_no_warning_for_a_stable_exact_stop():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        max_robust_positive_invariant(A2, BOX2, W2, C2)


def test_unbounded_constraints():
    # X = {|x1| <= 1} (a strip), A = 0.5 I, |w| <= 0.2 per coordinate: x1 row 0.5^k x1 <=
    # 1 - 0.2 S_k, smallest at k = 0 (0.2 < 1 - 0.5); x2 is unconstrained: O_inf = X
    X = Polytope([[1, 0], [-1, 0]], [1, 1])
    O = mrpi(0.5 * np.eye(2), X, Polytope.box([-0.2, -0.2], [0.2, 0.2]))
    assert not O.is_bounded and O.equals(X)


# -- bad input ----------------------------------------------------------------------------------
W_SMALL = Polytope.box([-0.1, -0.1], [0.1, 0.1])


@pytest.mark.parametrize("A, exc", [
    (np.ones((2, 3)), DimensionError),
    (np.ones((3, 3)), DimensionError),          # X, W live in R^2
    (np.array([[np.nan, 0], [0, 0.5]]), NonFiniteError),
    ([["a", "b"], ["c", "d"]], DimensionError),
])
def test_bad_matrix(A, exc):
    with pytest.raises(exc):
        max_robust_positive_invariant(A, BOX2, W_SMALL)


def test_bad_sets_and_offset():
    A = 0.5 * np.eye(2)
    with pytest.raises(TypeError, match="X must be a Polytope"):
        max_robust_positive_invariant(A, np.eye(2), W_SMALL)
    with pytest.raises(TypeError, match="W must be a Polytope"):
        max_robust_positive_invariant(A, BOX2, [0.1, 0.1])
    with pytest.raises(DimensionError, match="W lives in R\\^1"):
        max_robust_positive_invariant(A, BOX2, Polytope.box([-1], [1]))
    with pytest.raises(EmptySetError, match="W is empty"):
        max_robust_positive_invariant(A, BOX2, Polytope.empty(2))
    with pytest.raises(UnboundedSetError, match="W must be bounded"):
        max_robust_positive_invariant(A, BOX2, Polytope([[1, 0]], [0.1]))
    with pytest.raises(DimensionError, match="c must have length 2"):
        max_robust_positive_invariant(A, BOX2, W_SMALL, [1.0, 2.0, 3.0])
    with pytest.raises(NonFiniteError):
        max_robust_positive_invariant(A, BOX2, W_SMALL, [np.inf, 0.0])


@pytest.mark.parametrize("tol", [0, 0.0, -1e-6, float("nan"), float("inf"), "1e-6", True, None])
def test_bad_tol(tol):
    with pytest.raises(ParameterError, match="max_robust_positive_invariant: tol must be a finite number > 0"):
        max_robust_positive_invariant(0.5 * np.eye(2), BOX2, W_SMALL, tol=tol)


@pytest.mark.parametrize("max_iter", [0, -1, 2.5, 10.0, "5", True, None])
def test_bad_max_iter(max_iter):
    with pytest.raises(ParameterError, match="max_iter must be an integer >= 1"):
        max_robust_positive_invariant(0.5 * np.eye(2), BOX2, W_SMALL, max_iter=max_iter)


# -- property test: random stable systems -------------------------------------------------------
def _random_stable(rng, n, rho):
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    J = np.diag(rng.uniform(-rho, rho, n)) + np.diag(rng.uniform(-0.4, 0.4, n - 1), 1)
    return Q @ J @ Q.T


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 3), seed=st.integers(0, 100_000), rho=st.floats(0.2, 0.95),
       half=st.floats(0.0, 0.2), bias=st.floats(-0.5, 0.5))
def test_random_stable_systems(n, seed, rho, half, bias):
    rng = np.random.default_rng(seed)
    A = _random_stable(rng, n, rho)
    X = Polytope.box(-rng.uniform(0.5, 1.5, n), rng.uniform(0.5, 1.5, n))
    centre = bias * half * rng.uniform(-1, 1, n)   # W need not contain 0 in its interior
    W = Polytope.box(centre - half, centre + half)
    O, inf = mrpi(A, X, W, info=True)
    nominal = max_positive_invariant(A, X, warn=False)
    assert inf.converged
    assert O.issubset(nominal, tol=1e-7)
    if inf.reason == "empty":
        assert O.is_empty
        return
    assert inf.reason in ("finitely determined", "tolerance")
    # robustly invariant (up to the reported violation) by the vertex test
    assert robust_vertex_defect(O, A, W) <= max(inf.max_violation, 0.0) + 1e-7
    assert O.issubset(X, tol=1e-9)
    # maximal: the brute-force intersection of all tightened rows, a few steps beyond the stop
    assert O.equals(brute_force_mrpi(A, X, W, inf.iterations + 5), tol=1e-7)


# -- the minimal robust positive invariant set --------------------------------------------------
@pytest.mark.parametrize("a, wbar, eps", [(0.5, 1.0, 1e-3), (-0.8, 0.2, 1e-4), (0.95, 0.1, 1e-2)])
def test_mrpi_scalar(a, wbar, eps):
    # F_inf = sum_i a^i [-wbar, wbar] = [-wbar/(1-|a|), wbar/(1-|a|)]
    r = wbar / (1 - abs(a))
    F, inf = min_robust_invariant_outer([[a]], Polytope.box([-wbar], [wbar]), eps, info=True)
    assert isinstance(inf, MinimalRPIInfo) and inf.epsilon == eps
    assert Polytope.box([-r], [r]).issubset(F, tol=1e-12)
    assert F.issubset(Polytope.box([-r - eps], [r + eps]), tol=1e-12)
    # the scalar data by hand: A^s W = |a|^s W, alpha = |a|^s; M(s) = wbar S_s; the first s with
    # alpha/(1 - alpha) M(s) <= eps
    s = next(s for s in itertools.count(1)
             if abs(a) ** s / (1 - abs(a) ** s) * wbar * (1 - abs(a) ** s) / (1 - abs(a)) <= eps)
    assert inf.s == s and inf.alpha == pytest.approx(abs(a) ** s)
    assert inf.error_bound <= eps


def _support_series(A, Wv, d, N):
    """sum_{i<N} h_W(A^{iT} d) from W's vertices."""
    tot, M = 0.0, np.eye(A.shape[0])
    for _ in range(N):
        tot += float(np.max(Wv @ (M.T @ d)))
        M = A @ M
    return tot


def test_mrpi_two_dimensional_sandwich():
    A = np.array([[0.8, 0.4], [-0.4, 0.6]])   # |eig| = sqrt(0.64) = 0.8
    W = Polytope.from_vertices([[0.1, 0.0], [-0.05, 0.08], [-0.05, -0.08], [0.02, 0.1]])
    eps = 1e-3
    F, inf = min_robust_invariant_outer(A, W, eps, info=True)
    Wv = W.vertices
    # h_{F_inf}(d) = sum_{i>=0} h_W(A^{iT} d): 200 terms leave a tail below 1e-15 (0.8^200)
    for t in np.linspace(0, 2 * np.pi, 37)[:-1]:
        d = np.array([np.cos(t), np.sin(t)])
        h_inf = _support_series(A, Wv, d, 200)
        hF = F.support(d)
        assert hF >= h_inf - 1e-9                               # F_inf ⊆ F
        assert hF <= h_inf + eps * np.abs(d).sum() + 1e-9       # F ⊆ F_inf ⊕ B_inf(eps)
    # F(alpha, s) is itself robustly positively invariant (vertex test)
    assert robust_vertex_defect(F, A, W) <= 1e-9
    # A^s W ⊆ alpha W, with alpha the smallest such factor
    AsW = (np.linalg.matrix_power(A, inf.s) @ W)
    assert AsW.issubset(inf.alpha * W, tol=1e-9)
    assert not AsW.issubset(0.99 * inf.alpha * W)


def test_mrpi_inside_the_mrpi_set():
    # F(alpha, s) is RPI; when it lies in X it lies in the maximal RPI set (which holds every RPI
    # subset of X)
    A = np.array([[0.8, 0.4], [-0.4, 0.6]])
    W = Polytope.box([-0.05, -0.05], [0.05, 0.05])
    F = min_robust_invariant_outer(A, W, 1e-3)
    O = mrpi(A, BOX2, W)
    assert F.issubset(BOX2) and F.issubset(O)


def test_mrpi_nilpotent_is_exact():
    # A = 0: F_inf = W (s = 1, alpha = 0).  A = [[0, 1], [0, 0]]: A^2 = 0, F_inf = W ⊕ A W
    W = Polytope.box([-0.1, -0.2], [0.3, 0.2])
    F, inf = min_robust_invariant_outer(np.zeros((2, 2)), W, info=True)
    assert (inf.s, inf.alpha) == (1, 0.0) and F.equals(W)
    N = np.array([[0.0, 1.0], [0.0, 0.0]])
    F, inf = min_robust_invariant_outer(N, W, info=True)
    assert (inf.s, inf.alpha) == (2, 0.0) and F.equals(W + N @ W)


def test_mrpi_errors():
    W = Polytope.box([-0.1, -0.1], [0.1, 0.1])
    with pytest.raises(AssumptionError, match="spectral radius"):
        min_robust_invariant_outer(np.array([[1.0, 0.1], [0.0, 0.5]]), W)
    with pytest.raises(AssumptionError, match="spectral radius"):
        min_robust_invariant_outer(np.array([[0.0, -1.2], [1.2, 0.0]]), W)
    with pytest.raises(AssumptionError, match="interior of W"):
        min_robust_invariant_outer(0.5 * np.eye(2), Polytope.box([0, -0.1], [0.2, 0.1]))  # 0 on the boundary
    with pytest.raises(AssumptionError, match="interior of W"):
        min_robust_invariant_outer(0.5 * np.eye(2), Polytope.box([0.1, 0.1], [0.2, 0.2]))
    with pytest.raises(AssumptionError, match="interior of W"):
        min_robust_invariant_outer(0.5 * np.eye(2), Polytope.box([-0.1, 0.0], [0.1, 0.0]))  # flat
    with pytest.raises(NotConvergedError, match="max_terms=3"):
        min_robust_invariant_outer(0.9 * np.eye(2), W, 1e-6, max_terms=3)
    for eps in (0, -1e-3, float("nan"), "x"):
        with pytest.raises(ParameterError, match="epsilon must be a finite number > 0"):
            min_robust_invariant_outer(0.5 * np.eye(2), W, eps)
    with pytest.raises(ParameterError, match="max_terms must be an integer >= 1"):
        min_robust_invariant_outer(0.5 * np.eye(2), W, max_terms=0)
    with pytest.raises(EmptySetError):
        min_robust_invariant_outer(0.5 * np.eye(2), Polytope.empty(2))
    with pytest.raises(DimensionError):
        min_robust_invariant_outer(0.5 * np.eye(3), W)


# -- the robust pre-set -------------------------------------------------------------------------
DI_A = np.array([[1.0, 1.0], [0.0, 1.0]])
DI_B = np.array([[0.0], [1.0]])


def test_robust_pre_set_hand_derived():
    # T ⊖ W = [-0.9, 0.9]^2; A x + B u in it with |u| <= 0.5 eliminates u as |x2| <= 1.4 and
    # |x1 + x2| <= 0.9; intersected with X = {x1 >= -0.5}
    T, U = BOX2, Polytope.box([-0.5], [0.5])
    W = Polytope.box([-0.1, -0.1], [0.1, 0.1])
    X = Polytope([[-1, 0]], [0.5])
    P = robust_pre_set(DI_A, DI_B, T, X, U, W)
    ref = Polytope([[1, 1], [-1, -1], [0, 1], [0, -1], [-1, 0]], [0.9, 0.9, 1.4, 1.4, 0.5])
    assert P.equals(ref)
    assert P.equals(pre_set(DI_A, DI_B, T - W, X=X, U=U))
    # sampled check: for a point of P some input (searched on a grid) keeps every vertex
    # disturbance inside T; for a point outside P (but in X) none does
    us = np.linspace(-0.5, 0.5, 201)
    Wv = W.vertices

    def robustly_steerable(x):
        for u in us:
            y = DI_A @ x + DI_B[:, 0] * u + Wv
            if np.all(T.contains(y, tol=1e-9)):
                return True
        return False

    assert robustly_steerable(np.array([0.3, 0.5]))       # x1 + x2 = 0.8, u = -0.5
    assert not robustly_steerable(np.array([0.5, 0.5]))   # x1 + x2 = 1.0 > 0.9


def test_robust_pre_set_autonomous_and_biased():
    # B = None: {x : 0.5 x + w in T for all w in W} = 2 (T ⊖ W); W = [0, 0.2]^2 is biased
    W = Polytope.box([0, 0], [0.2, 0.2])
    P = robust_pre_set(0.5 * np.eye(2), None, BOX2, None, None, W)
    assert P.equals(Polytope.box([-2, -2], [1.6, 1.6]))


def test_robust_pre_set_empty_is_a_status():
    big = Polytope.box([-1.5, -1.5], [1.5, 1.5])
    P = robust_pre_set(DI_A, DI_B, BOX2, BOX2, Polytope.box([-1], [1]), big)
    assert P.is_empty and P.n == 2
    assert robust_pre_set(DI_A, DI_B, Polytope.empty(2), BOX2, Polytope.box([-1], [1]), W_SMALL).is_empty


def test_robust_pre_set_errors():
    U = Polytope.box([-1], [1])
    with pytest.raises(DimensionError):
        robust_pre_set(DI_A, DI_B, BOX2, None, U, Polytope.box([-1], [1]))
    with pytest.raises(UnboundedSetError):
        robust_pre_set(DI_A, DI_B, BOX2, None, U, Polytope([[1, 0]], [1]))
    with pytest.raises(EmptySetError):
        robust_pre_set(DI_A, DI_B, BOX2, None, U, Polytope.empty(2))
    with pytest.raises(TypeError):
        robust_pre_set(DI_A, DI_B, "box", None, U, W_SMALL)
    with pytest.raises(ParameterError):
        robust_pre_set(DI_A, DI_B, BOX2, None, U, W_SMALL, method="nope")


@pytest.mark.parametrize("n", [3, 5, 6])
def test_an_exact_robust_stop_with_a_conserved_coordinate_in_any_dimension(n):
    """x1 is conserved and undisturbed, the other coordinates decay under a disturbance: the rows
    of x1 map onto themselves (cut 0), which the LP duals prove to hold on the result in any
    dimension (the vertex check stops at 4); every row is checked robustly invariant by scipy's
    HiGHS, a route outside the code under test."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(40 + n)
    B = rng.uniform(-0.5, 0.5, (n - 1, n - 1))
    B *= 0.6 / np.abs(np.linalg.eigvals(B)).max()
    A = np.zeros((n, n))
    A[0, 0] = 1.0
    A[1:, 1:] = B
    half = np.r_[0.0, np.full(n - 1, 0.05)]
    W = Polytope.box(-half, half)
    X = Polytope.box([-1] * n, [1] * n)
    O, inf = max_robust_positive_invariant(A, X, W, info=True, warn=False)
    assert inf.reason == "finitely determined" and inf.max_violation <= 0 and not O.is_empty
    G, g = O.A, O.b
    for i in range(G.shape[0]):
        res = linprog(-(G[i] @ A), A_ub=G, b_ub=g, bounds=(None, None), method="highs",
                      options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
        assert res.status == 0
        assert -res.fun + np.abs(G[i]) @ half <= g[i] + 1e-9  # max over O and W of G_i (A x + w)
