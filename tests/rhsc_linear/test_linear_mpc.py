"""Tracking MPC baseline (2.27) (rhsc_linear/mpc.py): LQR, θ-parametrisation, set for tracking.

References: the scalar Riccati equation solved by hand, (2.18) and (2.22)
as residuals, invsets' N, M of (4.18), theorem 2.3 with the argmin (2.28)
computed here by an LP, and the decrease of the cost for the candidate of the proof.
"""

import numpy as np
import pytest
from scipy.optimize import linprog

from invsets import Polytope, steady_state_sets
from invsets.errors import AssumptionError, DimensionError
from rhsc_linear import TrackingMPC, dlqr, simulate, steady_state_parametrisation


def test_dlqr_scalar_by_hand():
    # x+ = x + u, Q = R = 1: P = 1 + P - P^2/(1 + P)  =>  P^2 - P - 1 = 0,  P = (1 + √5)/2,  K =
    # -P/(1 + P)
    K, P = dlqr([[1.0]], [[1.0]], [[1.0]], [[1.0]])
    phi = (1 + 5**0.5) / 2
    assert P[0, 0] == pytest.approx(phi, abs=1e-12)
    assert K[0, 0] == pytest.approx(-phi / (1 + phi), abs=1e-12)  # thesis sign: u = K x, K < 0 here


def test_dlqr_satisfies_riccati_and_stabilises(mimo):
    A, B, Q, R = mimo.A, mimo.B, np.diag([1.0, 2.0, 3.0]), np.diag([0.5, 4.0])
    K, P = dlqr(A, B, Q, R)
    res = (
        A.T @ P @ A + Q - A.T @ P @ B @ np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A) - P
    )  # (2.22)
    assert np.max(np.abs(res)) < 1e-9
    assert np.max(np.abs(np.linalg.eigvals(A + B @ K))) < 1  # u = K x stabilises


def test_dlqr_errors():
    with pytest.raises(AssumptionError, match="positive definite"):
        dlqr([[1.0]], [[1.0]], [[0.0]], [[1.0]])
    with pytest.raises(AssumptionError, match="symmetric"):
        dlqr(np.eye(2), np.eye(2), [[1.0, 1.0], [0.0, 1.0]], np.eye(2))
    with pytest.raises(AssumptionError, match="stabilis"):
        dlqr(
            np.diag([2.0, 0.5]), [[0.0], [1.0]], np.eye(2), np.eye(1)
        )  # unstable mode 2 uncontrollable
    with pytest.raises(DimensionError):
        dlqr(np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1))


@pytest.mark.parametrize("name", ["siso", "mimo"])
def test_theta_parametrisation(name, request):
    ex = request.getfixturevalue(name)
    Nt, Mt, Gt = steady_state_parametrisation(ex.A, ex.B, ex.C)
    n = ex.A.shape[0]
    # (2.18): (A - I) x~ + B u~ = 0, C x~ = r, for x~ = N_θ θ, u~ = M_θ θ, r = G_θ θ
    np.testing.assert_allclose((ex.A - np.eye(n)) @ Nt + ex.B @ Mt, 0, atol=1e-12)
    np.testing.assert_allclose(ex.C @ Nt, Gt, atol=1e-12)
    # square invertible case: θ = r, and N_θ, M_θ are invsets' N, M of (4.18) (solved another way)
    np.testing.assert_allclose(Gt, np.eye(ex.C.shape[0]))
    np.testing.assert_allclose(Nt, ex.design.N, atol=1e-12)
    np.testing.assert_allclose(Mt, ex.design.M, atol=1e-12)


def test_theta_parametrisation_of_a_non_square_system():
    # two inputs, one output: the steady states form a 2-D subspace, θ in R^2 with an orthonormal
    # basis
    A, B, C = np.array([[0.5, 0.0], [0.0, 0.5]]), np.eye(2), np.array([[1.0, 1.0]])
    Nt, Mt, Gt = steady_state_parametrisation(A, B, C)
    assert Nt.shape == (2, 2) and Gt.shape == (1, 2)
    np.testing.assert_allclose((A - np.eye(2)) @ Nt + B @ Mt, 0, atol=1e-12)
    np.testing.assert_allclose(C @ Nt, Gt, atol=1e-12)


def test_invariant_set_for_tracking(siso_mpc, mimo_mpc):
    # checked by support functions (one LP per row, no vertex enumeration):
    #   invariance  max_{w in 𝒯} f_i A_aug w <= g_i   for every row f_i w <= g_i of 𝒯 (2.26), (2.23)
    #   𝒯 ⊆ 𝒲      max_{w in 𝒯} h_j W w <= e_j      for the rows h_j v <= e_j of X and U in (2.25)
    for mpc in (siso_mpc, mimo_mpc):
        T = mpc.terminal_set
        F, g = np.asarray(T.A), np.asarray(T.b)
        nrm = np.linalg.norm(F, axis=1)
        slack = [
            (T.support(mpc.A_aug.T @ f) - gi) / ni for f, gi, ni in zip(F, g, nrm, strict=True)
        ]
        assert max(slack) <= 1e-5  # invariant up to the tolerance stop of the MPI iteration (1e-6)
        n, nl = mpc.n, mpc.l
        Mx = np.hstack([np.eye(n), np.zeros((n, nl))])
        Mu = np.hstack([mpc.K, mpc.L])
        for P, M in ((mpc.X, Mx), (mpc.U, Mu)):
            for h, e in zip(np.asarray(P.A), np.asarray(P.b), strict=True):
                assert T.support(M.T @ h) <= e + 1e-9
    assert siso_mpc.terminal_set.n_facets == 28
    # the MIMO set's facet count (72-74 across LP back ends) is not a stable quantity: about 20 of
    # its facets are slivers 1e-8 deep, kept or merged by rounding.  The set itself is: it equals,
    # within the iteration's tolerance, the brute-force intersection of the k-step preimages of 𝒲
    T = mimo_mpc.terminal_set
    n, nl = mimo_mpc.n, mimo_mpc.l
    W = mimo_mpc.X.preimage(np.hstack([np.eye(n), np.zeros((n, nl))])) & mimo_mpc.U.preimage(
        np.hstack([mimo_mpc.K, mimo_mpc.L])
    )
    rows, offs, M = [W.A], [W.b], np.eye(n + nl)
    for _ in range(25):  # the iteration stops after 18 steps; later steps cut less than 1e-6
        M = mimo_mpc.A_aug @ M
        rows.append(W.A @ M)
        offs.append(W.b)
    brute = Polytope(np.vstack(rows), np.concatenate(offs))
    assert brute.issubset(T, tol=1e-7)  # T is an outer approximation (to the LPs' 1e-7 tolerance)
    assert T.issubset(brute, tol=2e-6)  # and no more than the tolerance larger


def test_qp_sizes_counted_by_hand(siso_mpc, mimo_mpc, siso_reduced, mimo_reduced):
    # variables x (nN) + u (mN) + θ~ (l) + t (1); inequalities U*N + X*(N-1) + |𝒯| + 2l
    s = siso_mpc.qp_size
    assert (s.variables, s.equalities, s.inequalities) == (10 + 5 + 1 + 1, 10, 10 + 16 + 28 + 2)
    s = mimo_mpc.qp_size
    nT = mimo_mpc.terminal_set.n_facets  # 72-74, see test_invariant_set_for_tracking
    assert (s.variables, s.equalities, s.inequalities) == (30 + 20 + 2 + 1, 30, 40 + 54 + nT + 4)
    # section 4.1: the sliding formulation (4.23) needs a smaller QP than (2.27)
    for red, mpc in ((siso_reduced, siso_mpc), (mimo_reduced, mimo_mpc)):
        assert red.qp_size.variables < mpc.qp_size.variables
        assert red.qp_size.constraints < mpc.qp_size.constraints


def test_cvxpy_problem_is_dpp(siso_mpc, mimo_mpc):
    assert siso_mpc.cvxpy_problem.problem.is_dpp() and mimo_mpc.cvxpy_problem.problem.is_dpp()


def test_backends_agree(mimo_mpc):
    dpp, rebuild = (
        mimo_mpc.with_settings(backend="cvxpy"),
        mimo_mpc.with_settings(backend="cvxpy-rebuild"),
    )
    for x, r in (([0.1, -0.2, 0.3], [0.4, -0.5]), ([0.0, 0.0, 0.0], [0.8, 0.3])):
        a, b, c = mimo_mpc.step(x, r), dpp.step(x, r), rebuild.step(x, r)
        assert a.optimal and b.optimal and c.optimal
        assert a.cost == pytest.approx(dpp.cvxpy_problem.problem.value, abs=1e-7)
        assert b.cost == pytest.approx(c.cost, abs=1e-9)
        np.testing.assert_allclose(a.u, b.u, atol=1e-5)
        np.testing.assert_allclose(a.theta_tilde, b.theta_tilde, atol=1e-5)


def test_first_step_value(siso_mpc):
    # from the target steady state the MPC stays: u = M r, cost 0
    res = siso_mpc.step([0.5, 0.3], 0.5)
    assert res.u[0] == pytest.approx(0.5 * 0.44 / 0.7, abs=1e-6)
    assert abs(res.cost) < 1e-8
    np.testing.assert_allclose(res.r_tilde, [0.5], atol=1e-7)


def test_cost_decrease_of_the_candidate(siso, siso_mpc):
    # V(candidate at k+1) = V*(k) - ||x_k - x~||_Q^2 - ||u_k - u~||_R^2 (LQR terminal cost, P from
    # (2.22))
    cl = simulate(siso_mpc, (siso.A, siso.B), [0.9, 0.54], np.full(10, -0.9))
    assert cl.all_optimal
    fail = siso_mpc.with_settings(max_iter=1)
    for k in range(9):
        res = cl.results[k]
        xt, ut = siso_mpc.N_theta @ res.theta_tilde, siso_mpc.M_theta @ res.theta_tilde
        dx, du = cl.x[k] - xt, res.u - ut
        cand = fail.step(cl.x[k + 1], -0.9, previous=res)
        assert cand.fallback and cand.admissible
        assert cand.cost == pytest.approx(res.cost - dx @ dx - du @ du, abs=1e-9)  # Q = I, R = I
        assert cl.cost[k + 1] <= cand.cost + 1e-7


def test_infeasible_reference_goes_to_the_argmin_of_theorem_2_3(mimo, mimo_mpc):
    r = np.vstack([np.tile([-0.3, 0.6], (10, 1)), np.tile([0.8, 0.3], (40, 1))])
    cl = simulate(mimo_mpc, (mimo.A, mimo.B), [0.0, 0.0, 0.0], r)
    assert cl.all_optimal and cl.constraint_violation(mimo.X, mimo.U) <= 1e-6
    # (2.28) with O ≈ 𝒴ˢˢ: min ||100 (θ - (0.8, 0.3))||_∞, by an LP in (θ, t) over invsets' 𝒴ˢˢ
    Y = steady_state_sets(mimo.design, mimo.X, mimo.U).Y.minimal()
    A_ub = np.block(
        [
            [np.eye(2), -np.ones((2, 1))],
            [-np.eye(2), -np.ones((2, 1))],
            [np.asarray(Y.A), np.zeros((len(Y.b), 1))],
        ]
    )
    b_ub = np.concatenate([[0.8, 0.3], [-0.8, -0.3], Y.b])
    lp = linprog([0, 0, 1], A_ub=A_ub, b_ub=b_ub, bounds=[(None, None)] * 3)
    # by hand: equal deviations δ in both components, 1.7 (0.8 - δ) - 0.3 (0.3 + δ) = 1  =>  δ =
    # 0.135
    np.testing.assert_allclose(lp.x[:2], [0.665, 0.435], atol=1e-9)
    np.testing.assert_allclose(cl.r_tilde[-1], lp.x[:2], atol=1e-6)
    assert np.max(np.abs(cl.y[-1] - lp.x[:2])) < 5e-5


def test_bad_arguments(siso):
    A, B, C, X, U = siso.A, siso.B, siso.C, siso.X, siso.U
    I2, I1 = np.eye(2), np.eye(1)
    with pytest.raises(AssumptionError, match="non-singular"):
        TrackingMPC(A, B, C, X, U, 5, I2, I1, 0.0)
    with pytest.raises(DimensionError):
        TrackingMPC(A, B, C, X, U, 5, I2, I1, np.eye(2))
    with pytest.raises(AssumptionError):
        TrackingMPC(A, B, C, X, U, 5, -I2, I1, 1.0)
    with pytest.raises(DimensionError):
        TrackingMPC(A, B, np.ones((1, 3)), X, U, 5, I2, I1, 1.0)
    with pytest.raises(DimensionError):
        TrackingMPC(A, np.ones((3, 1)), C, X, U, 5, I2, I1, 1.0)
    with pytest.raises(DimensionError):
        TrackingMPC(A, B, C, X, U, 5, I2, I1, 1.0, terminal_set=Polytope.box([-1, -1], [1, 1]))
    with pytest.raises(DimensionError):
        TrackingMPC(A, B, C, X, Polytope.box([-1, -1], [1, 1]), 5, I2, I1, 1.0)
