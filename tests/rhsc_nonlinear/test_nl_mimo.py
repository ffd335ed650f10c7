"""MIMO RHSC (3.42)/(3.45) with the weight of (6.23), rate bounds (6.16) and root-found u_eq (3.34).

Test system (``nl_helpers.mimo_model``): relative degrees (2, 1), outputs (x1, x3), no zero
dynamics.  References: its equilibrium by hand, x* = (r1, 0, r2), u1* = sin r1 - 0.2 r2,
u2* = r2 - 0.1 u1*; and (3.34) solved as the linear system it is (the model is affine in u).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from nl_helpers import mimo_model

from invsets import Polytope
from rhsc_nonlinear import RHSC, DifferenceOperator, EquivalentControlError, simulate

X = Polytope.box([-2, -2, -2], [2, 2, 2])
U = Polytope.box([-5, -5], [5, 5])
OPS = (
    DifferenceOperator.first_order(0.6),
    DifferenceOperator((1.0,)),
)  # s = (0.6 e1_k - e1_{k+1}, e2_k), as (6.19)
R = np.array([0.5, 0.2])
print("MIMO tests: deterministic (no random draws)")


def _equilibrium(r):
    u1 = math.sin(r[0]) - 0.2 * r[1]
    return np.array([r[0], 0.0, r[1]]), np.array([u1, r[1] - 0.1 * u1])


@pytest.fixture(scope="module")
def mdl():
    return mimo_model(analytic=True)


@pytest.mark.parametrize("formulation", ["psi", "difference"])
def test_mimo_closed_loop_converges(mdl, formulation):
    ctrl = RHSC(mdl, OPS, X, U, 5, formulation=formulation, reference=R)
    assert ctrl.horizon == (5 if formulation == "psi" else 6)
    sim = simulate(ctrl, mdl, [0.0, 0.0, 0.0], steps=40)
    assert set(sim.statuses) == {"optimal"}
    x_eq, u_eq = _equilibrium(R)
    np.testing.assert_allclose(sim.x[-1], x_eq, atol=1e-6)
    np.testing.assert_allclose(sim.u[-1], u_eq, atol=1e-5)
    assert np.all(np.abs(sim.u) <= 5 + 1e-9)


def test_mimo_formulations_agree(mdl):
    a = RHSC(mdl, OPS, X, U, 5, formulation="psi", reference=R)
    b = RHSC(mdl, OPS, X, U, 5, formulation="difference", reference=R)
    for x0 in ([0.0, 0.0, 0.0], [1.0, -0.5, 0.3], [-1.5, 1.0, -1.0]):
        ra, rb = a.step(x0), b.step(x0)
        assert ra.status == rb.status == "optimal"
        assert ra.cost == pytest.approx(rb.cost, rel=1e-7, abs=1e-12)
        np.testing.assert_allclose(ra.u_pred, rb.u_pred[:5], atol=1e-5)


def test_weight_623(mdl):
    """||W S||_F^2 with W = diag(1, 3) under a coupled input set |u1| + |u2| <= 1 (a trade-off)."""
    Ud = Polytope([[1, 1], [-1, -1], [1, -1], [-1, 1]], [1, 1, 1, 1])  # not a box: general rows
    plain = RHSC(mdl, OPS, X, Ud, 5, reference=R)
    heavy = RHSC(mdl, OPS, X, Ud, 5, reference=R, W=[1.0, 3.0])
    x0 = [1.0, -0.5, 0.3]
    a, b = plain.step(x0), heavy.step(x0)
    assert a.status == b.status == "optimal"
    assert np.all(np.abs(a.u_pred).sum(axis=1) <= 1 + 1e-9) and np.all(
        np.abs(b.u_pred).sum(axis=1) <= 1 + 1e-9
    )
    assert b.cost == pytest.approx(float(np.sum((b.s_pred * [1.0, 3.0]) ** 2)), rel=1e-12)
    assert a.cost == pytest.approx(float(np.sum(a.s_pred**2)), rel=1e-12)
    # each plan is optimal for its own weight, and the heavier output gets (much) less error
    assert b.cost <= heavy.cost_of(x0, a.u_pred) * (1 + 1e-8)
    assert a.cost <= plain.cost_of(x0, b.u_pred) * (1 + 1e-8)
    assert np.sum(b.s_pred[:, 1] ** 2) < 0.5 * np.sum(a.s_pred[:, 1] ** 2)


def test_rate_bounds_616(mdl):
    ctrl = RHSC(mdl, OPS, X, U, 5, reference=R, du_max=[0.5, 0.5])
    sim = simulate(ctrl, mdl, [0.0, 0.0, 0.0], steps=40, u_prev=[0.0, 0.0])
    assert sim.all_admissible
    du = np.diff(np.vstack([[0.0, 0.0], sim.u]), axis=0)
    assert np.max(np.abs(du)) <= 0.5 + 1e-9
    assert np.max(np.abs(du)) >= 0.5 - 1e-6  # the bound is active at some step
    for res in sim.results:  # and inside every plan
        assert np.max(np.abs(np.diff(res.u_pred, axis=0))) <= 0.5 + 1e-9
    np.testing.assert_allclose(sim.x[-1], _equilibrium(R)[0], atol=1e-4)


def test_mimo_equivalent_control_by_root(mdl):
    """(3.34) for an affine-in-u model is linear: s_{k+1}(u) = a + D u; root finding must agree."""
    ctrl = RHSC(mdl, OPS, X, U, 5, reference=R)

    def s_next(x, u):  # by hand from the definitions (3.10)-(3.12)
        x1 = mdl.f(x, u)
        x2 = mdl.f(x1, np.zeros(2))  # e1_{k+2} does not depend on u_{k+1}
        e1 = x1[0] - R[0], x2[0] - R[0]
        return np.array([0.6 * e1[0] - e1[1], x1[2] - R[1]])

    for x in ([0.45, 0.05, 0.18], [0.5, 0.0, 0.2], [0.55, -0.1, 0.25]):
        x = np.asarray(x)
        a = s_next(x, np.zeros(2))
        D = np.column_stack([s_next(x, e) - a for e in np.eye(2)])
        u_lin = np.linalg.solve(D, -a)
        assert U.contains(u_lin)
        u_root = ctrl.equivalent_control(x)
        np.testing.assert_allclose(u_root, u_lin, atol=1e-9)
        np.testing.assert_allclose(s_next(x, u_root), 0.0, atol=1e-11)
    # at rest, far from r, the solution needs u1 ≈ 20: outside U, so x is outside X_eq (3.36)
    x = np.zeros(3)
    a = s_next(x, np.zeros(2))
    u_lin = np.linalg.solve(np.column_stack([s_next(x, e) - a for e in np.eye(2)]), -a)
    assert not U.contains(u_lin)
    with pytest.raises(EquivalentControlError, match="outside U"):
        ctrl.equivalent_control(x)


def test_mimo_tracking_with_preview(mdl):
    """A reference step at k = 20: the preview lets the output move before the step, then track it."""
    ctrl = RHSC(mdl, OPS, X, U, 5, reference=R)
    r2 = np.array([0.3, 0.0])
    Rk = np.array([R] * 20 + [r2] * 30)
    sim = simulate(ctrl, mdl, [0.0, 0.0, 0.0], r=Rk, steps=50)
    held = simulate(ctrl, mdl, [0.0, 0.0, 0.0], r=R, steps=20)
    assert sim.all_admissible
    np.testing.assert_allclose(sim.r[19], R)
    np.testing.assert_allclose(sim.r[20], r2)
    # identical until the step enters the preview window r_k .. r_{k+N+l} (k = 20 - 6 = 14)
    np.testing.assert_allclose(sim.u[:14], held.u[:14], atol=1e-6)
    assert sim.x[20, 0] < held.x[20, 0] - 0.01  # anticipation of the lower reference
    np.testing.assert_allclose(sim.x[-1], _equilibrium(r2)[0], atol=1e-5)


def test_mimo_analytic_derivatives_same_optimum():
    a = RHSC(mimo_model(False), OPS, X, U, 5, reference=R)
    b = RHSC(mimo_model(True), OPS, X, U, 5, reference=R)
    ra, rb = a.step([1.0, -0.5, 0.3]), b.step([1.0, -0.5, 0.3])
    assert ra.cost == pytest.approx(rb.cost, rel=1e-8, abs=1e-14)
    np.testing.assert_allclose(ra.u, rb.u, atol=1e-6)


def test_wrong_mimo_jacobian_is_a_derivative_error():
    """B = 0 from f_jac: DerivativeError (docs/nonlinear.md), not a singular decoupling matrix."""
    from rhsc_nonlinear import DerivativeError, NonlinearModel

    good = mimo_model(True)
    bad = NonlinearModel(
        good.f, good.h, 3, 2, 2, f_jac=lambda x, u: (good.f_jac(x, u)[0], np.zeros((3, 2))), h_jac=good.h_jac
    )
    with pytest.raises(DerivativeError, match="f_jac"):
        RHSC(bad, OPS, X, U, 5)
