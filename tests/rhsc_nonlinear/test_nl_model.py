"""The model wrapper and clear errors for bad models (shapes, NaN, relative degree, Jacobians)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nl_helpers import mimo_model

from invsets import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    InvsetsError,
    NonFiniteError,
    ParameterError,
    Polytope,
    UnboundedSetError,
)
from rhsc_nonlinear import (
    RHSC,
    DerivativeError,
    DifferenceOperator,
    NLPSettings,
    NonlinearModel,
    RelativeDegreeError,
)
from rhsc_nonlinear.examples import oscillator_equivalent_control, oscillator_model


def _rhsc(osc, model, ops=None, **kw):
    ops = ops if ops is not None else [DifferenceOperator.first_order(osc.rho)]
    return RHSC(model, ops, osc.X, osc.U, 4, reference=[osc.r], **kw)


def test_finite_differences_match_analytic(osc):
    mdl_a, mdl_fd = oscillator_model(osc, True), oscillator_model(osc, False)
    for x, u in [([0.1, -0.3], [1.0]), ([-0.9, 0.9], [4.5]), ([0.8, 0.0], [1.15])]:
        A, B = mdl_a.jacobians(x, u)
        Af, Bf = mdl_fd.jacobians(x, u)
        np.testing.assert_allclose(Af, A, atol=1e-8)
        np.testing.assert_allclose(Bf, B, atol=1e-8)
        # hand derivative of (3.50): d x2+/d x1 = -(Ts/m) c exp(-x1)(1 - x1)
        assert A[1, 0] == pytest.approx(
            -osc.Ts / osc.m * osc.c * math.exp(-x[0]) * (1 - x[0]), rel=1e-14
        )
        assert mdl_a.check_derivatives(x, u) < 1e-8


def test_model_step_matches_invsets(osc):
    mdl = oscillator_model(osc)
    for x, u in [([0.1, -0.3], [1.0]), ([-0.9, 0.9], [4.5])]:
        np.testing.assert_allclose(mdl.step(x, u), osc.f(x, u), rtol=0, atol=1e-15)


def test_wrong_state_shape(osc):
    bad = NonlinearModel(lambda x, u: np.zeros(3), lambda x: x[0], 2, 1, 1)
    with pytest.raises(DimensionError, match=r"f\(x, u\) must be a vector of length 2"):
        _rhsc(osc, bad)


def test_wrong_output_shape(osc):
    bad = NonlinearModel(osc.f, lambda x: np.array([x[0], x[1]]), 2, 1, 1)
    with pytest.raises(DimensionError, match=r"h\(x\) must be a vector of length 1"):
        _rhsc(osc, bad)


def test_nan_model(osc):
    def f(x, u):
        out = osc.f(x, u)
        return out if x[0] < 0.5 else np.array([np.nan, 0.0])

    with pytest.raises(NonFiniteError, match="NaN"):
        _rhsc(osc, NonlinearModel(f, osc.h, 2, 1, 1))


def test_bad_dimensions_and_callables():
    with pytest.raises(DimensionError):
        NonlinearModel(lambda x, u: x, lambda x: x, 0, 1, 1)
    with pytest.raises(DimensionError):
        NonlinearModel("f", lambda x: x, 1, 1, 1)


def test_errors_are_in_the_hierarchy():
    assert issubclass(RelativeDegreeError, AssumptionError)
    assert issubclass(DerivativeError, InvsetsError) and issubclass(DerivativeError, ValueError)


def test_relative_degree_mismatch_in_controller(osc):
    mdl = oscillator_model(osc)
    with pytest.raises(RelativeDegreeError, match="give a DifferenceOperator with 2 coefficients"):
        _rhsc(osc, mdl, [DifferenceOperator.from_poles([0.5, 0.5])])
    with pytest.raises(RelativeDegreeError):
        _rhsc(osc, mdl, [DifferenceOperator((1.0,))])


def test_input_free_output_rejected(osc):
    """An output the input never reaches (y = x1 of an autonomous x) has no relative degree."""
    mdl = NonlinearModel(
        lambda x, u: np.array([x[0] + 0.1 * x[1], 0.9 * x[1]]), lambda x: x[0], 2, 1, 1
    )
    with pytest.raises(RelativeDegreeError, match="does not depend on u_k"):
        _rhsc(osc, mdl)


def test_wrong_jacobian_rejected(osc):
    good = oscillator_model(osc)

    def wrong(x, u):
        A, B = good.f_jac(x, u)
        return A, 2 * B

    mdl = NonlinearModel(good.f, good.h, 2, 1, 1, f_jac=wrong, h_jac=good.h_jac)
    with pytest.raises(DerivativeError, match="differ from central differences"):
        _rhsc(osc, mdl)


def test_wrong_jacobian_shape(osc):
    good = oscillator_model(osc)
    mdl = NonlinearModel(
        good.f, good.h, 2, 1, 1, f_jac=lambda x, u: (np.eye(3), np.ones((2, 1))), h_jac=good.h_jac
    )
    with pytest.raises(DimensionError, match=r"shape \(2, 2\)"):
        _rhsc(osc, mdl)


def test_wrong_explicit_equivalent_control(osc):
    ueq = oscillator_equivalent_control(osc)
    with pytest.raises(AssumptionError, match=r"does not solve s_\{k\+1\} = 0"):
        _rhsc(osc, oscillator_model(osc), equivalent_control=lambda x, R: ueq(x, R) + 0.1)


def test_bad_sets_and_weights(osc):
    mdl = oscillator_model(osc)
    ops = [DifferenceOperator.first_order(osc.rho)]
    with pytest.raises(DimensionError, match="R\\^3"):
        RHSC(mdl, ops, Polytope.box([-1] * 3, [1] * 3), osc.U, 4)
    with pytest.raises(UnboundedSetError):
        RHSC(mdl, ops, osc.X, Polytope([[-1.0]], [0.0]), 4)
    with pytest.raises(EmptySetError):
        RHSC(mdl, ops, osc.X, osc.U, 4, terminal_set=Polytope.box([2, 2], [3, 3]))
    with pytest.raises(DimensionError, match="W must be"):
        RHSC(mdl, ops, osc.X, osc.U, 4, W=np.eye(2))
    with pytest.raises(NonFiniteError):
        RHSC(mdl, ops, osc.X, osc.U, 4, W=[np.nan])
    with pytest.raises(ParameterError, match="N must be"):
        RHSC(mdl, ops, osc.X, osc.U, 0)
    with pytest.raises(ValueError, match="formulation"):
        RHSC(mdl, ops, osc.X, osc.U, 4, formulation="3.22")
    with pytest.raises(NonFiniteError):
        RHSC(mdl, ops, osc.X, osc.U, 4, du_max=[-1.0])
    with pytest.raises(ValueError, match="solver"):
        NLPSettings(solver="ipopt")


def test_step_input_validation(ctrl_psi):
    with pytest.raises(DimensionError):
        ctrl_psi.step([0.0, 0.0, 0.0])
    with pytest.raises(NonFiniteError):
        ctrl_psi.step([np.nan, 0.0])
    with pytest.raises(DimensionError, match="previous"):
        ctrl_psi.step([0.0, 0.0], previous="not a result")


def test_non_square_needs_explicit_equivalent_control(osc):
    """m = 2 inputs, p = 1 output: (3.34) is underdetermined, root finding is refused."""
    Ts = 0.1
    mdl = NonlinearModel(
        lambda x, u: np.array([x[0] + Ts * x[1], x[1] + Ts * (u[0] + u[1])]),
        lambda x: x[0],
        2,
        2,
        1,
    )
    with pytest.raises(AssumptionError, match="m = p"):
        RHSC(mdl, [DifferenceOperator.first_order(0.8)], osc.X, Polytope.box([0, 0], [5, 5]), 4)


def test_mimo_decoupling_rank_checked():
    """Two outputs driven by the same input combination: singular decoupling matrix (assumption 3.2)."""
    Ts = 0.1

    def f(x, u):
        return np.array([x[0] + Ts * (u[0] + u[1]), x[1] + Ts * (u[0] + u[1])])

    mdl = NonlinearModel(f, lambda x: np.array([x[0], x[1]]), 2, 2, 2)
    X, U = Polytope.box([-1, -1], [1, 1]), Polytope.box([-1, -1], [1, 1])
    with pytest.raises(RelativeDegreeError, match="decoupling matrix"):
        RHSC(mdl, [DifferenceOperator((1.0,))] * 2, X, U, 3)


def test_mimo_model_fixture_is_consistent():
    a, b = mimo_model(True), mimo_model(False)
    x, u = np.array([0.3, -0.2, 0.1]), np.array([0.5, -0.4])
    np.testing.assert_allclose(a.jacobians(x, u)[0], b.jacobians(x, u)[0], atol=1e-8)


def test_model_nan_during_solve_is_a_status(osc):
    """A model that starts failing after construction (a region the checks never saw): a status."""
    broken = {"on": False}

    def f(x, u):
        return np.array([np.nan, np.nan]) if broken["on"] and x[1] > 0.5 else osc.f(x, u)

    ctrl = _rhsc(osc, NonlinearModel(f, osc.h, 2, 1, 1))
    broken["on"] = True
    res = ctrl.step([0.0, 0.9])
    assert res.status == "solver_failure" and not res.admissible and not res.fallback
    assert "model evaluation failed" in res.message and "NaN" in res.message
    assert np.isnan(res.cost) and np.all(np.isnan(res.x_pred))


def test_bad_options_raise_parameter_error(osc):
    """Options outside their allowed values are ParameterErrors (tol=-1 was a NonFiniteError,
    max_iterations=0 and N=0 DimensionErrors, solver/formulation plain ValueErrors)."""
    from rhsc_nonlinear import DeltaInputMPC, sliding_q_matrix

    for kw, name in (
        ({"tol": -1.0}, "NLPSettings.tol"),
        ({"feasibility_tol": math.nan}, "NLPSettings.feasibility_tol"),
        ({"max_iterations": 0}, "NLPSettings.max_iterations"),
        ({"check_samples": 2.5}, "NLPSettings.check_samples"),
        ({"solver": "ipopt"}, "NLPSettings.solver"),
        ({"transcription": "collocation"}, "NLPSettings.transcription"),
    ):
        with pytest.raises(ParameterError, match=name):
            NLPSettings(**kw)
    assert type(NLPSettings(max_iterations=np.int64(5)).max_iterations) is int
    mdl = oscillator_model(osc)
    ops = [DifferenceOperator.first_order(osc.rho)]
    with pytest.raises(ParameterError, match="RHSC: formulation must be one of"):
        RHSC(mdl, ops, osc.X, osc.U, 4, formulation="3.22")
    with pytest.raises(ParameterError, match=r"RHSC: N must be an integer >= 1, got 2.0"):
        RHSC(mdl, ops, osc.X, osc.U, 2.0)
    with pytest.raises(ParameterError, match="DeltaInputMPC: N"):
        DeltaInputMPC(mdl, osc.X, osc.U, 0)
    with pytest.raises(ParameterError, match="convention"):
        DifferenceOperator.first_order(0.5, convention="other")
    with pytest.raises(ParameterError, match="sliding_q_matrix: N"):
        sliding_q_matrix(ops[0], 0)
