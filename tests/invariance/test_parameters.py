"""Options outside their allowed values (tolerances, iteration bounds, contraction factors,
counts, method names) raise ParameterError naming the function, the parameter and the value,
in every public function of invsets.invariance and invsets.sliding (audit R5)."""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest

from invsets import (
    ParameterError,
    Polytope,
    max_control_invariant,
    max_positive_invariant,
    mpi_sandwich,
    n_step_controllable_set,
    pre_set,
    reduced_invariant_sliding_domain,
    relative_degrees,
    sliding_domain_projection,
    steady_state_projector,
)
from invsets._validate import choice, nonneg_float, open_unit, positive_float, positive_int
from invsets.examples import siso
from invsets.sliding import convex_inner_approximation

A = np.array([[0.5, 1.0], [0.0, 0.5]])
BOX = Polytope.box([-1, -1], [1, 1])
DI_A = np.array([[1.0, 1.0], [0.0, 1.0]])  # double integrator
DI_B = np.array([[0.0], [1.0]])
X5 = Polytope.box([-5, -5], [5, 5])
U1 = Polytope.box([-1], [1])

BAD_TOL = [float("nan"), float("inf"), -1.0, -1e-12, "abc", True, None, [1e-6]]
BAD_ITER = [0, -3, 2.5, 10.0, "50", True, None]
BAD_CONTRACTION = [0.0, 1.0, 1.5, -0.5, float("nan"), "x", True]


@pytest.mark.parametrize("tol", BAD_TOL)
def test_max_positive_invariant_rejects_bad_tol(tol):
    # tol=nan used to return X itself "converged"; tol=-1 was accepted
    with pytest.raises(ParameterError, match=r"max_positive_invariant: tol must be a finite number >= 0"):
        max_positive_invariant(A, BOX, tol=tol)


@pytest.mark.parametrize("max_iter", BAD_ITER)
def test_max_positive_invariant_rejects_bad_max_iter(max_iter):
    with pytest.raises(ParameterError, match=r"max_iter must be an integer >= 1, got"):
        max_positive_invariant(A, BOX, max_iter=max_iter)


@pytest.mark.parametrize("contraction", BAD_CONTRACTION)
def test_max_positive_invariant_rejects_bad_contraction(contraction):
    with pytest.raises(ParameterError, match=r"contraction must be a number strictly between 0 and 1"):
        max_positive_invariant(A, BOX, contraction=contraction)


def test_tol_zero_is_allowed_and_exact_for_a_stable_system():
    O, inf = max_positive_invariant(A, BOX, tol=0, info=True)
    assert inf.reason == "finitely determined" and O.equals(max_positive_invariant(A, BOX))
    assert isinstance(inf.tol, float)
    # numpy scalars are numbers too
    O2 = max_positive_invariant(A, BOX, tol=np.float64(1e-6), max_iter=np.int64(50))
    assert O2.equals(O)


@pytest.mark.parametrize("tol", [-1.0, float("nan"), "abc"])
def test_max_control_invariant_rejects_bad_tol_instead_of_running_to_max_iter(tol):
    # a negative tol used to run silently to max_iter (the stopping test could never be met)
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"max_control_invariant: tol must be"):
        max_control_invariant(DI_A, DI_B, X5, U1, tol=tol, max_iter=20, warn=False)
    assert time.perf_counter() - t0 < 1.0  # refused before any iteration


@pytest.mark.parametrize("max_iter", BAD_ITER)
def test_max_control_invariant_rejects_bad_max_iter(max_iter):
    with pytest.raises(ParameterError, match="max_control_invariant: max_iter"):
        max_control_invariant(DI_A, DI_B, X5, U1, max_iter=max_iter)


@pytest.mark.parametrize("N", [-1, 1.5, 2.0, "3", True, None])
def test_n_step_controllable_set_rejects_bad_N(N):
    with pytest.raises(ParameterError, match=r"n_step_controllable_set: N must be an integer >= 0"):
        n_step_controllable_set(DI_A, DI_B, BOX, X5, U1, N)


def test_n_step_controllable_set_accepts_zero_and_numpy_integers():
    assert n_step_controllable_set(DI_A, DI_B, BOX, X5, U1, 0).equals(BOX)
    K = n_step_controllable_set(DI_A, DI_B, BOX, X5, U1, np.int64(1))
    assert K.equals(pre_set(DI_A, DI_B, BOX, X=X5, U=U1))


def test_pre_set_rejects_unknown_method_even_when_no_projection_is_needed():
    with pytest.raises(ParameterError, match=r"pre_set: method must be one of"):
        pre_set(DI_A, DI_B, BOX, U=U1, method="simplex")
    with pytest.raises(ParameterError, match=r"pre_set: method"):  # empty target: no projection
        pre_set(DI_A, DI_B, Polytope.empty(2), U=U1, method="simplex")


@pytest.mark.parametrize(
    "kw, name",
    [({"tol": -1.0}, "tol"), ({"contraction": 1.0}, "contraction"), ({"max_iter": 0}, "max_iter"),
     ({"contraction": float("nan")}, "contraction")],
)
def test_mpi_sandwich_rejects_bad_options(kw, name):
    # contraction is checked even when A is stable (then it is not used at all)
    with pytest.raises(ParameterError, match=f"mpi_sandwich: {name}"):
        mpi_sandwich(np.array([[1.0, 0.1], [0.0, 0.9]]), BOX, **kw)
    with pytest.raises(ParameterError, match=f"mpi_sandwich: {name}"):
        mpi_sandwich(A, BOX, **kw)


@pytest.mark.parametrize("atol", [-1e-9, float("nan"), "tiny"])
def test_atol_of_steady_state_projector_and_relative_degrees(atol):
    with pytest.raises(ParameterError, match="steady_state_projector: atol"):
        steady_state_projector(np.eye(2), atol=atol)
    with pytest.raises(ParameterError, match="relative_degrees: atol"):
        relative_degrees(A, DI_B, [[1.0, 0.0]], atol=atol)


def test_sliding_domains_pass_the_checks_through():
    ex = siso()
    for kw in ({"tol": float("nan")}, {"max_iter": 0}, {"contraction": 2.0}):
        with pytest.raises(ParameterError, match="max_positive_invariant"):
            reduced_invariant_sliding_domain(ex.design, ex.X, ex.U, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from invsets import invariant_sliding_domain

        T = invariant_sliding_domain(ex.design, ex.X, ex.U, warn=False)
    with pytest.raises(ParameterError, match="sliding_domain_projection: method"):
        sliding_domain_projection(T, ex.design, method="exact")


def _disc(x):
    return float(np.dot(x, x)) <= 0.64


@pytest.mark.parametrize(
    "kw, name",
    [({"n_directions": 0}, "n_directions"), ({"n_directions": 8.0}, "n_directions"),
     ({"rel_precision": 0.0}, "rel_precision"), ({"rel_precision": -1e-12}, "rel_precision"),
     ({"rel_precision": float("nan")}, "rel_precision"), ({"rel_precision": 1.0}, "rel_precision")],
)
def test_convex_inner_approximation_rejects_bad_options(kw, name):
    # rel_precision=nan used to skip the bisection (the hull of the centre and a few boundary
    # points); rel_precision <= 0 made the bisection loop for ever
    with pytest.raises(ParameterError, match=f"convex_inner_approximation: {name}"):
        convex_inner_approximation(_disc, BOX, [0.0, 0.0], **kw)


def test_convex_inner_approximation_bisection_ends_with_a_tiny_precision():
    # rel_precision below the float spacing: the bracket stops shrinking, and the loop must end
    t0 = time.perf_counter()
    P = convex_inner_approximation(_disc, BOX, [0.0, 0.0], n_directions=16, rel_precision=1e-300)
    assert time.perf_counter() - t0 < 5.0
    assert P.n_vertices == 16 and all(_disc(v) for v in P.vertices)
    assert abs(P.support([1.0, 0.0]) - 0.8) < 1e-12


def test_validators_directly():
    assert nonneg_float(0, "tol") == 0.0 and isinstance(nonneg_float(1, "tol"), float)
    assert positive_int(np.int32(3), "max_iter") == 3
    assert open_unit(0.5, "contraction") == 0.5
    with pytest.raises(ParameterError, match=r"f: tol must be a finite number > 0, got 0"):
        positive_float(0, "tol", func="f")
    with pytest.raises(ParameterError, match=r"method must be one of \('a', 'b'\), got 'c'"):
        choice("c", "method", ("a", "b"))
    with pytest.raises(ParameterError):
        choice(["a"], "method", ("a", "b"))  # unhashable: not found, no TypeError

    class Custom(ParameterError):
        pass

    with pytest.raises(Custom):
        positive_int(0, "N", error=Custom)
    assert issubclass(ParameterError, ValueError)
