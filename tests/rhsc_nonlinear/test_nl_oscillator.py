"""The oscillator of section 3.5 end to end: feasibility, convergence, (3.30), formulations, fallback.

References: the thesis' closed forms in :mod:`invsets.examples` (3.50, 3.55, 3.59), the sets
of figure 3.5 from :mod:`invsets`, feasibility certificates by an independent rollout of
(3.50) (``nl_helpers``), and the thesis' statements (theorems 3.1-3.2, (3.30), (3.56)-(3.58)).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from nl_helpers import certified_feasible, oscillator_S, rollout_350
from scipy.optimize import OptimizeResult

import rhsc_nonlinear.nlp
from rhsc_nonlinear import NLPSettings, simulate, sliding_q_matrix
from rhsc_nonlinear.examples import oscillator_rhsc

SEED = 20261213
STEPS = 60


@pytest.fixture(scope="module")
def feasible_starts(osc, sets):
    """Initial states in X certified feasible for (3.22) by random shooting (seed printed)."""
    print(f"feasible_starts: numpy seed {SEED}")
    rng = np.random.default_rng(SEED)
    pts = [p for p in rng.uniform(-1.0, 1.0, (60, 2)) if certified_feasible(osc, sets["S"], p)]
    assert len(pts) >= 20, "too few certified initial states to test anything"
    return [np.array([0.0, 0.0])] + pts[:11]


def _check_closed_loop(osc, sets, sim):
    S = sets["S"]
    assert sim.all_admissible, sim.statuses
    # constraints at every step, checked outside the controller
    assert np.all(sim.u >= -1e-9) and np.all(sim.u <= 5 + 1e-9)
    assert np.all(np.abs(sim.x) <= 1 + 1e-9)
    # the applied plan really ends in S (re-simulated with invsets' (3.50))
    for res in sim.results:
        X = rollout_350(osc, res.x_pred[0], res.u_pred[: osc.N, 0][None, :])[0]
        assert S.contains(X[osc.N], 1e-7)
        np.testing.assert_allclose(X, res.x_pred[: osc.N + 1], atol=1e-12)
    # convergence: |y - 0.8| < 1e-3 over the last 20 steps (theorem 3.2)
    assert np.all(np.abs(sim.y[-20:, 0] - osc.r) < 1e-3)
    assert abs(sim.y_final[0] - osc.r) < 1e-3


def test_x0_at_rest_is_feasible(osc, sets, ctrl_psi):
    """x0 = [0, 0]: certified by random shooting, and the first NLP is solved to a plan ending in S."""
    assert certified_feasible(osc, sets["S"], [0.0, 0.0])
    res = ctrl_psi.step([0.0, 0.0])
    assert res.status == "optimal" and res.warm_start == "cold"
    assert sets["S"].contains(res.x_pred[osc.N], 1e-7)
    # the plan by hand: u_0 = 2 takes x2 to its bound 1 in one step; s_1 = rho e_1 - e_2 = 0.06
    assert res.u[0] == pytest.approx(2.0, abs=1e-6)
    assert res.s_pred[0, 0] == pytest.approx(0.8 * (0.0 - 0.8) - (0.1 - 0.8), abs=1e-6)
    assert res.cost == pytest.approx(float(np.sum(res.s_pred**2)), rel=1e-12)


def test_closed_loop_from_rest(osc, sets, ctrl_psi):
    sim = simulate(ctrl_psi, osc.f, [0.0, 0.0], steps=STEPS)
    assert sim.x.shape == (STEPS + 1, 2) and sim.u.shape == (STEPS, 1) and sim.y.shape == (STEPS, 1)
    _check_closed_loop(osc, sets, sim)
    assert set(sim.statuses) == {"optimal"}
    # smooth approach (figure 3.6): y non-decreasing, no overshoot
    y = np.append(sim.y[:, 0], sim.y_final[0])
    assert np.all(np.diff(y) >= -1e-12) and np.max(y) <= osc.r + 1e-12


def test_persistent_feasibility_and_convergence_many_starts(osc, sets, ctrl_psi, feasible_starts):
    for x0 in feasible_starts:
        sim = simulate(ctrl_psi, osc.f, x0, steps=STEPS)
        _check_closed_loop(osc, sets, sim)


def test_formulations_agree(osc, ctrl_psi, ctrl_diff, feasible_starts):
    """(3.22) and (3.25) have the same optimum (same cost and first N inputs) and closed loop."""
    for x0 in feasible_starts[:6]:
        a, b = ctrl_psi.step(x0), ctrl_diff.step(x0)
        assert a.status == b.status == "optimal"
        assert b.u_pred.shape == (osc.N + 1, 1) and b.x_pred.shape == (osc.N + 2, 2)  # N̄ = N + l, l = 1
        assert a.cost == pytest.approx(b.cost, rel=1e-7, abs=1e-12)
        np.testing.assert_allclose(a.u_pred[:, 0], b.u_pred[: osc.N, 0], atol=1e-5)
        np.testing.assert_allclose(a.s_pred, b.s_pred, atol=1e-6)
    sa = simulate(ctrl_psi, osc.f, feasible_starts[1], steps=40)
    sb = simulate(ctrl_diff, osc.f, feasible_starts[1], steps=40)
    np.testing.assert_allclose(sa.u, sb.u, atol=1e-5)


@pytest.mark.parametrize(
    "settings",
    [NLPSettings(transcription="simultaneous"), NLPSettings(solver="trust-constr")],
    ids=["slsqp-simultaneous", "trust-constr"],
)
def test_transcriptions_and_solvers_agree(osc, ctrl_psi, feasible_starts, settings):
    other = oscillator_rhsc(settings=settings)
    for x0 in feasible_starts[:3]:
        a, b = ctrl_psi.step(x0), other.step(x0)
        assert a.status == b.status == "optimal"
        tol = 1e-9 if settings.solver == "slsqp" else 1e-6
        assert b.cost == pytest.approx(a.cost, abs=tol)


def test_finite_differences_give_the_same_optimum(osc, ctrl_psi, feasible_starts):
    fd = oscillator_rhsc(analytic_derivatives=False, explicit_equivalent_control=False)
    for x0 in feasible_starts[:3]:
        a, b = ctrl_psi.step(x0), fd.step(x0)
        assert b.status == "optimal"
        assert b.cost == pytest.approx(a.cost, abs=1e-9)
        np.testing.assert_allclose(b.u, a.u, atol=1e-5)


def test_cost_decrease_330(osc, ctrl_psi, feasible_starts):
    """(3.30): V(x(k+1), U°) = V*(x(k)) - s_{k+1}^2 and V*(x(k+1)) <= V(x(k+1), U°), solver alone."""
    checked = 0
    for x0 in feasible_starts[:6]:
        sim = simulate(ctrl_psi, osc.f, x0, steps=15)
        assert set(sim.statuses) == {"optimal"}  # no fallback needed: the solver achieves it
        for prev, cur in zip(sim.results[:-1], sim.results[1:], strict=False):
            s1 = float(prev.s_pred[0, 0])
            assert cur.candidate_certified
            assert cur.candidate_cost == pytest.approx(prev.cost - s1**2, abs=1e-10)
            assert cur.cost <= cur.candidate_cost + 1e-12
            assert cur.cost <= prev.cost - s1**2 + 1e-10
            checked += 1
        assert sim.cost[-1] <= 1e-12  # in S: V* = 0 (theorem 3.2's proof)
    assert checked == 6 * 14


def test_q_matrix_form_gives_the_same_cost(osc, ctrl_psi, feasible_starts):
    """(3.56)-(3.58): ||S_{k+1}||^2 = E_{k+1} Q E_{k+1}^T, E from the predicted outputs (3.57)."""
    rho, N = osc.rho, osc.N
    Q = np.diag([rho**2] + [1 + rho**2] * (N - 1) + [1.0]) - rho * (
        np.eye(N + 1, k=1) + np.eye(N + 1, k=-1)
    )
    np.testing.assert_allclose(sliding_q_matrix(ctrl_psi.operators[0], N), Q, atol=1e-15)
    rng = np.random.default_rng(SEED + 1)
    for x0 in feasible_starts[:5]:
        res = ctrl_psi.step(x0)
        X = rollout_350(osc, x0, np.append(res.u_pred[:, 0], 0.0)[None, :])[
            0
        ]  # e_{k+N+1} needs x_{k+N+1}
        E = X[1:, 0] - osc.r
        assert float(E @ Q @ E) == pytest.approx(res.cost, rel=1e-10, abs=1e-15)
        # also for arbitrary (not optimal) input sequences through cost_of
        Ur = rng.uniform(0, 5, N)
        Xr = rollout_350(osc, x0, np.append(Ur, 0.0)[None, :])[0]
        Er = Xr[1:, 0] - osc.r
        assert ctrl_psi.cost_of(x0, Ur) == pytest.approx(float(Er @ Q @ Er), rel=1e-12)


def test_equivalent_control_root_matches_359(osc, sets):
    """Root finding on (3.14) reproduces (3.59) on S, and fails exactly where u_eq(x) ∉ [0, 5]."""
    root = oscillator_rhsc(explicit_equivalent_control=False)
    from rhsc_nonlinear import EquivalentControlError
    from rhsc_nonlinear.sliding import sample_points

    for x in sample_points(sets["S"], 15, seed=2):
        assert root.equivalent_control(x)[0] == pytest.approx(osc.u_eq(x), abs=1e-10)
    g = np.linspace(-1, 1, 9)
    for x1 in g:
        for x2 in g:
            x = np.array([x1, x2])
            if osc.equivalent_control_feasible(x):
                assert root.equivalent_control(x)[0] == pytest.approx(osc.u_eq(x), abs=1e-10)
            else:
                with pytest.raises(EquivalentControlError, match="outside X_eq"):
                    root.equivalent_control(x)


def test_fallback_after_forced_iteration_limit(osc, sets, ctrl_psi):
    """A feasible but suboptimal plan, then a solver stopped after one iteration: the shifted plan (3.33)."""
    x0 = np.array([0.0, 0.0])
    prev = ctrl_psi.with_settings(max_iterations=2).step(x0)
    # the solver stopped at its limit; its point is feasible and applied, but not a verified optimum
    assert prev.status == "iteration_limit" and not prev.fallback and not prev.optimal
    assert prev.admissible
    res = ctrl_psi.with_settings(max_iterations=1).step(prev.x_pred[1], previous=prev)
    assert res.fallback and res.status == "iteration_limit" and res.admissible and not res.optimal
    np.testing.assert_allclose(res.u_pred[: osc.N - 1], prev.u_pred[1:], atol=0)
    assert res.u_pred[osc.N - 1, 0] == pytest.approx(osc.u_eq(prev.x_pred[osc.N]), abs=1e-12)
    assert res.cost == res.candidate_cost == pytest.approx(prev.cost - prev.s_pred[0, 0] ** 2, abs=1e-12)
    assert sets["S"].contains(res.x_pred[osc.N], 1e-7)


def _failing_minimize(*args, **kwargs):
    z0 = np.asarray(args[1], dtype=float)
    return OptimizeResult(
        x=z0 + 3.0, success=False, status=9, message="forced failure", nit=0, nfev=0
    )


def _lying_minimize(*args, **kwargs):
    z0 = np.asarray(args[1], dtype=float)
    return OptimizeResult(
        x=z0 + 10.0, success=True, status=0, message="claims success", nit=1, nfev=1
    )


def test_always_failing_solver_stays_feasible_and_converges(osc, sets, ctrl_psi, monkeypatch):
    """Theorem 3.1 through the fallback alone: after one real solve every step is the shifted plan."""
    x = np.array([0.0, 0.0])
    res = ctrl_psi.step(x)
    monkeypatch.setattr(rhsc_nonlinear.nlp, "minimize", _failing_minimize)
    ys = []
    for _ in range(50):
        x = osc.f(x, res.u)
        ys.append(x[0])
        res = ctrl_psi.step(x, previous=res)
        assert res.fallback and res.status == "iteration_limit" and res.admissible
        assert res.solver_status.startswith("forced failure")
        assert 0.0 <= res.u[0] <= 5.0 and np.all(np.abs(x) <= 1 + 1e-9)
        assert sets["S"].contains(res.x_pred[osc.N], 1e-7)
    assert abs(ys[-1] - osc.r) < 1e-3


def test_solver_claiming_success_on_infeasible_point_is_caught(osc, ctrl_psi, monkeypatch):
    res0 = ctrl_psi.step([0.0, 0.0])
    monkeypatch.setattr(rhsc_nonlinear.nlp, "minimize", _lying_minimize)
    res = ctrl_psi.step(res0.x_pred[1], previous=res0)
    # the solver claims success at an infeasible point: rejected, the shifted plan applied
    assert res.solver_status.startswith("claims success") and res.fallback
    assert res.status == "suboptimal" and res.admissible
    assert res.constraint_violation <= 1e-9
    cold = ctrl_psi.step([0.0, 0.0])  # no previous plan: nothing to fall back on
    assert cold.status == "suboptimal" and not cold.admissible and not cold.fallback


def test_state_outside_X_is_a_status(ctrl_psi):
    res = ctrl_psi.step([1.5, 0.0])
    assert res.status == "infeasible" and "outside X" in res.message


def test_without_terminal_set_no_certificate_needed(osc):
    """Dropping S (not the thesis' design) still runs; the plan's last state need not lie in S."""
    ctrl = oscillator_rhsc(terminal=False)
    sim = simulate(ctrl, osc.f, [0.0, 0.0], steps=40)
    assert sim.all_admissible and np.all((sim.u >= -1e-9) & (sim.u <= 5 + 1e-9))
    assert abs(sim.y_final[0] - osc.r) < 1e-3


@settings(
    max_examples=6,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.filter_too_much],
)
@given(x1=st.floats(0.0, 1.0), x2=st.floats(-1.0, 1.0))
def test_property_closed_loop_constraints(x1, x2):
    """Hypothesis (derandomized): from any certified-feasible x0, every step is feasible and in bounds."""
    from invsets.examples import oscillator

    osc, S = oscillator(), oscillator_S()
    x0 = np.array([x1, x2])
    assume(certified_feasible(osc, S, x0, samples=2000))
    sim = simulate(oscillator_rhsc(), osc.f, x0, steps=25)
    assert sim.all_admissible
    assert np.all((sim.u >= -1e-9) & (sim.u <= 5 + 1e-9)) and np.all(np.abs(sim.x) <= 1 + 1e-9)
    assert abs(sim.y_final[0] - osc.r) < abs(x1 - osc.r) + 1e-9
