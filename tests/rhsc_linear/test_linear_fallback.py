"""Fallback of a failed solve: shifted previous plan + terminal law (proofs of theorems 4.1, 4.2).

Failures are forced with ``SolverSettings(max_iter=1)`` (Clarabel stops
after one iteration), by monkeypatching the solvers, and by infeasible states.
"""

import cvxpy as cp
import numpy as np
import pytest

from rhsc_linear import FallbackPolicy, simulate
from rhsc_linear.qp import ClarabelQP


class FailAt:
    """Delegates to ``ok`` except at the steps in ``fail``, where it uses ``bad``."""

    def __init__(self, ok, bad, fail):
        self.ok, self.bad, self.fail, self.k = ok, bad, set(fail), 0
        self.n, self.m, self.p, self.C = ok.n, ok.m, ok.p, ok.C
        self.output = ok.output

    def step(self, x, r, *, u_prev=None, previous=None):
        ctrl = self.bad if self.k in self.fail else self.ok
        self.k += 1
        return ctrl.step(x, r, previous=previous)


@pytest.mark.parametrize("name", ["siso_reduced", "siso_augmented", "siso_mpc"])
def test_single_failure_uses_the_shifted_plan(name, request, siso):
    ctrl = request.getfixturevalue(name)
    res0 = ctrl.step([-0.5, -0.3], 0.5)
    assert res0.optimal
    x1 = res0.x_pred[1]
    res1 = ctrl.with_settings(max_iter=1).step(x1, 0.5, previous=res0)
    assert res1.solver_status == "MaxIterations" and res1.status == "iteration_limit"
    assert res1.fallback and not res1.optimal and res1.admissible
    np.testing.assert_allclose(res1.u, res0.u_pred[1])
    np.testing.assert_allclose(res1.u_pred[:-1], res0.u_pred[1:])
    np.testing.assert_allclose(res1.x_pred[:-1], res0.x_pred[1:], atol=1e-12)
    # the appended input is the terminal law at the old terminal state
    xN = res0.x_pred[-1]
    if name == "siso_reduced":
        u_term = np.asarray(ctrl.design.Kbar) @ xN  # (4.13)
    elif name == "siso_augmented":
        u_term = np.asarray(ctrl.design.K) @ xN + np.asarray(ctrl.design.L) @ res0.r_tilde  # (4.8)
    else:
        u_term = ctrl.K @ xN + ctrl.L @ res0.theta_tilde  # LQR in θ (2.22)
    np.testing.assert_allclose(res1.u_pred[-1], u_term, atol=1e-12)
    if res0.r_tilde is not None:
        np.testing.assert_allclose(res1.r_tilde, res0.r_tilde, atol=1e-12)  # r~° = r~*


def test_failures_in_a_closed_loop(siso, siso_reduced):
    r = np.concatenate([np.full(25, 0.5), np.full(25, -0.5)])
    # five in a row (N = 5: the whole shifted plan is used up) and two when the reference jumps at k
    # = 25
    fail = list(range(3, 8)) + [25, 26]
    # the plain fallback of the proofs at every failure (not a feasible iterate, see rhsc_core.fallback)
    plain = FallbackPolicy(iterate_after=None, warn_after=None)
    ctrl = FailAt(siso_reduced, siso_reduced.with_settings(max_iter=1, fallback_policy=plain), fail)
    cl = simulate(ctrl, (siso.A, siso.B), [0.0, 0.0], r)
    ref = simulate(siso_reduced, (siso.A, siso.B), [0.0, 0.0], r)
    flags = [res.fallback for res in cl.results]
    assert [k for k, f in enumerate(flags) if f] == fail
    assert all(res.admissible for res in cl.results)  # invariance of 𝒮̄ certifies every fallback
    assert cl.constraint_violation(siso.X, siso.U) <= 1e-6
    assert abs(cl.y[-1, 0] + 0.5) < 1e-4  # still converges
    # While tracking a constant reference the shifted optimal plan is optimal again (its cost is
    # V* - ||s_{k+1}||^2, (4.25)), so failures at k = 3..7 change nothing; at the jump the fallback
    # keeps following the plan made for the old reference, which delays the response.
    np.testing.assert_allclose(cl.y[:26], ref.y[:26], atol=1e-6)
    assert np.max(np.abs(cl.y[26:] - ref.y[26:])) > 0.1


def test_always_failing_is_the_sliding_controller(siso, siso_reduced):
    # No plan ever: every step applies the terminal law u = K̄ x (4.13), which keeps s = G x
    # constant,
    # and from a state of 𝒮̄ stays feasible for ever (invariance of 𝒮̄).
    plain = FallbackPolicy(iterate_after=None, warn_after=None)  # always the fallback plan
    always = siso_reduced.with_settings(max_iter=1, fallback_policy=plain)
    x0 = 0.95 * np.asarray(siso_reduced.terminal_set.vertices)[0]
    cl = simulate(always, (siso.A, siso.B), x0, np.full(30, 0.5))
    assert cl.n_fallbacks == 30 and all(res.admissible for res in cl.results)
    Gx = cl.x @ np.asarray(siso.design.G).T
    np.testing.assert_allclose(Gx[:, 0], Gx[0, 0], atol=1e-12)
    assert cl.constraint_violation(siso.X, siso.U) <= 1e-6
    # y converges to the reference of the surface through x0, H^-1 G x0, not to 0.5
    assert cl.y[-1, 0] == pytest.approx(Gx[0, 0] / 0.4, abs=1e-5)


def test_monkeypatched_clarabel_failure(monkeypatch, siso_reduced):
    res0 = siso_reduced.step([0.0, 0.0], 0.5)
    monkeypatch.setattr(
        ClarabelQP, "solve", lambda self, p: (None, "NumericalError", 3, 1e-4, 1e-4)
    )
    res1 = siso_reduced.step(res0.x_pred[1], 0.5, previous=res0)
    assert (res1.solver_status, res1.fallback, res1.iterations) == ("NumericalError", True, 3)
    assert res1.status == "solver_failure"
    np.testing.assert_allclose(res1.u, res0.u_pred[1])


def test_monkeypatched_cvxpy_solver_error(monkeypatch, siso_reduced):
    ctrl = siso_reduced.with_settings(backend="cvxpy")
    res0 = ctrl.step([0.0, 0.0], 0.5)

    def boom(self, *a, **k):
        raise cp.error.SolverError("Solver 'CLARABEL' failed.")

    monkeypatch.setattr(cp.Problem, "solve", boom)
    res1 = ctrl.step(res0.x_pred[1], 0.5, previous=res0)
    assert res1.solver_status.startswith("SolverError") and res1.fallback and res1.admissible
    assert res1.status == "solver_failure"
    assert res1.iterations == -1 and np.isnan(res1.solver_time)
    np.testing.assert_allclose(res1.u, res0.u_pred[1], atol=1e-7)


def test_cvxpy_max_iter_is_a_status(siso_reduced):
    res = siso_reduced.with_settings(backend="cvxpy", max_iter=1).step([0.0, 0.0], 0.5)
    assert res.solver_status == "user_limit" and res.status == "iteration_limit" and res.fallback
    np.testing.assert_allclose(res.u, [0.0])  # no plan: K̄ x at x = 0


def test_solution_violating_constraints_is_rejected(monkeypatch, siso_reduced):
    # a "Solved" answer is accepted only if the plan violates no constraint by more than check_tol
    res0 = siso_reduced.step([0.0, 0.0], 0.5)
    original = ClarabelQP.solve
    u_block = siso_reduced._qp.blocks["u"]

    def perturbed(self, p):
        z, *rest = original(self, p)
        z = z.copy()
        z[u_block] += 1e-3  # the inputs no longer produce the predicted states
        return (z, *rest)

    monkeypatch.setattr(ClarabelQP, "solve", perturbed)
    res1 = siso_reduced.step(res0.x_pred[1], 0.5, previous=res0)
    assert res1.solver_status == "Solved" and res1.status == "suboptimal"
    assert not res1.optimal and res1.fallback
    assert res1.max_violation == pytest.approx(0.7e-3, rel=1e-6)  # |B| * 1e-3 in the dynamics
    np.testing.assert_allclose(res1.u, res0.u_pred[1])
    lax = siso_reduced.with_settings(check_tol=1e-2)
    assert lax.step(res0.x_pred[1], 0.5, previous=res0).optimal


def test_infeasible_state_gives_a_status_and_an_input_in_U(siso, siso_reduced, mimo, mimo_reduced):
    res = siso_reduced.step([0.95, -0.95], 0.0)  # far outside the feasible set of (4.23)
    assert res.solver_status == "PrimalInfeasible" and res.status == "infeasible"
    assert res.fallback and not res.admissible
    assert np.isnan(res.max_violation)
    # K̄ x = 1.2286 * 0.95 + 0.95 = 2.117 would leave 𝒰: the applied input is its projection on 𝒰
    assert res.u[0] == pytest.approx(1.0, abs=1e-6)
    assert all(siso.U.contains(u, tol=1e-6) for u in res.u_pred)
    res = mimo_reduced.step([0.99, -0.99, 0.99], [0.0, 0.0])
    assert res.solver_status == "PrimalInfeasible" and res.status == "infeasible"
    assert not res.admissible
    assert all(mimo.U.contains(u, tol=1e-6) for u in res.u_pred)
