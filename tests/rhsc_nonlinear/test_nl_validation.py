"""Wrong arguments raise the toolkit's errors (invsets.errors), with messages that say what is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from invsets.errors import DimensionError, InvsetsError, NonFiniteError
from rhsc_nonlinear import RHSC, DifferenceOperator, simulate
from rhsc_nonlinear.examples import oscillator_model


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda c, f: simulate(c, f, [0, 0, 0], steps=2), "x0 must be a vector of length 2"),
        (lambda c, f: simulate(c, f, "ab", steps=2), "x0 must be numeric"),
        (lambda c, f: simulate(c, f, [0, 0], steps=2, u_prev=[1, 2]), "u_prev must be a vector of length 1"),
        (lambda c, f: simulate(c, lambda x, u: 0.0, [0, 0], steps=2), "plant f\\(x, u\\) must be a vector of length 2"),
        (lambda c, f: c.step([0, 0], u_prev=[1, 2]), "u_prev must be a vector of length 1"),
        (lambda c, f: c.cost_of([0, 0], [1, 2, 3]), "U must have 4 rows of 1 inputs"),
    ],
)
def test_wrong_shapes_raise_dimension_error(ctrl_psi, osc, call, match):
    with pytest.raises(DimensionError, match=match) as info:
        call(ctrl_psi, osc.f)
    assert isinstance(info.value, InvsetsError)


def test_cost_of_nan_plan(ctrl_psi):
    with pytest.raises(NonFiniteError, match="U contains NaN"):
        ctrl_psi.cost_of([0, 0], [np.nan] * 4)


@pytest.mark.parametrize(
    "ueq, match",
    [
        (lambda x, R: [1.0, 2.0], "must return 1 entries"),
        (lambda x, R: None, "returned None"),
        (lambda x, R: "a", "must return numbers"),
    ],
)
def test_explicit_equivalent_control_of_wrong_shape(osc, ueq, match):
    with pytest.raises(DimensionError, match=match):
        RHSC(oscillator_model(), [DifferenceOperator.first_order(0.8)], osc.X, osc.U, 4, equivalent_control=ueq)


def test_explicit_equivalent_control_nan_is_named(osc):
    with pytest.raises(NonFiniteError, match="explicit equivalent control returned NaN"):
        RHSC(
            oscillator_model(),
            [DifferenceOperator.first_order(0.8)],
            osc.X,
            osc.U,
            4,
            equivalent_control=lambda x, R: np.nan,
        )


@pytest.mark.parametrize("value", ["no", 0, 1, None])
def test_warm_start_must_be_bool(value):
    from invsets.errors import ParameterError
    from rhsc_nonlinear import NLPSettings

    with pytest.raises(ParameterError, match="warm_start must be True or False"):
        NLPSettings(warm_start=value)
    assert NLPSettings(warm_start=np.bool_(False)).warm_start is False


def test_all_zero_weight_rejected(osc):
    from invsets.errors import ParameterError

    op = [DifferenceOperator.first_order(0.8)]
    with pytest.raises(ParameterError, match="W is all zeros"):
        RHSC(oscillator_model(), op, osc.X, osc.U, 4, W=[0.0])
    with pytest.raises(ParameterError, match="W is all zeros"):
        RHSC(oscillator_model(), op, osc.X, osc.U, 4, W=[[0.0]])
