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


# -- diagnostics: eigenvalue wording, non-positive defects, the determinedness index (audit) ----

STRIP = Polytope([[1.0, 0.0], [-1.0, 0.0]], [1.0, 1.0])  # |x1| <= 1, unbounded along x2
UNSTABLE = np.diag([0.5, 2.0])


def _run(A, X, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        O, info = max_positive_invariant(A, X, info=True, **kw)
    msgs = [str(w.message) for w in caught if issubclass(w.category, FiniteDeterminationWarning)]
    return O, info, msgs


def test_invariant_strip_along_an_unstable_direction_is_an_exact_stop():
    # x1+ = 0.5 x1 keeps |x1| <= 1: the strip is exactly invariant, and the one candidate row
    # (0.5 x1 <= 1, i.e. x1 <= 2) is redundant by a margin of 1.  This was reported as a
    # "tolerance" stop "invariant only up to about -1", with 2 listed as "of modulus 1".
    O, info, msgs = _run(UNSTABLE, STRIP)
    assert O.equals(STRIP)
    assert info.reason == "finitely determined" and info.exactly_invariant and not msgs
    assert info.max_violation == pytest.approx(-1.0)
    assert info.unit_eigenvalues == () and info.unstable_eigenvalues == (2 + 0j,)
    assert certify_invariance(STRIP, UNSTABLE).invariant


def test_unstable_eigenvalues_are_not_called_modulus_one():
    # on the box the x2-constraints shrink like 2^-k: a tolerance stop with a positive defect
    O, info, msgs = _run(UNSTABLE, BOX2)
    assert info.reason == "tolerance" and 0 < info.max_violation <= 1e-6
    assert info.unit_eigenvalues == () and info.unstable_eigenvalues == (2 + 0j,)
    (msg,) = msgs
    assert "modulus > 1 (2)" in msg and "modulus 1 (" not in msg
    assert "Pass contraction" not in msg and "contraction= does not apply" in msg
    assert abs(O.support([0.0, 1.0])) <= 2e-6 and O.support([1.0, 0.0]) == pytest.approx(1.0)
    # both kinds: each under its own wording
    _, info2, (msg2,) = _run(np.diag([1.0, 2.0]), BOX2)
    assert info2.unit_eigenvalues == (1 + 0j,) and info2.unstable_eigenvalues == (2 + 0j,)
    assert "modulus 1 (1) and of modulus > 1 (2)" in msg2
    with pytest.raises(AssumptionError, match=r"modulus > 1 \(2\); use the floating-point iteration"):
        max_positive_invariant(UNSTABLE, BOX2, exact=True)


def test_complex_unit_eigenvalues_are_printed_as_complex_and_get_no_contraction_advice():
    t = 0.2
    R = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    _, info, (msg,) = _run(R, BOX2, max_iter=20)
    assert len(info.unit_eigenvalues) == 2 and info.unstable_eigenvalues == ()
    assert f"modulus 1 ({np.cos(t):.6g}±{np.sin(t):.6g}j)" in msg  # was "(0.980067, 0.980067)"
    assert "Pass contraction" not in msg  # steady_state_projector refuses rotations
    with pytest.raises(AssumptionError):
        max_positive_invariant(R, BOX2, contraction=0.9)


def test_a_non_positive_defect_is_never_printed_as_an_invariance_bound():
    # x+ = diag(1, 1, 1, 1, 1, 0) x on the box with x6 <= 0: every candidate row of x1..x5 equals
    # its predecessor (cut exactly 0), and the row x6 <= 0 maps to the constant row 0 <= 0, which
    # leaves the exactness check to the vertices, not computed beyond 4 states: a tolerance stop
    # -- with a defect of 0, not "up to about 0"
    A = np.diag([1.0, 1, 1, 1, 1, 0])
    O, info, (msg,) = _run(A, Polytope.box([-1] * 6, [1, 1, 1, 1, 1, 0]))
    assert info.reason == "tolerance" and info.max_violation <= 0
    assert "invariant only up to about" not in msg
    assert "no row dropped as redundant cutting the set (largest cut 0 <= 0)" in msg
    assert "modulus 1 (1, 1, 1, 1, ...)" in msg


def test_an_invariant_box_is_an_exact_stop_in_any_dimension():
    # A = I in R^5 (and a rotation-free block with a unit eigenvalue in R^6): the box is invariant
    # itself; the rows dropped with cut 0 are proved to hold by one LP each (no vertices needed)
    for A, n in ((np.eye(5), 5), (np.diag([1.0, 0.5, -0.3, 0.9, 0.2, 1.0]), 6)):
        O, info, msgs = _run(A, Polytope.box([-1] * n, [1] * n))
        assert info.reason == "finitely determined" and not msgs
        assert O.equals(Polytope.box([-1] * n, [1] * n))


@pytest.mark.parametrize(
    "A, t_star",
    [
        (0.5 * np.eye(2), 0),  # the box itself is invariant: O_0 = O_1
        # x+ = (0.5 x1 + x2, 0.5 x2): step 1 adds |0.5 x1 + x2| <= 1 (it cuts (1, 1)); at step 2
        # max of 0.25 x1 + x2 over O_1 is 0.75 < 1 (at (1, 0.5) and (-1, 1)): O_1 = O_2
        (np.array([[0.5, 1.0], [0.0, 0.5]]), 1),
    ],
)
def test_determinedness_index_by_hand_and_by_brute_force(A, t_star):
    O, info = max_positive_invariant(A, BOX2, info=True)
    assert info.reason == "finitely determined"
    assert info.determinedness_index == t_star and info.iterations == t_star + 1
    # brute force: t* is the first t with O_t = O_{t+1}
    assert brute_force_mpi(A, BOX2, t_star).equals(brute_force_mpi(A, BOX2, t_star + 1))
    assert t_star == 0 or not brute_force_mpi(A, BOX2, t_star - 1).equals(brute_force_mpi(A, BOX2, t_star))
    assert O.equals(brute_force_mpi(A, BOX2, t_star))
    # exact arithmetic counts the same way
    _, einf = max_positive_invariant(A, BOX2, exact=True, info=True)
    assert einf.determinedness_index == t_star
    # no index without an exact stop
    _, tinf = max_positive_invariant(CONSERVED, BOX2, info=True, warn=False)
    assert tinf.reason == "tolerance" and tinf.determinedness_index is None


def test_control_invariant_determinedness_index():
    from invsets import max_control_invariant

    # with |u| <= 1 the box |x| <= 1 of x+ = x + u is control invariant (u = 0): C_0 is C_inf
    C, info = max_control_invariant(np.eye(1), np.eye(1), Polytope.box([-1], [1]), Polytope.box([-1], [1]),
                                    info=True)
    assert info.reason == "finitely determined" and info.iterations == 1 and info.determinedness_index == 0


def test_certificate_of_unbounded_sets_is_consistent():
    # invariant strip: verdict and worst violation agree (a vertex (1, 0) maps to (0.5, 0))
    cert = certify_invariance(STRIP, UNSTABLE)
    assert cert.invariant and cert.max_violation == pytest.approx(-0.5) and cert.exact_violation < 0
    # x1+ = 0.5 x1 + x2 is unbounded on the strip: the line along x2 leaves it.  This used to say
    # invariant=False with max_violation=-0.5 ("inside"); the violation is unbounded
    cert = certify_invariance(STRIP, np.array([[0.5, 1.0], [0.0, 2.0]]))
    assert not cert.invariant and cert.max_violation == np.inf and cert.exact_violation is None
    # a ray leaving the recession cone: the half-plane x1 <= 1 under x -> -x
    half = Polytope([[1.0, 0.0]], [1.0])
    cert = certify_invariance(half, -np.eye(2))
    assert not cert.invariant and cert.max_violation == np.inf
    cert = certify_invariance(half, 0.5 * np.eye(2))
    assert cert.invariant and cert.max_violation <= 0
