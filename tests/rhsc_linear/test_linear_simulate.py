"""Closed-loop simulator of algorithm 4 (rhsc_linear/simulate.py); property test of theorem 4.1."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from invsets.errors import DimensionError, NonFiniteError
from rhsc_linear import ClosedLoopResult, simulate


def test_shapes_and_alignment(siso, siso_reduced):
    r = np.linspace(-0.5, 0.5, 12)
    cl = simulate(siso_reduced, (siso.A, siso.B), [0.1, 0.0], r)
    assert isinstance(cl, ClosedLoopResult)
    assert (cl.x.shape, cl.u.shape, cl.y.shape, cl.r.shape, cl.steps) == (
        (13, 2),
        (12, 1),
        (12, 1),
        (12, 1),
        12,
    )
    np.testing.assert_allclose(cl.y, cl.x[:-1] @ siso.C.T)
    np.testing.assert_allclose(cl.x[1:], cl.x[:-1] @ siso.A.T + cl.u @ siso.B.T)  # nominal plant
    assert [res.reference[0] for res in cl.results] == pytest.approx(list(r))
    np.testing.assert_allclose(cl.u[:, 0], [res.u[0] for res in cl.results])
    assert len(cl.statuses) == 12 and cl.solve_times.shape == (12,)
    with pytest.raises(ValueError):
        cl.x[0, 0] = 3.0


def test_disturbance_and_noise_arrays(siso, siso_reduced):
    steps = 15
    w = np.tile([0.01, -0.01], (steps, 1))
    v = np.tile([0.0, 0.002], (steps, 1))
    cl = simulate(siso_reduced, (siso.A, siso.B), [0.0, 0.0], np.full(steps, 0.3), disturbance=w, noise=v
    )
    np.testing.assert_allclose(cl.x[1:], cl.x[:-1] @ siso.A.T + cl.u @ siso.B.T + w, atol=1e-15)
    for k, res in enumerate(cl.results):
        np.testing.assert_allclose(
            res.x_pred[0], cl.x[k] + v[k]
        )  # the controller sees the measurement
    np.testing.assert_array_equal(cl.w, w)
    np.testing.assert_array_equal(cl.v, v)


def test_random_disturbance_is_bounded_and_reproducible(siso, siso_reduced):
    seed = 20170512
    print("seed", seed)
    a = simulate(siso_reduced, (siso.A, siso.B),
        [0.0, 0.0],
        np.full(20, 0.4),
        disturbance=np.random.default_rng(seed),
        disturbance_scale=[0.01, 0.02],
        noise=np.random.default_rng(seed + 1),
        noise_scale=0.001,
    )
    b = simulate(siso_reduced, (siso.A, siso.B),
        [0.0, 0.0],
        np.full(20, 0.4),
        disturbance=np.random.default_rng(seed),
        disturbance_scale=[0.01, 0.02],
        noise=np.random.default_rng(seed + 1),
        noise_scale=0.001,
    )
    np.testing.assert_array_equal(a.x, b.x)
    assert np.all(np.abs(a.w) <= [0.01, 0.02]) and np.any(a.w != 0)
    assert np.all(np.abs(a.v) <= 0.001)
    # small disturbances: the loop stays feasible and close to the reference
    assert a.constraint_violation(siso.X, siso.U) <= 1e-6
    assert abs(a.y[-1, 0] - 0.4) < 0.1


def test_large_noise_never_crashes(siso, siso_reduced):
    # measurements far outside 𝒳 make the QP infeasible: statuses, fallbacks, inputs still in 𝒰
    seed = 3
    print("seed", seed)
    cl = simulate(siso_reduced, (siso.A, siso.B),
        [0.0, 0.0],
        np.full(40, 0.5),
        noise=np.random.default_rng(seed),
        noise_scale=1.5,
    )
    assert cl.n_fallbacks > 0
    assert {"Solved", "PrimalInfeasible"} >= {res.solver_status for res in cl.results}
    assert {"optimal", "infeasible"} >= set(cl.statuses)
    assert all(res.fallback == (not res.optimal) for res in cl.results)
    assert np.all(np.abs(cl.u) <= 1 + 1e-6)


def test_mimo_and_mpc_run(mimo, mimo_mpc):
    cl = simulate(mimo_mpc, (mimo.A, mimo.B), [0.0, 0.0, 0.0], np.tile([0.4, -0.5], (30, 1)))
    assert cl.all_optimal and cl.y.shape == (30, 2)
    np.testing.assert_allclose(cl.y[-1], [0.4, -0.5], atol=1e-6)


def test_bad_arguments(siso, siso_reduced):
    A, B, c = siso.A, siso.B, siso_reduced
    with pytest.raises(DimensionError):
        simulate(c, (A, B), [0.0, 0.0], np.zeros((10, 2)))
    with pytest.raises(DimensionError):
        simulate(c, (A, B), [0.0, 0.0], np.zeros(0))
    with pytest.raises(DimensionError):
        simulate(c, np.eye(3), B, [0.0, 0.0], np.zeros(5))
    with pytest.raises(DimensionError):
        simulate(c, A, np.ones((3, 1)), [0.0, 0.0], np.zeros(5))
    with pytest.raises(NonFiniteError):
        simulate(c, (A, B), [np.nan, 0.0], np.zeros(5))
    with pytest.raises(NonFiniteError):
        simulate(c, (A, B), [0.0, 0.0], [0.0, np.inf])
    with pytest.raises(DimensionError):
        simulate(c, (A, B), [0.0, 0.0], np.zeros(5), disturbance=np.zeros((4, 2)))
    with pytest.raises(TypeError, match="disturbance_scale"):
        simulate(c, (A, B), [0.0, 0.0], np.zeros(5), disturbance=np.random.default_rng(0))
    with pytest.raises(ValueError):
        simulate(c, (A, B), [0.0, 0.0], np.zeros(5), noise=np.random.default_rng(0), noise_scale=-1.0)
    with pytest.raises(DimensionError):
        simulate(c, (A, B), [0.0, 0.0], [["a"], ["b"]])


# -- property test of theorem 4.1: persistent feasibility for ANY piecewise constant reference -----
@settings(max_examples=25, deadline=None, print_blob=True)
@given(
    st.lists(st.tuples(st.floats(-2.0, 2.0), st.integers(1, 12)), min_size=1, max_size=5),
    st.floats(0.0, 1.0),
    st.integers(0, 2**32 - 1),
)
def test_persistently_feasible_for_any_reference(siso, siso_reduced, segments, scale, seed):
    # the initial state is a random point of 𝒮̄ (feasible for (4.23)); the reference may be
    # infeasible
    rng = np.random.default_rng(seed)
    V = np.asarray(siso_reduced.terminal_set.vertices)
    x0 = scale * (rng.dirichlet(np.ones(len(V))) @ V)
    r = np.concatenate([np.full(k, v) for v, k in segments])
    cl = simulate(siso_reduced, (siso.A, siso.B), x0, r)
    assert cl.all_optimal, cl.statuses
    assert cl.constraint_violation(siso.X, siso.U) <= 1e-6
    assert all(siso_reduced.terminal_set.contains(res.x_pred[-1], tol=1e-6) for res in cl.results)
