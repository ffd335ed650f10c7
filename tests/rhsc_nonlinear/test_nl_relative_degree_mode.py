"""RHSC(relative_degree="at_least"): an operator shorter than the relative degree (thesis ch. 5)."""

import numpy as np
import pytest

from invsets import Polytope
from rhsc_core import simulate
from rhsc_core.errors import ConfigurationError
from rhsc_nonlinear import RHSC, DifferenceOperator, NonlinearModel, RelativeDegreeError

Ts = 0.1


def f(x, u):  # a discrete triple integrator: y = x1 has relative degree 3
    return np.array([x[0] + Ts * x[1], x[1] + Ts * x[2], x[2] + Ts * u[0]])


MODEL = NonlinearModel(f, lambda x: x[0], n=3, m=1, p=1)
X, U = Polytope.box([-5] * 3, [5] * 3), Polytope.box([-2], [2])
OP = DifferenceOperator.first_order(0.8, convention="monic")


def test_default_refuses_and_at_least_accepts():
    with pytest.raises(RelativeDegreeError, match="exceeds 2"):
        RHSC(MODEL, [OP], X, U, 8)
    ctrl = RHSC(MODEL, [OP], X, U, 8, relative_degree="at_least", reference=[1.0])
    assert ctrl.relative_degree == "at_least"
    # with_settings keeps the mode
    assert ctrl.with_settings(max_iterations=50).relative_degree == "at_least"


def test_at_least_closed_loop_tracks_and_holds_last_input():
    ctrl = RHSC(MODEL, [OP], X, U, 8, relative_degree="at_least", reference=[1.0])
    cl = simulate(ctrl, f, [0.0, 0.0, 0.0], steps=80)
    assert cl.all_admissible
    # the horizon carries the extra delay: from e = -1 to within 2 % in 8 s (after an overshoot
    # to 1.38: the first-order surface does not damp the third integrator)
    assert abs(cl.y_final[0] - 1.0) < 0.02 and cl.y.max() < 1.5
    # warm start: the shifted plan with the last input held
    r0 = cl.results[10]
    (_, Ush), certified = ctrl._shifted(cl.x[11], r0.reference, np.asarray(r0.u_pred))
    np.testing.assert_array_equal(Ush[:-1], r0.u_pred[1:])
    np.testing.assert_array_equal(Ush[-1], r0.u_pred[-1])
    assert certified is False


def test_operator_too_long_still_refused_and_options_checked():
    with pytest.raises(RelativeDegreeError):
        RHSC(MODEL, [DifferenceOperator.from_poles([0.5] * 3)], X, U, 8, relative_degree="at_least")
    with pytest.raises(ConfigurationError):
        RHSC(MODEL, [OP], X, U, 8, relative_degree="sometimes")
    with pytest.raises(ConfigurationError, match="terminal_set=None"):
        RHSC(MODEL, [OP], X, U, 8, relative_degree="at_least", terminal_set=X)


def test_at_least_allows_more_inputs_than_outputs():
    def f2(x, u):
        return np.array([x[0] + Ts * x[1], x[1] + Ts * x[2], x[2] + Ts * (u[0] + u[1])])

    m2 = NonlinearModel(f2, lambda x: x[0], n=3, m=2, p=1)
    U2 = Polytope.box([-1, -1], [1, 1])
    ctrl = RHSC(m2, [OP], X, U2, 8, relative_degree="at_least", reference=[0.5])
    res = ctrl.step([0.0, 0.0, 0.0])
    assert res.admissible and res.u_pred.shape == (8, 2)
