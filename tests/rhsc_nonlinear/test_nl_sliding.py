"""Difference operators, Ψ by recursive substitution (3.55), the Q matrix (3.58)."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import AssumptionError, DimensionError, NonFiniteError
from rhsc_nonlinear import DifferenceOperator, SlidingSurface, sliding_q_matrix
from rhsc_nonlinear.examples import oscillator_model
from rhsc_nonlinear.sliding import sample_points


def test_first_order_conventions():
    assert DifferenceOperator.first_order(0.8).coefficients == (0.8, -1.0)  # (3.54)
    assert DifferenceOperator.first_order(0.6, "monic").coefficients == (
        -0.6,
        1.0,
    )  # (4.6), example 4.4.1
    D = DifferenceOperator((0.8, -1.0))
    assert (D.order, D.relative_degree) == (1, 2)
    np.testing.assert_allclose(D.roots, [0.8])
    # s_t = 0.8 e_t - e_{t+1} by hand
    np.testing.assert_allclose(D.apply([1.0, 2.0, 4.0]), [0.8 - 2.0, 1.6 - 4.0])


def test_from_poles_second_order():
    D = DifferenceOperator.from_poles([0.5, 0.2])  # (z - 0.5)(z - 0.2) = z^2 - 0.7 z + 0.1
    np.testing.assert_allclose(D.coefficients, [0.1, -0.7, 1.0])
    assert D.relative_degree == 3


@pytest.mark.parametrize("coeffs", [(1.2, -1.0), (-1.0, 1.0), (0.25, 0.0, 1.0, 0.0)])
def test_non_schur_or_degenerate_rejected(coeffs):
    with pytest.raises(AssumptionError):
        DifferenceOperator(coeffs)


def test_bad_coefficients():
    with pytest.raises(NonFiniteError):
        DifferenceOperator((np.nan, 1.0))
    with pytest.raises(DimensionError):
        DifferenceOperator(())


def test_q_matrix_is_358():
    """(3.58) typed in from the thesis for rho = 0.8, N = 4 (5 x 5)."""
    rho = 0.8
    Q358 = np.array(
        [
            [rho**2, -rho, 0, 0, 0],
            [-rho, 1 + rho**2, -rho, 0, 0],
            [0, -rho, 1 + rho**2, -rho, 0],
            [0, 0, -rho, 1 + rho**2, -rho],
            [0, 0, 0, -rho, 1],
        ]
    )
    np.testing.assert_allclose(
        sliding_q_matrix(DifferenceOperator.first_order(rho), 4), Q358, atol=1e-15
    )
    # the monic chapter-4 sign gives the same Q (the cost does not see the sign)
    np.testing.assert_allclose(
        sliding_q_matrix(DifferenceOperator.first_order(rho, "monic"), 4), Q358, atol=1e-15
    )


def test_psi_by_substitution_is_355(osc):
    """Ψ built by composing (3.50) equals the closed form (3.55); (3.54)'s sign is the negative."""
    mdl = oscillator_model(osc)
    thesis = SlidingSurface(mdl, [DifferenceOperator.first_order(osc.rho)], [2.5])
    monic = SlidingSurface(mdl, [DifferenceOperator.first_order(osc.rho, "monic")], [2.5])
    for x in sample_points(osc.X, 25, seed=3):
        assert thesis.psi(x, [osc.r])[0] == pytest.approx(-osc.psi(x), abs=1e-14)
        assert monic.psi(x, [osc.r])[0] == pytest.approx(osc.psi(x), abs=1e-14)
        s, J = thesis.psi_and_jacobian(x, [osc.r])
        np.testing.assert_allclose(J, -osc.psi_row.reshape(1, 2), atol=1e-14)


def test_psi_independent_of_nominal_input(osc):
    mdl = oscillator_model(osc)
    a = SlidingSurface(mdl, [DifferenceOperator.first_order(osc.rho)], [0.0])
    b = SlidingSurface(mdl, [DifferenceOperator.first_order(osc.rho)], [5.0])
    x = np.array([0.3, -0.4])
    assert a.psi(x, [0.8])[0] == b.psi(x, [0.8])[0]


def test_from_errors_matches_psi_on_trajectory(osc):
    """D(e) from predicted errors equals Ψ of the predicted states (3.6) = (3.7)."""
    mdl = oscillator_model(osc)
    sf = SlidingSurface(mdl, [DifferenceOperator.first_order(osc.rho)], [2.5])
    X = mdl.rollout([0.1, 0.2], [[1.0], [2.0], [0.5], [3.0]])
    E = X[:, :1] - osc.r
    S = sf.from_errors(E)
    np.testing.assert_allclose(S[:, 0], [sf.psi(x, [osc.r])[0] for x in X[:-1]], atol=1e-14)


def test_relative_degree_mismatch(osc):
    from rhsc_nonlinear import RelativeDegreeError

    mdl = oscillator_model(osc)
    too_short = SlidingSurface(mdl, [DifferenceOperator((1.0,))], [2.5])
    with pytest.raises(RelativeDegreeError, match="exceeds 1"):
        too_short.check_relative_degrees(osc.X, osc.U)
    too_long = SlidingSurface(mdl, [DifferenceOperator.from_poles([0.5, 0.5])], [2.5])
    with pytest.raises(RelativeDegreeError, match="relative degree is 2"):
        too_long.check_relative_degrees(osc.X, osc.U)
    SlidingSurface(mdl, [DifferenceOperator.first_order(0.8)], [2.5]).check_relative_degrees(
        osc.X, osc.U
    )


def test_one_operator_per_output(osc):
    with pytest.raises(DimensionError, match="one DifferenceOperator per output"):
        SlidingSurface(oscillator_model(osc), [DifferenceOperator((0.8, -1.0))] * 2, [2.5])
