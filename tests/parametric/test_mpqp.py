"""invsets.parametric: the mpQP partition against online QP solves (DAQP and Clarabel) and hand
solutions; degenerate problems; limits and bad input."""

import numpy as np
import pytest

from invsets import Polytope
from invsets.errors import DimensionError, ParameterError, UnboundedSetError
from invsets.parametric import MPQP, solve_mpqp


def double_integrator(N, xmax=10.0, B=(0.5, 1.0)):
    """The condensed double integrator of issue 15: x+ = [[1, 1], [0, 1]] x + B u, cost
    Σ_{i=1..N} |x_i|² + Σ_{i=0..N-1} u_i², |x_i| <= xmax (i = 1..N), |u_i| <= 1, θ = x_0."""
    A = np.array([[1.0, 1.0], [0.0, 1.0]])
    B = np.array(B, dtype=float).reshape(2, 1)
    Phi = np.vstack([np.linalg.matrix_power(A, i) for i in range(1, N + 1)])
    Gam = np.zeros((2 * N, N))
    for i in range(1, N + 1):
        for j in range(i):
            Gam[2 * (i - 1) : 2 * i, j : j + 1] = np.linalg.matrix_power(A, i - 1 - j) @ B
    H = 2 * (Gam.T @ Gam + np.eye(N))
    F = 2 * Gam.T @ Phi
    G = np.vstack([np.eye(N), -np.eye(N), Gam, -Gam])
    w = np.concatenate([np.ones(2 * N), np.full(4 * N, xmax)])
    E = np.vstack([np.zeros((2 * N, 2)), -Phi, Phi])
    return MPQP(H, F, np.zeros(N), G, w, E, Polytope.box([-xmax] * 2, [xmax] * 2))


def _clarabel(prob, theta):
    import clarabel
    import scipy.sparse as sp

    s = clarabel.DefaultSettings()
    s.verbose = False
    s.tol_gap_abs = s.tol_gap_rel = s.tol_feas = 1e-12
    solver = clarabel.DefaultSolver(
        sp.triu(sp.csc_matrix(prob.H)).tocsc(),
        prob.F @ theta + prob.f,
        sp.csc_matrix(prob.G),
        prob.w + prob.E @ theta,
        [clarabel.NonnegativeConeT(prob.nc)],
        s,
    )
    sol = solver.solve()
    return np.array(sol.x) if str(sol.status) == "Solved" else None


def _check_partition(prob, sol, k, rng):
    d = prob.d
    lo = np.array([-prob.theta_set.support(-e) for e in np.eye(d)])
    hi = np.array([prob.theta_set.support(e) for e in np.eye(d)])
    A = np.vstack([r.A for r in sol.regions])
    b = np.concatenate([r.b for r in sol.regions])
    owner = np.concatenate([np.full(len(r.b), i) for i, r in enumerate(sol.regions)])
    worst_law, uncovered, overlaps, feasible = 0.0, 0, 0, 0
    for theta in rng.uniform(lo, hi, size=(k, d)):
        z, _, flag = prob.solve_qp(theta)
        ze = sol.evaluate(theta)
        viol = A @ theta - b
        interior = [i for i in range(len(sol.regions)) if np.all(viol[owner == i] < -1e-9)]
        overlaps += len(interior) > 1
        if flag == 1:
            feasible += 1
            if ze is None:
                uncovered += 1
            else:
                worst_law = max(worst_law, float(np.abs(ze - z).max()))
        else:
            assert flag == -1
    return worst_law, uncovered, overlaps, feasible


@pytest.mark.parametrize(
    "args, n_regions",
    [((10,), 83), ((5,), None), ((10, 5.0, (1.0, 0.5)), None)],
    ids=["N10", "N5", "x5_B1_0.5"],
)
def test_double_integrator_partition(args, n_regions):
    """Done-when of issue 15: law = online QP to 1e-8 at 5000 random θ, no feasible θ uncovered,
    no overlap of interiors (83 regions for N = 10 as PPOPT reports in the issue)."""
    prob = double_integrator(*args)
    sol = solve_mpqp(prob)
    assert sol.status == "complete" and sol.unresolved == 0
    if n_regions is not None:
        assert len(sol) == n_regions
    law, uncovered, overlaps, feasible = _check_partition(prob, sol, 5000, np.random.default_rng(0))
    assert law < 1e-8 and uncovered == 0 and overlaps == 0
    assert feasible > 1000  # the samples do reach the feasible set
    # an independent solver on a subset, and the multipliers' signs
    rng = np.random.default_rng(1)
    xmax = args[1] if len(args) > 1 else 10.0
    for theta in rng.uniform(-xmax, xmax, size=(200, 2)):
        zc = _clarabel(prob, theta)
        ze = sol.evaluate(theta)
        assert (zc is None) == (ze is None)
        if zc is not None:
            assert np.abs(zc - ze).max() < 1e-7
            reg = sol.regions[sol.locate(theta)]
            assert np.all(reg.multipliers(theta) >= -1e-8)


def test_one_dimensional_hand_solution():
    # min ½ z² - θ z  s.t. -1 <= z <= 1:  z* = clip(θ, -1, 1), three regions split at ±1
    prob = MPQP([[1.0]], [[-1.0]], [0.0], [[1.0], [-1.0]], [1.0, 1.0], [[0.0], [0.0]],
                Polytope.box([-3], [3]))
    sol = solve_mpqp(prob)
    assert len(sol) == 3 and sol.status == "complete"
    cuts = sorted(float(b / a[0]) for r in sol.regions for a, b, k in zip(r.A, r.b, r.facet_kind)
                  if k != "theta" and a[0] > 0)
    np.testing.assert_allclose(cuts, [-1.0, 1.0], atol=1e-12)
    for th in np.linspace(-3, 3, 61):
        np.testing.assert_allclose(sol.evaluate([th]), [np.clip(th, -1, 1)], atol=1e-12)
    reg = sol.regions[sol.locate([2.0])]
    assert reg.active == (0,)
    np.testing.assert_allclose(reg.multipliers([2.0]), [1.0])  # λ = θ - 1 (hand)


def test_degenerate_licq_and_weakly_active():
    # z ∈ R², min ½|z|² - θ1 z1 - θ2 z2, with z1 <= 1 written three times (LICQ fails) and
    # z1 + z2 <= 2 (weakly active at θ = (1, 1)): the law is the projection on the set
    G = [[1.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]]
    prob = MPQP(np.eye(2), -np.eye(2), [0, 0], G, [1, 1, 2, 2], np.zeros((4, 2)),
                Polytope.box([-3, -3], [3, 3]))
    sol = solve_mpqp(prob)
    assert sol.status == "complete"

    def proj(t):  # projection on {z1 <= 1, z1 + z2 <= 2}, by hand (three cases + corner)
        z = np.array(t, dtype=float)
        if z[0] <= 1 and z.sum() <= 2:
            return z
        y = z - (z.sum() - 2) / 2
        if z.sum() > 2 and y[0] <= 1:
            return y
        y = np.array([1.0, z[1]])
        return y if y.sum() <= 2 else np.array([1.0, 1.0])

    rng = np.random.default_rng(5)
    for t in rng.uniform(-3, 3, size=(2000, 2)):
        np.testing.assert_allclose(sol.evaluate(t), proj(t), atol=1e-10)
    np.testing.assert_allclose(sol.evaluate([1.0, 1.0]), [1.0, 1.0], atol=1e-12)  # weakly active
    # 4 regions: interior, z1 = 1 face, z1 + z2 = 2 face, the corner
    assert len(sol) == 4


def test_semidefinite_hessian_with_unique_optimum():
    # min ½ z1² + 0·z2² - θ z1 + z2  s.t.  z2 >= 0, z2 >= θ + 1: z2 = max(0, θ + 1) (linear cost)
    prob = MPQP([[1.0, 0.0], [0.0, 0.0]], [[-1.0], [0.0]], [0.0, 1.0],
                [[0.0, -1.0], [0.0, -1.0]], [0.0, -1.0], [[0.0], [-1.0]], Polytope.box([-2], [3]))
    assert prob.singular
    sol = solve_mpqp(prob)
    assert sol.status == "complete"
    for th in np.linspace(-2, 3, 41):
        np.testing.assert_allclose(sol.evaluate([th]), [th, max(0.0, th + 1.0)], atol=1e-9)


def test_empty_feasible_set_and_limits():
    # z <= -1 and z >= θ with θ ∈ [0, 1]: never feasible
    prob = MPQP([[1.0]], [[0.0]], [0.0], [[1.0], [-1.0]], [-1.0, 0.0], [[0.0], [-1.0]],
                Polytope.box([0], [1]))
    sol = solve_mpqp(prob)
    assert len(sol) == 0 and sol.status == "complete" and sol.evaluate([0.5]) is None
    big = double_integrator(5)
    assert solve_mpqp(big, max_regions=3).status == "region_limit"
    assert len(solve_mpqp(big, max_regions=3)) == 3
    assert solve_mpqp(big, time_limit=1e-9).status == "time_limit"


def test_bad_input():
    box = Polytope.box([-1], [1])
    with pytest.raises(DimensionError):
        MPQP([[1.0]], [[1.0, 2.0]], [0.0], [[1.0]], [1.0], [[0.0]], box)
    with pytest.raises(ParameterError, match="semi-definite"):
        MPQP([[-1.0]], [[1.0]], [0.0], [[1.0]], [1.0], [[0.0]], box)
    with pytest.raises(ParameterError, match="finite"):
        MPQP([[1.0]], [[np.nan]], [0.0], [[1.0]], [1.0], [[0.0]], box)
    with pytest.raises(UnboundedSetError):
        MPQP([[1.0]], [[1.0]], [0.0], [[1.0]], [1.0], [[0.0]], Polytope([[1.0]], [1.0]))
    prob = MPQP([[1.0]], [[1.0]], [0.0], [[1.0]], [1.0], [[0.0]], box)
    with pytest.raises(ParameterError):
        solve_mpqp(prob, max_regions=0)
    with pytest.raises(DimensionError):
        solve_mpqp("not a problem")
