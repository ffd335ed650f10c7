"""Units, huge references, threads, pickling and the provenance of the default terminal sets."""

from __future__ import annotations

import copy
import pickle
import threading
import warnings

import numpy as np
import pytest

from invsets import FiniteDeterminationWarning, Polytope, SlidingDesign, examples
from rhsc_linear import SolverSettings, TrackingMPC, TrackingRHSC, simulate

R_SEQ = np.concatenate([np.full(20, 0.5), np.full(20, -0.5)])


def _controllers(s, backend="clarabel"):
    """(4.23), (4.22), (2.27) for the SISO example with the input in units 1/s (u_new = s u)."""
    ex = examples.siso()
    B = ex.B / s
    U = Polytope.box([-s], [s])
    d = SlidingDesign(ex.A, B, ex.C, ex.alphas)
    st = SolverSettings(backend=backend)
    return B, {
        "reduced": TrackingRHSC(d, ex.X, U, 5, settings=st),
        "augmented": TrackingRHSC(d, ex.X, U, 5, "augmented", settings=st),
        "mpc": TrackingMPC(
            ex.A, B, ex.C, ex.X, U, 5, np.eye(2), np.eye(1) / s**2, 100.0, settings=st
        ),
    }


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_input_units_do_not_change_the_closed_loop(backend):
    # u = s ũ maps the scaled problems exactly onto the unscaled ones, so the closed loops agree up
    # to the solvers' tolerances (1e-8) amplified by the conditioning of the QP: 1e-6 (the
    # acceptance threshold check_tol) is ample; before the variables were scaled the loops differed
    # by 1e-2..0.4 while every step reported "optimal"
    ex = examples.siso()
    _, base = _controllers(1.0, backend)
    ref = {k: simulate(c, (ex.A, ex.B), [0, 0], R_SEQ) for k, c in base.items()}
    for s in (1e-4, 1e4):
        B, ctrls = _controllers(s, backend)
        for k, c in ctrls.items():
            cl = simulate(c, (ex.A, B), [0, 0], R_SEQ)
            assert cl.all_optimal, (s, k)
            np.testing.assert_allclose(cl.x, ref[k].x, atol=1e-6, err_msg=f"{k} s={s}")
            np.testing.assert_allclose(cl.u / s, ref[k].u, atol=1e-6, err_msg=f"{k} s={s}")


def test_scaled_input_first_step_is_optimal():
    ex = examples.siso()
    s = 1e4
    d = SlidingDesign(ex.A, ex.B / s, ex.C, ex.alphas)
    res = TrackingRHSC(d, ex.X, Polytope.box([-s], [s]), 5).step([0, 0], 0.5)
    assert res.optimal and res.cost < 1e-8
    assert res.u[0] / s == pytest.approx(4 / 7, abs=1e-7)


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_far_reference_is_solved(backend):
    # the artificial reference keeps the QP feasible for any r; a reference of 1e6 was reported
    # PrimalInfeasible because of the size of the data
    _, ctrls = _controllers(1.0, backend)
    for k, c in ctrls.items():
        near = c.step([0.0, 0.0], 10.0)
        for r in (1e6, -1e6, 1e12):
            res = c.step([0.0, 0.0], r)
            assert res.optimal, (k, r, res.status)
            np.testing.assert_allclose(res.u, c.step([0.0, 0.0], np.sign(r) * 10.0).u, atol=1e-6)
        assert near.optimal
    res = ctrls["reduced"].step([0.0, 0.0], 1e6)
    assert res.cost == pytest.approx(0.4 * (1e6 - res.r_tilde[0]), rel=1e-7)  # with the given r


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_step_from_several_threads(backend):
    _, ctrls = _controllers(1.0, backend)
    c = ctrls["reduced"]
    xs = [np.array([0.1 * i, -0.05 * i]) for i in range(6)]
    ref = [c.step(x, 0.3).u.copy() for x in xs]
    errors, wrong = [], []

    def work():
        for _ in range(8):
            for x, u in zip(xs, ref):
                try:
                    res = c.step(x, 0.3)
                except Exception as exc:  # noqa: BLE001 - collected for the assertion
                    errors.append(repr(exc))
                    continue
                if not np.allclose(res.u, u, atol=1e-7):
                    wrong.append(res.status)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and wrong == []


@pytest.mark.parametrize("kind", ["reduced", "augmented", "mpc"])
def test_pickle_and_deepcopy(kind):
    _, ctrls = _controllers(1.0)
    c = ctrls[kind]
    c.cvxpy_problem  # noqa: B018 - a cached cvxpy model is dropped, not pickled
    want = c.step([0.1, 0.0], 0.5).u
    for c2 in (pickle.loads(pickle.dumps(c)), copy.deepcopy(c)):
        np.testing.assert_allclose(c2.step([0.1, 0.0], 0.5).u, want, atol=1e-10)
        assert c2.with_settings(max_iter=1).step([0.1, 0.0], 0.5).fallback
        with pytest.raises(AttributeError):
            c2.N = 3


def test_terminal_set_stopped_by_max_iter_is_reported():
    ex = examples.siso()
    d = SlidingDesign.from_poles(ex.A, ex.B, ex.C, [0.999])
    with pytest.warns(FiniteDeterminationWarning, match="max_iter"):
        c = TrackingRHSC(d, ex.X, ex.U, 5)
    assert c.terminal_set_info.reason == "max_iter" and not c.terminal_set_info.converged
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c_ok = TrackingRHSC(ex.design, ex.X, ex.U, 5)
        c_given = TrackingRHSC(ex.design, ex.X, ex.U, 5, terminal_set=c_ok.terminal_set)
    assert c_ok.terminal_set_info.reason in ("tolerance", "finitely determined")
    assert c_given.terminal_set_info is None
    assert c_ok.with_settings(max_iter=50).terminal_set_info is c_ok.terminal_set_info
