"""The condensed QP and the DAQP back end (rhsc_linear/condensed.py).

Independent routes: the condensed data against the sparse ParametricQP (same cost, same
constraints at any point), the DAQP back end against the Clarabel back end (inputs within
1e-6 on random feasible states and piecewise references, closed loops with the same
statuses), hand-solved QPs for the exit flags.
"""

import copy
import pickle

import numpy as np
import pytest

from rhsc_core import status as ST
from rhsc_linear import SolverSettings, TrackingMPC, TrackingRHSC, simulate
from rhsc_linear.condensed import (
    CondensedQP,
    DaqpQP,
    status_from_daqp,
    status_from_raw,
)
from rhsc_linear.qp import QPAssembler


def _feasible_states(ctrl, k, rng, refs):
    """``k`` (state, reference) pairs: states drawn in the box of 𝒳, kept when the Clarabel
    back end solves the QP (the feasible set of the controller), references from ``refs``."""
    lo = np.array([-ctrl.X.support(-e) for e in np.eye(ctrl.n)])
    hi = np.array([ctrl.X.support(e) for e in np.eye(ctrl.n)])
    out = []
    for _ in range(200 * k):
        x = rng.uniform(lo, hi)
        r = refs[rng.integers(len(refs))]
        res = ctrl.step(x, r)
        if res.optimal:
            out.append((x, r, res.u))
        if len(out) == k:
            return out
    raise AssertionError("too few feasible states")


def test_condensed_data_equal_the_sparse_qp(siso_reduced):
    qp, cqp = siso_reduced._qp, siso_reduced.condensed_qp
    rng = np.random.default_rng(3)
    P = qp.P.toarray()
    P = P + P.T - np.diag(np.diag(P))
    A = qp.A.toarray()
    for _ in range(20):
        v, p = rng.normal(size=cqp.nv), rng.normal(size=cqp.n_param)
        z = cqp.z(v, p)
        # the dynamics rows hold exactly, the cost is the sparse QP's
        np.testing.assert_allclose(A[: qp.n_eq] @ z, qp.b(p)[: qp.n_eq], atol=1e-12)
        assert cqp.cost(v, p) == pytest.approx(0.5 * z @ P @ z + qp.q(p) @ z, rel=1e-10, abs=1e-10)
        # the inequality rows: same sign of every residual (G rows are scaled by positive numbers)
        slack_sparse = qp.b(p)[qp.n_eq :] - A[qp.n_eq :] @ z
        slack_dense = np.concatenate([cqp.w0 + cqp.E @ p - cqp.G @ v, cqp.d0 + cqp.Dp @ p])
        assert sorted(np.sign(np.round(slack_sparse, 12))) == sorted(
            np.sign(np.round(slack_dense, 12))
        )
    # v = [u; t]: N m inputs and m norm variables; the Hessian is singular (t is linear)
    assert cqp.nv == siso_reduced.N * siso_reduced.m + siso_reduced.m
    assert cqp.singular
    assert np.abs(cqp.G).max(axis=1) == pytest.approx(1.0)


def test_condense_rejects_wrong_blocks():
    qa = QPAssembler([("x", 2), ("u", 1)], 1)
    qa.add_rows("eq", [("x", [[1.0, 0.0]]), ("u", [[1.0]])])  # one equality for two states
    qa.add_squares([("u", [[1.0]])])
    with pytest.raises(ValueError, match="equality rows"):
        CondensedQP.from_qp(qa.build(), "x")


def test_exit_flags():
    assert [status_from_daqp(f) for f in (1, 2, 4, -1, -2, -3, -4, -5, -6, -7, 99)] == [
        ST.OPTIMAL,
        ST.SUBOPTIMAL,
        ST.SUBOPTIMAL,
        ST.INFEASIBLE,
        ST.SOLVER_FAILURE,
        ST.SOLVER_FAILURE,
        ST.ITERATION_LIMIT,
        ST.SOLVER_FAILURE,
        ST.SOLVER_FAILURE,
        ST.TIME_LIMIT,
        ST.SOLVER_FAILURE,
    ]
    assert status_from_raw("garbage") == ST.SOLVER_FAILURE


def _hand_qp():
    # min (u - p)^2 + 0 * w  s.t.  u <= 1, x1 = u (a state to eliminate), x1 >= -2  (hand: u = clip)
    qa = QPAssembler([("x", 1), ("u", 1)], 1)
    qa.add_rows("eq", [("x", [[1.0]]), ("u", [[-1.0]])])
    qa.add_squares([("u", [[1.0]])], E=[[1.0]])
    qa.add_rows("ineq", [("u", [[1.0]])], e=[1.0])
    qa.add_rows("ineq", [("x", [[-1.0]])], e=[2.0])
    return qa.build()


@pytest.mark.parametrize("p, u", [(0.3, 0.3), (5.0, 1.0), (-7.0, -2.0)])
def test_daqp_hand_solutions(p, u):
    solver = DaqpQP(CondensedQP.from_qp(_hand_qp(), "x"), SolverSettings())
    z, raw, iters, stime, wall = solver.solve(np.array([p]))
    assert status_from_raw(raw) == ST.OPTIMAL
    np.testing.assert_allclose(z, [u, u], atol=1e-12)


def test_daqp_infeasible_and_data_rows():
    qa = QPAssembler([("x", 1), ("u", 1)], 1)
    qa.add_rows("eq", [("x", [[1.0]])], E=[[1.0]])  # x1 = p: a state the input cannot move
    qa.add_squares([("u", [[1.0]])])
    qa.add_rows("ineq", [("x", [[1.0]])], e=[1.0])  # x1 <= 1: a row on the data only
    qa.add_rows("ineq", [("u", [[1.0]])], e=[-1.0])
    qa.add_rows("ineq", [("u", [[-1.0]])], e=[3.0])  # -3 <= u <= -1
    cqp = CondensedQP.from_qp(qa.build(), "x")
    assert cqp.d0.size == 1 and cqp.data_feasible([0.5]) and not cqp.data_feasible([2.0])
    solver = DaqpQP(cqp, SolverSettings())
    z, raw, *_ = solver.solve(np.array([2.0]))
    assert z is None and status_from_raw(raw) == ST.INFEASIBLE
    z, raw, *_ = solver.solve(np.array([0.0]))
    np.testing.assert_allclose(z, [0.0, -1.0], atol=1e-12)
    qa.add_rows("ineq", [("u", [[-1.0]])], e=[-5.0])  # u >= 5 and u <= -1: empty
    z, raw, *_ = DaqpQP(CondensedQP.from_qp(qa.build(), "x"), SolverSettings()).solve([0.0])
    assert z is None and status_from_raw(raw) == ST.INFEASIBLE


def test_daqp_equals_clarabel_on_200_feasible_states(siso, siso_reduced, piecewise):
    """Done-when of issue 15: (4.23) SISO N = 5, inputs within 1e-6 of the Clarabel back end on
    200 random feasible states, references from piecewise signals.

    Measured: at its default tolerances (1e-8) Clarabel's own input is up to 1.4e-6 from the
    optimum on these states (against Clarabel at 1e-12, which DAQP matches to 1e-10), so the
    comparison is made with Clarabel at tolerances 1e-11; against the default Clarabel the
    difference is that error."""
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, 5, terminal_set=siso_reduced.terminal_set)
    tight = ctrl.with_settings(tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11)
    fast = ctrl.with_settings(backend="daqp")
    f = ctrl.compile()
    refs = piecewise((0.5, 3), (-0.5, 3), (0.0, 2), (0.9, 2), (2.0, 1))
    rng = np.random.default_rng(15)
    pairs = _feasible_states(ctrl, 200, rng, refs)
    u_tight = [tight.step(x, r).u for x, r, _ in pairs]
    du_step = max(float(np.abs(fast.step(x, r).u - u).max()) for (x, r, _), u in zip(pairs, u_tight))
    du_fast = max(float(np.abs(f(x, r) - u).max()) for (x, r, _), u in zip(pairs, u_tight))
    assert du_step < 1e-8 and du_fast < 1e-8
    du_default = max(float(np.abs(fast.step(x, r).u - u).max()) for x, r, u in pairs)
    assert du_default < 5e-6
    assert f.n_fallbacks == 0
    # every result of the back end is optimal and reports DAQP's word
    res = fast.step(*pairs[0][:2])
    assert res.optimal and res.solver_status == "DAQP 1 (optimal)" and res.iterations >= 0


def test_closed_loops_identical_in_status(siso, siso_reduced, piecewise):
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, 5, terminal_set=siso_reduced.terminal_set)
    fast = ctrl.with_settings(backend="daqp")
    r = piecewise((0.5, 12), (-0.5, 12), (1.5, 12))  # 1.5 is not a feasible steady output
    rng = np.random.default_rng(7)
    for x0, _, _ in _feasible_states(ctrl, 5, rng, r):
        a = simulate(ctrl, (siso.A, siso.B), x0, r)
        b = simulate(fast, (siso.A, siso.B), x0, r)
        assert a.statuses == b.statuses and a.all_optimal
        np.testing.assert_allclose(b.u, a.u, atol=1e-6)


@pytest.mark.parametrize("which", ["siso_augmented", "siso_mpc", "mimo_reduced", "mimo_mpc"])
def test_other_controllers(which, request, piecewise):
    ctrl = request.getfixturevalue(which)
    fast = ctrl.with_settings(backend="daqp")
    f = ctrl.compile()
    p = ctrl.p
    refs = [np.full(p, 0.3), np.full(p, -0.4), np.linspace(-0.5, 0.5, p)]
    rng = np.random.default_rng(1)
    for x, r, u in _feasible_states(ctrl, 15, rng, refs):
        res = fast.step(x, r)
        assert res.optimal
        np.testing.assert_allclose(res.u, u, atol=1e-6)
        np.testing.assert_allclose(f(x, r), u, atol=1e-6)
        np.testing.assert_allclose(f.parameter(x, r), ctrl.parameter(x, r), rtol=1e-13, atol=1e-15)


def test_fallback_and_statuses(siso_reduced):
    lim = siso_reduced.with_settings(backend="daqp", max_iter=1)
    res = lim.step([1.0, 0.5], 0.5)
    assert res.status == ST.ITERATION_LIMIT and res.fallback and res.admissible
    # a state from which no plan reaches 𝒮̄: infeasible, the fallback applied (not admissible)
    bad = siso_reduced.with_settings(backend="daqp").step([9.5, -9.5], 0.0)
    ref = siso_reduced.step([9.5, -9.5], 0.0)
    assert bad.status == ref.status == ST.INFEASIBLE and bad.fallback
    np.testing.assert_allclose(bad.u, ref.u, atol=1e-9)  # same fallback plan
    # the lean evaluator falls back to step() and counts it
    f = lim.compile()
    u = f(np.array([1.0, 0.5]), np.array([0.5]))
    np.testing.assert_allclose(u, res.u)
    assert f.n_fallbacks == 1


def test_pickle_and_copy(siso_reduced):
    fast = siso_reduced.with_settings(backend="daqp")
    for clone in (pickle.loads(pickle.dumps(fast)), copy.deepcopy(fast)):
        np.testing.assert_allclose(clone.step([0.5, 0.1], 0.2).u, fast.step([0.5, 0.1], 0.2).u)


def test_compiled_step_survives_pickle_and_copy(siso, siso_reduced, piecewise):
    """The lean evaluator's buffers are views of one array; a pickled or copied evaluator must
    rebuild them (a copied view would no longer feed DAQP: the copy answered with the previous
    call's input).  Reference: the controller's own daqp back end on the same pairs."""
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, 5, terminal_set=siso_reduced.terminal_set)
    fast = ctrl.with_settings(backend="daqp")
    f = ctrl.compile()
    refs = piecewise((0.5, 2), (-0.7, 2))
    pairs = _feasible_states(ctrl, 20, np.random.default_rng(3), refs)
    for clone in (pickle.loads(pickle.dumps(f)), copy.deepcopy(f)):
        for x, r, _ in pairs:
            np.testing.assert_allclose(clone(x, r), fast.step(x, r).u, atol=1e-8)
        assert clone.n_fallbacks == 0
