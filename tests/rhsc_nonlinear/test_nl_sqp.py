"""The ``"sqp"`` solver (own SQP, DAQP subproblems) against hand solutions and against SLSQP.

References from outside the code under test: closed-form optima of small NLPs (Lagrange
conditions by hand), scipy's SLSQP on the very same horizon problems (the package's reference
solver, an independent implementation), the oscillator's equilibrium (3.59), and projections of
inputs onto intervals computed by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from nl_helpers import mimo_model, rollout_350

from invsets import Polytope
from invsets.errors import ParameterError
from rhsc_core import status as ST
from rhsc_core.errors import ConfigurationError
from rhsc_nonlinear import RHSC, DeltaInputMPC, DifferenceOperator, NLPSettings, simulate
from rhsc_nonlinear.examples import oscillator_model, oscillator_rhsc
from rhsc_nonlinear.sqp import sqp

print("sqp tests: deterministic (no random draws except where a seed is printed)")
NONE2 = (np.zeros((0, 2)), np.zeros(0))


def _ls(center, cons_in=None, cons_eq=None):
    """``evaluate`` of ``min ||z - center||^2`` with optional nonlinear rows ``(c, J)``."""
    center = np.asarray(center, dtype=float)

    def ev(z, order):
        r = z - center
        ci, Ji = cons_in(z) if cons_in else (np.zeros(0), np.zeros((0, z.size)))
        ce, Je = cons_eq(z) if cons_eq else (np.zeros(0), np.zeros((0, z.size)))
        if order == 0:
            return r @ r, ci, ce
        return r @ r, 2 * r, ci, Ji, ce, Je, np.eye(z.size)

    return ev


@pytest.mark.parametrize("hessian", ["gauss-newton", "bfgs"])
def test_sqp_nonlinear_equality_by_hand(hessian):
    """Closest point of the unit circle to (1, 2): (1, 2)/sqrt(5) (Lagrange, by hand)."""
    ev = _ls([1.0, 2.0], cons_eq=lambda z: (np.array([z @ z - 1.0]), 2 * z[None, :]))
    res = sqp(ev, [1.0, 0.0], [-np.inf] * 2, [np.inf] * 2, *NONE2, *NONE2, hessian=hessian)
    assert res.status == 0 and res.success
    np.testing.assert_allclose(res.x, np.array([1.0, 2.0]) / math.sqrt(5.0), atol=1e-8)


def test_sqp_linear_rows_and_bounds_by_hand():
    """min (z0-3)^2 + (z1-3)^2 s.t. z0 + z1 <= 2, z1 = 2 z0 - 1 (equality), z0 <= 0.9:
    on the line z1 = 2 z0 - 1 the sum row gives z0 <= 1, the bound z0 <= 0.9 is tighter and the
    unconstrained optimum on the line (z0 = 2.2) is beyond it, so z = (0.9, 0.8)."""
    ev = _ls([3.0, 3.0])
    G, b = np.array([[1.0, 1.0]]), np.array([2.0])
    Ge, be = np.array([[-2.0, 1.0]]), np.array([-1.0])
    res = sqp(ev, [-5.0, 5.0], [-np.inf, -np.inf], [0.9, np.inf], G, b, Ge, be)
    assert res.status == 0
    np.testing.assert_allclose(res.x, [0.9, 0.8], atol=1e-10)


def test_sqp_incompatible_linear_rows_is_status_4():
    """z0 >= 1, z1 >= 0 (bounds) and z0 + z1 <= -5: no point; SLSQP's code 4 -> failure."""
    res = sqp(_ls([0.0, 0.0]), [0.0, 0.0], [1.0, 0.0], [np.inf, np.inf],
              np.array([[1.0, 1.0]]), np.array([-5.0]), *NONE2)
    assert res.status == 4 and not res.success
    assert ST.from_scipy("slsqp", res.status, res.success) == "solver_failure"


def test_sqp_iteration_limit_is_status_9():
    ev = _ls([1.0, 2.0], cons_eq=lambda z: (np.array([z @ z - 1.0]), 2 * z[None, :]))
    res = sqp(ev, [1.0, 0.0], [-np.inf] * 2, [np.inf] * 2, *NONE2, *NONE2, max_iterations=1)
    assert res.status == 9 and res.nit == 1
    assert ST.from_scipy("slsqp", res.status, res.success) == "iteration_limit"


def _agree(a, b, u_tol=1e-5):
    assert a.status == b.status == "optimal"
    assert b.cost == pytest.approx(a.cost, rel=1e-7, abs=1e-10)
    np.testing.assert_allclose(b.u, a.u, atol=u_tol)


@pytest.mark.parametrize("formulation", ["psi", "difference"])
@pytest.mark.parametrize("transcription", ["sequential", "simultaneous"])
def test_rhsc_oscillator_same_optimum_as_slsqp(formulation, transcription):
    """(3.22)/(3.25) with the terminal set 𝒮 (nonlinear rows): the same optimum as SLSQP from
    several states, cold and warm."""
    ref = oscillator_rhsc(formulation=formulation).with_settings(transcription=transcription)
    new = ref.with_settings(solver="sqp")
    for x0 in ([0.0, 0.0], [0.582, -0.986], [0.319, -0.562], [0.716, 0.13]):
        a, b = ref.step(x0), new.step(x0)
        _agree(a, b)
        a2, b2 = ref.step(a.x_pred[1], previous=a), new.step(a.x_pred[1], previous=a)
        _agree(a2, b2)


def test_rhsc_oscillator_first_step_by_hand(osc):
    """The first input of (3.22) from rest saturates x2 at its bound 1 (docs/nonlinear.md):
    u0 = (1 - 0) * m / Ts = 2.0 exactly; the solver reaches it in a few iterations."""
    res = oscillator_rhsc().with_settings(solver="sqp").step([0.0, 0.0])
    assert res.status == "optimal"
    assert res.u[0] == pytest.approx(osc.m / osc.Ts, abs=1e-8)
    assert res.iterations <= 9  # SLSQP: 9 (benchmarks/results/rhsc_nonlinear.md)


@pytest.mark.parametrize("hessian", ["auto", "gauss-newton", "bfgs"])
def test_rhsc_closed_loop_reaches_the_equilibrium(osc, hessian):
    """Figure 3.6: y -> r = 0.8 with u -> c exp(-r) r (3.59 at s = 0), every step optimal."""
    ctrl = oscillator_rhsc().with_settings(solver="sqp", hessian=hessian)
    sim = simulate(ctrl, osc.f, [0.0, 0.0], steps=50)
    assert set(sim.statuses) == {"optimal"} and sim.all_admissible
    assert sim.y_final[0] == pytest.approx(0.8, abs=1e-4)
    assert sim.u[-1, 0] == pytest.approx(osc.c * math.exp(-0.8) * 0.8, abs=1e-3)


def test_mimo_weight_and_rate_bounds_same_optima_as_slsqp():
    """(3.45) with W (6.23) and rate bounds (6.16) on a 3-state, 2-input model: at every state
    of SLSQP's closed loop (with its previous plan) the SQP finds the same optimal cost (to
    the absolute ``tol = 1e-10`` both solvers stop at), the same applied input up to SLSQP's accuracy in the flat directions, and
    its own closed loop reaches the equilibrium x* = (r1, 0, r2)."""
    mdl = mimo_model(analytic=True)
    ops = (DifferenceOperator.first_order(0.6), DifferenceOperator((1.0,)))
    kw = dict(formulation="difference", reference=[0.5, 0.2], W=[1.0, 3.0], du_max=[0.5, 0.5])
    X, U = Polytope.box([-2] * 3, [2] * 3), Polytope.box([-5, -5], [5, 5])
    ref = RHSC(mdl, ops, X, U, 5, **kw)
    new = RHSC(mdl, ops, X, U, 5, settings=NLPSettings(solver="sqp"), **kw)
    a = simulate(ref, mdl, [0.0, 0.0, 0.0], steps=20, u_prev=[0.0, 0.0])
    its = []
    for k, ra in enumerate(a.results):
        rb = new.step(a.x[k], u_prev=a.u[k - 1] if k else [0.0, 0.0],
                      previous=a.results[k - 1] if k else None)
        assert rb.status == "optimal" and not rb.fallback
        assert abs(rb.cost - ra.cost) <= 1e-7 * ra.cost + 1e-10
        np.testing.assert_allclose(rb.u, ra.u, atol=1e-4)
        its.append((ra.iterations, rb.iterations))
    assert np.sum(its, axis=0)[1] < np.sum(its, axis=0)[0]  # fewer iterations in all
    b = simulate(new, mdl, [0.0, 0.0, 0.0], steps=40, u_prev=[0.0, 0.0])
    np.testing.assert_allclose(b.x[-1], [0.5, 0.0, 0.2], atol=1e-4)
    assert np.max(np.abs(np.diff(np.vstack([[0.0, 0.0], b.u]), axis=0))) <= 0.5 + 1e-9


@pytest.mark.parametrize("hessian", ["auto", "bfgs"])
def test_delta_mpc_same_optimum_as_slsqp(osc, hessian):
    ref = DeltaInputMPC(oscillator_model(osc), osc.X, osc.U, osc.N, Q=[1.0], R=[0.1],
                        reference=[osc.r])
    new = ref.with_settings(solver="sqp", hessian=hessian)
    for x0, up in (([0.0, 0.0], [0.0]), ([0.2, 0.1], [1.0]), ([0.5, -0.3], [3.0])):
        a, b = ref.step(x0, u_prev=up), new.step(x0, u_prev=up)
        _agree(a, b)
        # and its plan is a local minimum by an independent rollout: no perturbation is cheaper
        rng = np.random.default_rng(3)
        for _ in range(50):
            Up = np.clip(b.u_pred[:, 0] + rng.normal(0, 1e-3, osc.N), 0, 5)
            Xp = rollout_350(osc, np.array(x0), Up[None, :])[0]
            if np.all(np.abs(Xp[1:]) <= 1):
                assert new.cost_of(x0, Up, u_prev=up) >= b.cost - 1e-12


def test_sqp_statuses_map_through_rhsc_core():
    """An iteration limit is a status, not an exception; the point is applied when feasible."""
    r = oscillator_rhsc().with_settings(solver="sqp", max_iterations=1).step([0.0, 0.0])
    assert r.status == "iteration_limit" and r.solver_status.endswith("(status 9)")
    assert not r.optimal


def test_settings_validation():
    with pytest.raises(ParameterError, match="hessian"):
        NLPSettings(hessian="newton")
    with pytest.raises(ParameterError, match="project_inputs"):
        NLPSettings(project_inputs="yes")
    with pytest.raises(ParameterError, match="solver"):
        NLPSettings(solver="ipopt")


# -- project_inputs ------------------------------------------------------------------------------


def _rate_ctrl(settings):
    mdl = mimo_model(analytic=True)
    ops = (DifferenceOperator.first_order(0.6), DifferenceOperator((1.0,)))
    return RHSC(mdl, ops, Polytope.box([-2] * 3, [2] * 3), Polytope.box([-5, -1], [5, 1]), 5,
                formulation="difference", reference=[0.5, 0.2], du_max=[0.3, 0.3],
                settings=settings)


def test_project_inputs_by_hand():
    """Row-by-row projection onto [max(lo, u_prev - du), min(hi, u_prev + du)], by hand."""
    ctrl = _rate_ctrl(NLPSettings(project_inputs=True))
    U = np.array([[0.7, 2.0], [0.1, -3.0], [0.1, 0.5]])
    P = ctrl._project(U, np.array([0.2, 0.9]))
    # row 0: u1 in [-0.1, 0.5] -> 0.5; u2 in [0.6, 1.0] -> 1.0
    # row 1: u1 in [0.2, 0.8] -> 0.2; u2 in [0.7, 1.0] -> 0.7
    # row 2: u1 in [-0.1, 0.5] -> 0.1; u2 in [0.4, 1.0] -> 0.5
    np.testing.assert_allclose(P, [[0.5, 1.0], [0.2, 0.7], [0.1, 0.5]], atol=0)
    # u_prev outside U by more than du: the rate interval is empty, the row is clipped to U
    P2 = ctrl._project(np.array([[0.0, 5.0]]), np.array([0.0, 3.0]))
    np.testing.assert_allclose(P2, [[0.0, 1.0]])


@pytest.mark.parametrize("solver", ["slsqp", "sqp"])
def test_project_inputs_applied_inputs_exactly_in_bounds(solver):
    """With project_inputs the applied inputs meet the box and rate bounds to rounding, and the
    closed loop is the unprojected one within the solver tolerance."""
    plain = _rate_ctrl(NLPSettings(solver=solver))
    proj = _rate_ctrl(NLPSettings(solver=solver, project_inputs=True))
    mdl = plain.model
    a = simulate(plain, mdl, [0.0, 0.0, 0.0], steps=20, u_prev=[0.0, 0.0])
    b = simulate(proj, mdl, [0.0, 0.0, 0.0], steps=20, u_prev=[0.0, 0.0])
    du = np.diff(np.vstack([[0.0, 0.0], b.u]), axis=0)
    assert np.max(np.abs(du)) <= 0.3 * (1 + 1e-15)
    assert np.all(b.u >= [-5, -1]) and np.all(b.u <= [5, 1])
    np.testing.assert_allclose(b.u, a.u, atol=1e-5)
    for r in b.results:  # the result is consistent: states rolled out from the projected plan
        np.testing.assert_allclose(r.x_pred, mdl.rollout(r.x_pred[0], r.u_pred), atol=0)


def test_project_inputs_needs_a_box():
    m2 = mimo_model(analytic=True)
    ops = (DifferenceOperator.first_order(0.6), DifferenceOperator((1.0,)))
    X = Polytope.box([-2] * 3, [2] * 3)
    RHSC(m2, ops, X, Polytope.box([-5, -5], [5, 5]), 5, settings=NLPSettings(project_inputs=True))
    skew = Polytope(np.array([[1.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]), np.array([5.0, 5.0, 5.0]))
    with pytest.raises(ConfigurationError, match="box"):
        RHSC(m2, ops, X, skew, 5, settings=NLPSettings(project_inputs=True))
