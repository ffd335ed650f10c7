"""Pre-sets, N-step controllable sets and the maximal control invariant set."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import (
    DimensionError,
    Polytope,
    max_control_invariant,
    n_step_controllable_set,
    one_step_controllable_set,
    pre_set,
)

A = np.array([[1.0, 1.0], [0.0, 1.0]])  # double integrator
B = np.array([[0.0], [1.0]])
X = Polytope.box([-5, -5], [5, 5])
U = Polytope.box([-1], [1])


def test_pre_set_hand_derived():
    # Pre(box 1) with |u| <= 0.5: {|x1 + x2| <= 1, |x2| <= 1.5} (eliminate u by hand)
    P = pre_set(A, B, Polytope.box([-1, -1], [1, 1]), U=Polytope.box([-0.5], [0.5]))
    ref = Polytope([[1, 1], [-1, -1], [0, 1], [0, -1]], [1, 1, 1.5, 1.5])
    assert P.equals(ref)
    # the vertex route and Fourier-Motzkin agree
    assert P.equals(pre_set(A, B, Polytope.box([-1, -1], [1, 1]), U=Polytope.box([-0.5], [0.5]),
                            method="vertex"))


def test_pre_set_autonomous_is_a_preimage():
    T = Polytope.box([-1, -1], [1, 1])
    assert pre_set(0.5 * np.eye(2), None, T).equals(Polytope.box([-2, -2], [2, 2]))


def test_one_step_set_by_sampling():
    T = Polytope.box([-1, -1], [1, 1])
    K1 = one_step_controllable_set(A, B, T, X, U)
    rng = np.random.default_rng(3)
    print("seed 3")
    pts = rng.uniform(-5, 5, size=(400, 2))
    inside = K1.contains(pts)
    us = np.linspace(-1, 1, 2001)
    for x, flag in zip(pts, inside):
        reach = np.any(T.contains((A @ x)[None, :] + us[:, None] * B.T, tol=1e-6))
        if flag:
            assert reach
        elif not K1.contains(x, tol=1e-3):  # clearly outside: no grid input works
            assert not reach


def test_n_step_sets_grow_and_contain_target():
    # the origin is a control invariant target (u = 0 keeps it there), so K_N is nested
    T = Polytope.from_vertices([[0.0, 0.0]])
    K = [n_step_controllable_set(A, B, T, X, U, N) for N in range(4)]
    assert K[0].equals(T) and K[0].dim == 0
    # K_1 of the origin: x1 + x2 = 0 and |x2| <= 1 (hand derivation: A x + B u = 0)
    assert K[1].equals(Polytope([[0, 1], [0, -1]], [1, 1], [[1, 1]], [0]))
    for a, b in zip(K, K[1:]):
        assert a.issubset(b)
    assert K[3].volume() > K[1].volume()
    with pytest.raises(ValueError):
        n_step_controllable_set(A, B, T, X, U, -1)


def test_max_control_invariant_is_control_invariant_and_maximal():
    C, info = max_control_invariant(A, B, X, U, info=True)
    assert info.converged and info.margin >= -1e-6
    assert C.issubset(pre_set(A, B, C, U=U), tol=1e-6)
    # maximal: it contains every control invariant set we can name, e.g. the origin's
    # 10-step controllable set intersected with itself under the iteration
    K = n_step_controllable_set(A, B, Polytope.box([-1e-3, -1e-3], [1e-3, 1e-3]), X, U, 8)
    assert K.issubset(C, tol=1e-6)
    # a state with velocity 5 at position 5 cannot be stopped before leaving X
    assert not C.contains([5.0, 5.0])


def test_errors():
    with pytest.raises(DimensionError):
        pre_set(A, B, Polytope.box([-1], [1]), U=U)
    with pytest.raises(DimensionError):
        pre_set(A, B, X, U=None)
