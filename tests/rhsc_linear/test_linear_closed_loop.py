"""The theory of section 4.3 on the examples of section 4.4, along closed loops of algorithm 4.

* theorem 4.1: every QP feasible (solved to optimality), all constraints met;
* theorem 4.2: y -> r for feasible setpoints, y -> the best feasible setpoint
  (4.28) for infeasible ones (the argmin is computed here by an LP over 𝒴ˢˢ);
* the cost decrease (4.25) for a constant reference;
* section 4.4.1: (4.22) and (4.23) give virtually identical closed loops.

External references: the error dynamics (4.33) ``e_{k+1} = ρ e_k`` with the
thesis' ρ = 0.6 on the sliding surface; hand-derived steady states; an LP
written here with scipy over invsets' 𝒴ˢˢ, checked against the hand value.
"""

import numpy as np
import pytest
from scipy.optimize import linprog

from invsets import steady_state_sets
from rhsc_linear import TrackingRHSC, simulate

TOL = 1e-6


def _check_feasible(cl, ctrl):
    """Theorem 4.1 along a closed loop, checked with invsets' own membership test."""
    assert cl.all_optimal, [r.status for r in cl.results if not r.optimal]
    assert cl.n_fallbacks == 0
    assert cl.constraint_violation(ctrl.X, ctrl.U) <= TOL
    assert all(ctrl.X.contains(x, tol=TOL) for x in cl.x)
    assert all(ctrl.U.contains(u, tol=TOL) for u in cl.u)
    for res in cl.results:
        assert res.max_violation <= TOL
        w = (
            res.x_pred[-1]
            if ctrl.formulation == "reduced"
            else np.concatenate([res.x_pred[-1], res.r_tilde])
        )
        assert ctrl.terminal_set.contains(w, tol=TOL)
        np.testing.assert_allclose(
            res.x_pred[1:], res.x_pred[:-1] @ ctrl.A.T + res.u_pred @ ctrl.B.T, atol=1e-8
        )


@pytest.fixture(scope="module")
def siso_loops(siso, siso_reduced, siso_augmented):
    # the reference of figure 4.3 (values of figures 4.1, 4.2): 0.5, -0.5, 0, 25 steps each, from
    # x(0) = 0
    r = np.concatenate([np.full(25, 0.5), np.full(25, -0.5), np.full(25, 0.0)])
    return r, {
        c.formulation: simulate(c, (siso.A, siso.B), [0.0, 0.0], r)
        for c in (siso_reduced, siso_augmented)
    }


def test_siso_persistently_feasible(siso_loops, siso_reduced, siso_augmented):
    _, loops = siso_loops
    _check_feasible(loops["reduced"], siso_reduced)
    _check_feasible(loops["augmented"], siso_augmented)
    assert loops["reduced"].steps == 75


def test_siso_formulations_virtually_identical(siso_loops):
    # section 4.4.1: "the results from both control algorithms are virtually identical"
    _, loops = siso_loops
    assert np.max(np.abs(loops["reduced"].y - loops["augmented"].y)) < 1e-6
    assert np.max(np.abs(loops["reduced"].u - loops["augmented"].u)) < 1e-5
    assert np.max(np.abs(loops["reduced"].r_tilde - loops["augmented"].r_tilde)) < 1e-5


def test_siso_input_saturates_at_the_big_jump(siso_loops):
    # the jump 0.5 -> -0.5 at k = 25 needs the full input range: u(26) = +1 (bound of (4.32)),
    # figure 4.4
    _, loops = siso_loops
    u = loops["reduced"].u[:, 0]
    assert u[26] == pytest.approx(1.0, abs=1e-6)
    assert np.max(np.abs(u)) <= 1.0 + TOL


@pytest.mark.parametrize("formulation", ["reduced", "augmented"])
def test_siso_converges_to_every_feasible_setpoint_at_rate_rho(
    siso, siso_reduced, siso_augmented, formulation, piecewise
):
    ctrl = siso_reduced if formulation == "reduced" else siso_augmented
    setpoints = (0.5, -0.5, 0.0, 0.9, -0.9)
    r = piecewise(*[(v, 60) for v in setpoints])
    cl = simulate(ctrl, (siso.A, siso.B), [0.0, 0.0], r)
    _check_feasible(cl, ctrl)
    rho = 0.6
    for j, v in enumerate(setpoints):
        e = cl.y[60 * j : 60 * (j + 1), 0] - v
        assert abs(e[-1]) < 1e-7, (v, e[-1])
        # on the sliding surface the error obeys (4.33) with s = 0: e_{k+1} = ρ e_k
        tail = np.flatnonzero(np.abs(e) > 1e-5)
        k0, k1 = tail[len(tail) // 2], tail[-1]
        ratios = e[k0 + 1 : k1 + 1] / e[k0:k1]
        np.testing.assert_allclose(ratios, rho, atol=2e-3)


def _cost_decrease(ctrl, A, B, x0, r, steps):
    """Check (4.25) along a closed loop with constant r; return the costs."""
    cl = simulate(ctrl, (A, B), x0, np.tile(np.atleast_1d(r), (steps, 1)))
    assert cl.all_optimal
    fail = ctrl.with_settings(
        max_iter=1
    )  # forces the candidate of the proof: shifted plan + terminal law
    G, H = np.asarray(ctrl.design.G), np.asarray(ctrl.design.H)
    V = cl.cost
    for k in range(steps - 1):
        res = cl.results[k]
        x1 = res.x_pred[1]
        s1 = (
            G @ (x1 - res.x_pred[-1]) if ctrl.formulation == "reduced" else G @ x1 - H @ res.r_tilde
        )
        cand = fail.step(cl.x[k + 1], r, previous=res)
        assert cand.fallback and cand.admissible
        # (4.25): V(x(k+1), r, U°, r~°) = V*(x(k), r) - ||s_{k+1}||² exactly for the candidate ...
        assert cand.cost == pytest.approx(V[k] - float(s1 @ s1), abs=1e-9)
        # ... and V* <= V(candidate)
        assert V[k + 1] <= cand.cost + 1e-7
    return V


def test_cost_decreases_siso(siso, siso_reduced, siso_augmented):
    for ctrl in (siso_reduced, siso_augmented):
        # from the steady state of 0.9 to r = -0.9: the input bounds keep the state off the surface
        V = _cost_decrease(ctrl, siso.A, siso.B, [0.9, 0.54], -0.9, 12)
        assert V[0] > 0.04  # starts off the surface ...
        assert np.all(np.diff(V) <= 1e-7)  # ... and decreases monotonically
        assert V[-1] < 1e-8


def test_cost_decreases_mimo_with_infeasible_reference(mimo, mimo_reduced):
    # with an infeasible constant reference V* decreases to the minimal offset cost, not to 0
    V = _cost_decrease(mimo_reduced, mimo.A, mimo.B, [0.0, 0.0, 0.0], [0.8, 0.3], 15)
    assert np.all(np.diff(V) <= 1e-7)
    assert V[-1] == pytest.approx(0.7 * (0.8 - 1.09 / 1.7), abs=1e-5)  # ||H (y* - r)||_1, y* below


def _best_feasible_lp(design, X, U, r, T):
    """argmin_{y in 𝒴ˢˢ} ||T (y - r)||_1, variables (y, t); written independently of rhsc_linear."""
    Y = steady_state_sets(design, X, U).Y.minimal()
    m = len(r)
    A_ub = np.block([[T, -np.eye(m)], [-T, -np.eye(m)], [np.asarray(Y.A), np.zeros((len(Y.b), m))]])
    b_ub = np.concatenate([T @ r, -T @ r, Y.b])
    res = linprog(
        np.r_[np.zeros(m), np.ones(m)], A_ub=A_ub, b_ub=b_ub, bounds=[(None, None)] * (2 * m)
    )
    assert res.status == 0
    return res.x[:m]


@pytest.fixture(scope="module")
def mimo_loop(mimo, mimo_reduced, piecewise):
    # a reference like figure 4.6: feasible, feasible, infeasible for k = 50..74, feasible
    r = piecewise(([0.4, -0.5], 25), ([-0.3, 0.6], 25), ([0.8, 0.3], 25), ([0.0, 0.0], 25))
    return r, simulate(mimo_reduced, (mimo.A, mimo.B), [0.0, 0.0, 0.0], r)


def test_mimo_persistently_feasible(mimo_loop, mimo_reduced):
    _, cl = mimo_loop
    _check_feasible(cl, mimo_reduced)


def test_mimo_converges_to_feasible_setpoints(mimo_loop):
    r, cl = mimo_loop
    for k in (24, 49, 99):
        np.testing.assert_allclose(cl.y[k], r[k], atol=1e-8)
        np.testing.assert_allclose(cl.r_tilde[k], r[k], atol=1e-8)


def test_mimo_infeasible_reference_goes_to_best_feasible_setpoint(mimo, mimo_loop, mimo_reduced):
    r, cl = mimo_loop
    r_inf = r[50]
    # (0.8, 0.3) is not a steady output: the steady input is u = M y with u1 = 1.7 y1 - 0.3 y2 =
    # 1.27 > 1
    assert (np.asarray(mimo.design.M) @ r_inf)[0] == pytest.approx(1.27)
    y_star = _best_feasible_lp(mimo.design, mimo.X, mimo.U, r_inf, np.asarray(mimo_reduced.T))
    # by hand: with T = H = diag(0.7, 1) lowering y1 is cheaper (0.7 / 1.7 per unit of u1) than
    # raising y2
    # (1 / 0.3), so y* = ((1 + 0.3 * 0.3) / 1.7, 0.3)
    np.testing.assert_allclose(y_star, [1.09 / 1.7, 0.3], atol=1e-9)
    # the artificial reference converges to the argmin (4.28) ...
    np.testing.assert_allclose(cl.r_tilde[60:75], np.tile(y_star, (15, 1)), atol=1e-6)
    # ... and the output to it, up to a floor of about sqrt(solver tolerance) (the cost is flat
    # there)
    assert np.max(np.abs(cl.y[74] - y_star)) < 5e-5
    assert cl.u[74, 0] == pytest.approx(1.0, abs=5e-5)  # the input constraint u1 <= 1 is active


def test_mimo_infeasible_reference_floor_shrinks_with_solver_tolerance(
    mimo, mimo_reduced, piecewise
):
    r = piecewise(([-0.3, 0.6], 10), ([0.8, 0.3], 40))
    y_star = np.array([1.09 / 1.7, 0.3])
    gaps = []
    for tol in (1e-8, 1e-12):
        ctrl = mimo_reduced.with_settings(tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol)
        cl = simulate(ctrl, (mimo.A, mimo.B), [-0.3, -0.3, 0.6], r)
        assert cl.all_optimal
        gaps.append(np.max(np.abs(cl.y[-1] - y_star)))
    assert gaps[1] < 1e-6
    assert gaps[1] < gaps[0] / 10


def test_augmented_mimo_also_converges(mimo, mimo_augmented, mimo_loop):
    r, _ = mimo_loop
    cl = simulate(mimo_augmented, (mimo.A, mimo.B), [0.0, 0.0, 0.0], r)
    _check_feasible(cl, mimo_augmented)
    np.testing.assert_allclose(cl.y[49], r[49], atol=1e-8)
    assert np.max(np.abs(cl.y[74] - [1.09 / 1.7, 0.3])) < 5e-5


def test_larger_feasible_set_of_422(siso, siso_reduced, siso_augmented):
    # remark 4.3: 𝒮̄ ⊆ 𝒮, so (4.22) is feasible wherever (4.23) is and, with N + 1, (4.23) catches
    # up.
    # A state from which (4.22) with N = 1 is feasible but (4.23) with N = 1 is not:
    red1 = TrackingRHSC(siso.design, siso.X, siso.U, 1, terminal_set=siso_reduced.terminal_set)
    aug1 = TrackingRHSC(
        siso.design, siso.X, siso.U, 1, "augmented", terminal_set=siso_augmented.terminal_set
    )
    red2 = TrackingRHSC(siso.design, siso.X, siso.U, 2, terminal_set=siso_reduced.terminal_set)
    found = 0
    for x in np.array(np.meshgrid(np.linspace(-1, 1, 9), np.linspace(-1, 1, 9))).reshape(2, -1).T:
        a, b, c = red1.step(x, 0.0), aug1.step(x, 0.0), red2.step(x, 0.0)
        if a.optimal:
            assert b.optimal  # never the other way round
        if b.optimal:
            assert c.optimal  # 𝒮 = 𝒦₁(𝒮̄): one more step for (4.23) is enough
        found += b.optimal and not a.optimal
    assert found > 0
