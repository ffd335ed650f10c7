"""SlidingDesign: the thesis' matrices (4.34), (4.41) and the defining properties of K, L, K̄, N, M."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import AssumptionError, DimensionError, NonFiniteError, SlidingDesign, transmission_zeros
from invsets.examples import mimo, siso


def test_siso_matrices_from_the_thesis():
    d = siso().design
    assert d.relative_degrees == (2,)
    np.testing.assert_allclose(d.G, [[0.1, 0.5]], atol=1e-15)  # (4.34)
    np.testing.assert_allclose(d.H, [[0.4]], atol=1e-15)


def test_mimo_matrices_from_the_thesis():
    d = mimo().design
    assert d.relative_degrees == (2, 1)
    np.testing.assert_allclose(d.G, [[-0.3, 1, 0], [0, 0, 1]], atol=1e-15)  # (4.41)
    np.testing.assert_allclose(d.H, np.diag([0.7, 1.0]), atol=1e-15)


@pytest.mark.parametrize("ex", [siso(), mimo()], ids=["siso", "mimo"])
def test_equivalent_controls_do_what_they_are_defined_to_do(ex):
    d = ex.design
    rng = np.random.default_rng(11)
    print("seed 11")
    for _ in range(5):
        x = rng.uniform(-1, 1, d.n)
        r = rng.uniform(-0.5, 0.5, d.m)
        # (4.8): u = K x + L r puts the state on the surface s = 0 in one step
        x1 = d.A @ x + d.B @ (d.K @ x + d.L @ r)
        np.testing.assert_allclose(d.sliding_variable(x1, r), 0, atol=1e-12)
        # (4.13): u = K̄ x keeps s unchanged (for any reference)
        x1 = d.A @ x + d.B @ (d.Kbar @ x)
        np.testing.assert_allclose(d.sliding_variable(x1, r), d.sliding_variable(x, r), atol=1e-12)
        # (4.12): r~ = H^-1 G x is the reference whose surface passes through x
        np.testing.assert_allclose(d.sliding_variable(x, d.reference_on_surface(x)), 0, atol=1e-12)
    # (4.18): N r, M r is a steady state with output r
    r = np.linspace(0.1, 0.3, d.m)
    xs, us = d.N @ r, d.M @ r
    np.testing.assert_allclose(d.A @ xs + d.B @ us, xs, atol=1e-12)
    np.testing.assert_allclose(d.C @ xs, r, atol=1e-12)
    # (4.9): the augmented closed loop has m unit eigenvalues, the rest inside the unit circle
    ev = np.linalg.eigvals(d.A_eq)
    assert np.sum(np.isclose(ev, 1.0)) == d.m
    assert np.all(np.abs(ev[~np.isclose(ev, 1.0)]) < 1)
    # (4.14): the sliding variable is conserved -> one unit eigenvalue per output
    assert np.sum(np.isclose(np.linalg.eigvals(d.Abar_eq), 1.0)) == d.m


def test_from_poles_matches_alphas():
    ex = siso()
    d = SlidingDesign.from_poles(ex.A, ex.B, ex.C, [0.6])
    assert d.alphas == ((-0.6, 1.0),)
    ex = mimo()
    d2 = SlidingDesign.from_poles(ex.A, ex.B, ex.C, [[0.3], []])
    np.testing.assert_allclose(d2.G, ex.design.G)


def test_transmission_zeros_hand_derived():
    # G(z) = (z - 0.5) / ((z - 0.2)(z - 0.9)) in controllable canonical form has the zero 0.5
    A = np.array([[0.0, 1.0], [-0.18, 1.1]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[-0.5, 1.0]])
    np.testing.assert_allclose(transmission_zeros(A, B, C), [0.5], atol=1e-12)


def test_assumption_errors_say_what_is_wrong():
    ex = siso()
    with pytest.raises(AssumptionError, match="relative degree 2, so alphas"):
        SlidingDesign(ex.A, ex.B, ex.C, [[1.0]])
    with pytest.raises(AssumptionError, match="not a Schur polynomial"):
        SlidingDesign(ex.A, ex.B, ex.C, [[-1.5, 1.0]])
    with pytest.raises(AssumptionError, match="last"):
        SlidingDesign(ex.A, ex.B, ex.C, [[-0.6, 2.0]])
    # non-minimum phase: zero at 1.5
    A = np.array([[0.0, 1.0], [-0.18, 1.1]])
    with pytest.raises(AssumptionError, match="minimum phase"):
        SlidingDesign(A, [[0.0], [1.0]], [[-1.5, 1.0]], [[1.0]])
    # not square
    with pytest.raises(AssumptionError, match="square"):
        SlidingDesign(ex.A, ex.B, np.eye(2), [[-0.6, 1.0], [1.0]])
    # an output that no input reaches
    with pytest.raises(AssumptionError, match="not affected"):
        SlidingDesign(np.diag([0.5, 0.5]), [[1.0], [0.0]], [[0.0, 1.0]], [[1.0]])


def test_shape_and_value_errors():
    ex = siso()
    with pytest.raises(DimensionError):
        SlidingDesign(ex.A[:1], ex.B, ex.C, [[-0.6, 1.0]])
    with pytest.raises(NonFiniteError):
        SlidingDesign([[np.nan, 0.5], [-0.8, 1.6]], ex.B, ex.C, [[-0.6, 1.0]])
    with pytest.raises(DimensionError):
        SlidingDesign(ex.A, ex.B, ex.C, [[-0.6, 1.0], [1.0]])


def test_immutable_and_exact_version():
    d = siso().design
    with pytest.raises(AttributeError):
        d.A = np.eye(2)
    with pytest.raises(ValueError):
        d.G[0, 0] = 1.0
    ex = d.exact()
    from fractions import Fraction

    assert ex.G == [[Fraction(1, 10), Fraction(1, 2)]] and ex.H == [[Fraction(2, 5)]]
    np.testing.assert_allclose(np.array(ex.Kbar, dtype=float), d.Kbar, atol=1e-15)
    np.testing.assert_allclose(np.array(ex.A_eq, dtype=float), d.A_eq, atol=1e-15)


def test_relative_degree_of_a_system_with_large_entries():
    """CB = 0.5, so d = 1, although A and B hold entries of 1e5; G(z) = (0.5 z + 1e10) / z^2 has
    its zero at -2e10, so the system is not minimum phase and must be refused (a threshold on
    the largest entry called CB zero, took d = 2 and found no zeros)."""
    from invsets.sliding.design import relative_degrees

    A, B, C = [[0, 1e5], [0, 0]], [[0.5], [1e5]], [[1, 0]]
    assert relative_degrees(A, B, C) == (1,)
    with pytest.raises(AssumptionError, match="not minimum phase"):
        SlidingDesign(A, B, C, [[1.0]])


@pytest.mark.parametrize("case", ["state", "input_up", "input_and_output_down", "mimo_input"])
def test_a_change_of_units_changes_nothing(case):
    """The design is the same up to the change of units: state x' = T^-1 x, inputs scaled by 1e6,
    inputs and outputs by 1e-6, the MIMO example's inputs by 1e-5 (all were refused)."""
    from invsets import examples

    ex = examples.mimo() if case == "mimo_input" else examples.siso()
    A, B, C = np.asarray(ex.A), np.asarray(ex.B), np.asarray(ex.C)
    ref = SlidingDesign(A, B, C, ex.alphas)
    if case == "state":
        T = np.diag([1.0, 1e4])
        d = SlidingDesign(np.linalg.inv(T) @ A @ T, np.linalg.inv(T) @ B, C @ T, ex.alphas)
        assert np.allclose(d.G @ np.linalg.inv(T), ref.G, rtol=1e-9)
    elif case == "input_up":
        d = SlidingDesign(A, B * 1e6, C, ex.alphas)
    elif case == "input_and_output_down":
        d = SlidingDesign(A, B * 1e-6, C * 1e-6, ex.alphas)
    else:
        d = SlidingDesign(A, B * 1e-5, C, ex.alphas)
    assert d.relative_degrees == ref.relative_degrees
    assert np.allclose(np.sort_complex(d.zeros), np.sort_complex(ref.zeros), atol=1e-8)
