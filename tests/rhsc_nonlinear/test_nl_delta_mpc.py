"""The delta-input MPC baseline (2.33) on the oscillator."""

from __future__ import annotations

import numpy as np
import pytest
from nl_helpers import rollout_350

from rhsc_nonlinear import DeltaInputMPC, simulate
from rhsc_nonlinear.examples import oscillator_model

SEED = 7


@pytest.fixture(scope="module")
def mpc(osc):
    return DeltaInputMPC(
        oscillator_model(osc), osc.X, osc.U, osc.N, Q=[1.0], R=[0.1], reference=[osc.r]
    )


def test_cost_is_233(osc, mpc):
    """(2.33) by hand: sum_{i=0}^{N} (y_i - r)^2 + 0.1 sum_{i=0}^{N-1} (u_i - u_{i-1})^2."""
    print(f"numpy seed {SEED}")
    rng = np.random.default_rng(SEED)
    for _ in range(5):
        x0 = rng.uniform(-0.5, 0.5, 2)
        U = rng.uniform(0, 5, osc.N)
        up = rng.uniform(0, 5)
        Y = rollout_350(osc, x0, U[None, :])[0][:, 0]
        J = np.sum((Y - osc.r) ** 2) + 0.1 * np.sum(np.diff(np.append(up, U)) ** 2)
        assert mpc.cost_of(x0, U, u_prev=[up]) == pytest.approx(J, rel=1e-12)
        J0 = np.sum((Y - osc.r) ** 2) + 0.1 * np.sum(np.diff(U) ** 2)  # no u(k-1): term left out
        assert mpc.cost_of(x0, U) == pytest.approx(J0, rel=1e-12)


def test_delta_mpc_closed_loop(osc, mpc):
    sim = simulate(mpc, osc.f, [0.0, 0.0], steps=60, u_prev=[0.0])
    assert sim.all_admissible
    assert np.all((sim.u >= -1e-9) & (sim.u <= 5 + 1e-9)) and np.all(np.abs(sim.x) <= 1 + 1e-9)
    assert abs(sim.y_final[0] - osc.r) < 1e-3
    u_before = np.vstack([[0.0], sim.u[:-1]])  # u(k-1) seen by each step
    for res, up in zip(sim.results, u_before, strict=False):
        assert res.s_pred.shape == (0, 1)
        assert res.cost == pytest.approx(
            mpc.cost_of(res.x_pred[0], res.u_pred, u_prev=up), rel=1e-12, abs=1e-15
        )


def test_delta_mpc_optimality_against_perturbations(osc, mpc):
    """The returned plan is a local minimum: no feasible random perturbation is cheaper."""
    rng = np.random.default_rng(SEED + 1)
    x0, up = np.array([0.2, 0.1]), np.array([1.0])
    res = mpc.step(x0, u_prev=up)
    assert res.status == "optimal"
    assert res.cost == pytest.approx(mpc.cost_of(x0, res.u_pred, u_prev=up), rel=1e-12)
    for _ in range(200):
        Up = np.clip(res.u_pred[:, 0] + rng.normal(0, 1e-3, osc.N), 0, 5)
        X = rollout_350(osc, x0, Up[None, :])[0]
        if np.all(np.abs(X[1:]) <= 1):
            assert mpc.cost_of(x0, Up, u_prev=up) >= res.cost - 1e-10
