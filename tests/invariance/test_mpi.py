"""Maximal positive invariant sets: hand-derived sets, an independent brute-force route,
exact certificates, the tolerance stop and λ-contraction, diagnostics and errors."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from invsets import (
    AssumptionError,
    DimensionError,
    FiniteDeterminationWarning,
    NonFiniteError,
    Polytope,
    certify_invariance,
    max_positive_invariant,
    mpi_sandwich,
    steady_state_projector,
)

BOX2 = Polytope.box([-1, -1], [1, 1])


def brute_force_mpi(A, X, K, c=None):
    """Independent route: the intersection of the k-step preimages for k = 0..K (no redundancy logic)."""
    n = A.shape[0]
    c = np.zeros(n) if c is None else c
    rows, offs = [X.A], [X.b]
    M, ck = np.eye(n), np.zeros(n)
    for _ in range(K):
        ck = A @ ck + c
        M = A @ M
        rows.append(X.A @ M)
        offs.append(X.b - X.A @ ck)
    return Polytope(np.vstack(rows), np.concatenate(offs))


def test_scalar_contraction_gives_the_constraint_interval():
    # x+ = 0.5 x on |x| <= 1: X itself is invariant (hand derivation), found in one step
    O, info = max_positive_invariant([[0.5]], Polytope.box([-1], [1]), info=True)
    assert info.reason == "finitely determined" and info.iterations == 1
    assert O.equals(Polytope.box([-1], [1]))


def test_rotation_scaled_square_hand_derived():
    # x+ = 0.5 R(90°) x maps the box into the box scaled by 0.5: the MPI set is the box
    A = 0.5 * np.array([[0.0, -1.0], [1.0, 0.0]])
    O = max_positive_invariant(A, BOX2)
    assert O.equals(BOX2)


def test_shear_against_brute_force_and_exact_certificate():
    A = np.array([[0.5, 1.0], [0.0, 0.5]])
    O, info = max_positive_invariant(A, BOX2, info=True)
    assert info.reason == "finitely determined" and info.exactly_invariant
    assert O.equals(brute_force_mpi(A, BOX2, 60), tol=1e-9)
    # hand check: x2 stays in [-1, 1]; x1 row after one step |0.5 x1 + x2| <= 1 is a facet
    assert O.n_facets == 6
    cert = certify_invariance(O, A)
    assert cert.max_violation <= 1e-12
    Oe = max_positive_invariant(A, BOX2, exact=True)
    assert certify_invariance(Oe, A).invariant
    assert Oe.equals(O, tol=1e-9)


def test_affine_dynamics_equilibrium_and_invariance():
    A = np.array([[0.6, 0.2], [-0.1, 0.5]])
    c = np.array([0.1, -0.05])
    O, info = max_positive_invariant(A, BOX2, c, info=True)
    xe = np.linalg.solve(np.eye(2) - A, c)
    assert O.contains(xe)
    assert info.reason == "finitely determined"
    assert O.equals(brute_force_mpi(A, BOX2, 80, c), tol=1e-9)
    V = O.vertices
    assert np.all(O.contains(V @ A.T + c, tol=1e-9))


def test_maximality_points_outside_leave_the_constraints():
    A = np.array([[1.1, 0.4], [-0.6, 0.3]])  # stable: eigenvalues inside the unit circle
    assert np.all(np.abs(np.linalg.eigvals(A)) < 1)
    O, info = max_positive_invariant(A, BOX2, info=True)
    c, _ = O.chebyshev_center()
    rng = np.random.default_rng(7)
    print("seed 7")
    for v in O.vertices:
        for _ in range(3):
            x = c + (1 + 1e-3) * (v - c) + 1e-4 * rng.standard_normal(2)
            if O.contains(x):
                continue
            traj = [x]
            for _ in range(info.iterations):
                traj.append(A @ traj[-1])
            assert not np.all(BOX2.contains(np.array(traj))), "a point outside O stayed in X"


# x2 is conserved and x1 -> 2 x2: x1_k = 0.5^k x1 + 2 (1 - 0.5^k) x2, so the MPI set in the box has
# infinitely many facets |0.5^k x1 + 2 (1 - 0.5^k) x2| <= 1 accumulating at |x2| <= 0.5
CONSERVED = np.array([[0.5, 1.0], [0.0, 1.0]])


def test_conserved_quantity_box_is_invariant_when_it_should_be():
    # with x1+ = 0.5 x1 + 0.5 x2 the box itself is invariant (|x1+| <= 1): finitely determined
    O, info = max_positive_invariant(np.array([[0.5, 0.5], [0.0, 1.0]]), BOX2, info=True)
    assert info.reason == "finitely determined" and O.equals(BOX2)


def test_unit_eigenvalue_tolerance_stop_warns_and_is_outer():
    A = CONSERVED
    with pytest.warns(FiniteDeterminationWarning, match="contraction"):
        O, info = max_positive_invariant(A, BOX2, tol=1e-6, info=True)
    assert info.reason == "tolerance" and info.unit_eigenvalues
    assert 0 < info.max_violation <= 1e-6
    assert certify_invariance(O, A).max_violation <= 2e-6
    # the limit set is {|x2| <= 0.5, ...}: the tolerance set reaches it up to ~tol
    assert abs(O.support([0.0, 1.0]) - 0.5) < 1e-5
    # λ-contraction: finitely determined, exactly invariant (rational computation), inside O
    Oc, ic = max_positive_invariant(A, BOX2, contraction=0.9, exact=True, info=True)
    assert ic.reason == "finitely determined"
    assert certify_invariance(Oc, A).invariant
    assert Oc.issubset(O)


def test_steady_state_projector():
    A = CONSERVED
    Pi = steady_state_projector(A)
    # x_inf = lim A^k x computed by brute force
    x = np.array([0.3, -0.7])
    assert np.allclose(np.linalg.matrix_power(A, 200) @ x, Pi @ x)
    with pytest.raises(AssumptionError, match="strictly inside"):
        steady_state_projector(np.array([[1.0, 0.0], [0.0, -1.0]]))
    with pytest.raises(AssumptionError, match="semisimple"):
        steady_state_projector(np.array([[1.0, 1.0], [0.0, 1.0]]))


def test_exact_mode_refuses_rounded_unit_eigenvalue_and_unstopped_iteration():
    A = CONSERVED
    with pytest.raises(AssumptionError, match="contraction"):
        max_positive_invariant(A, BOX2, exact=True)
    Ar = A.copy()
    Ar[1, 1] = 1.0 + 2.0 ** -52  # a rounding of 1
    with pytest.raises(AssumptionError, match="Fraction"):
        max_positive_invariant(Ar, BOX2, exact=True, contraction=0.9)


def test_max_iter_is_a_hard_bound_with_warning():
    A = CONSERVED
    with pytest.warns(FiniteDeterminationWarning, match="no convergence"):
        O, info = max_positive_invariant(A, BOX2, tol=1e-12, max_iter=3, info=True)
    assert info.reason == "max_iter" and info.iterations == 3 and not info.converged


def test_empty_result_is_a_status():
    # the equilibrium (5, 0) of x+ = 0.5 x + (2.5, 0) lies outside X: every point eventually leaves
    O, info = max_positive_invariant(np.eye(2) * 0.5, BOX2, c=[2.5, 0.0], info=True, warn=False)
    assert info.reason == "empty" and O.is_empty


def test_sandwich_brackets_the_mpi_set():
    A = CONSERVED
    sw = mpi_sandwich(A, BOX2, contraction=0.95)
    assert sw.inner_certificate.invariant
    assert sw.inner.issubset(sw.outer)
    # the Hausdorff bound is attained by some vertex of outer, and is small but not zero
    assert 0.0 < sw.hausdorff < 0.2
    far = max(min(np.linalg.norm(v - w) for w in sw.inner.vertices) for v in sw.outer.vertices)
    assert sw.hausdorff <= far + 1e-9


@pytest.mark.parametrize(
    "args, err",
    [
        (([[1.0, 0.0]], BOX2), DimensionError),
        ((np.eye(3), BOX2), DimensionError),
        (([[np.nan, 0], [0, 0.5]], BOX2), NonFiniteError),
        ((np.eye(2) * 0.5, BOX2, [1.0]), DimensionError),
    ],
)
def test_bad_input(args, err):
    with pytest.raises(err):
        max_positive_invariant(*args)


def test_bad_contraction_and_max_iter():
    with pytest.raises(ValueError, match="contraction"):
        max_positive_invariant(np.eye(2) * 0.5, BOX2, contraction=1.0)
    with pytest.raises(ValueError, match="max_iter"):
        max_positive_invariant(np.eye(2) * 0.5, BOX2, max_iter=0)
    with pytest.raises(AssumptionError, match="linear dynamics"):
        max_positive_invariant(np.eye(2) * 0.5, BOX2, c=[0.1, 0], contraction=0.9)


def test_no_warning_when_finitely_determined():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        max_positive_invariant(np.array([[0.5, 1.0], [0.0, 0.5]]), BOX2)
