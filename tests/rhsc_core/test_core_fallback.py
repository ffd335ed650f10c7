"""The one fallback engine (rules 1-4 of rhsc_core.fallback) and the streak policy."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from invsets import examples
from invsets.errors import ParameterError
from rhsc_core import FallbackPolicy, FallbackStreakError, FallbackStreakWarning, simulate
from rhsc_core.fallback import Plan, select_plan
from rhsc_linear import SolverSettings, TrackingRHSC
from rhsc_nonlinear.examples import oscillator_rhsc


def _plan(cost, viol):
    return Plan(np.zeros((2, 1)), np.zeros((1, 1)), np.zeros(0), cost, viol)


POL = FallbackPolicy()


def test_rules_by_hand():
    sol, cand = _plan(1.0, 0.0), _plan(2.0, 0.0)
    # 1: converged, feasible, no costlier -> the solver's point
    c = select_plan("optimal", sol, cand, tol=1e-6, policy=POL, compare_costs=True)
    assert c.plan is sol and not c.fallback and c.status == "optimal" and c.admissible
    # 1: a local optimum costlier than the certified plan -> suboptimal, fallback
    c = select_plan("optimal", _plan(3.0, 0.0), cand, tol=1e-6, policy=POL, compare_costs=True)
    assert c.plan is cand and c.fallback and c.status == "suboptimal"
    # convex problems skip the comparison (the candidate is never built)
    built = []
    c = select_plan("optimal", _plan(3.0, 0.0), lambda: built.append(1) or cand, tol=1e-6,
                    policy=POL, compare_costs=False)
    assert not c.fallback and built == []
    # a claimed solution that fails the check -> suboptimal, fallback
    c = select_plan("optimal", _plan(1.0, 1e-3), cand, tol=1e-6, policy=POL, compare_costs=False)
    assert c.fallback and c.status == "suboptimal" and "violates" in c.note
    # 2: not converged: the fallback plan, or within a streak a fresher feasible iterate
    c = select_plan("iteration_limit", sol, cand, tol=1e-6, policy=POL, compare_costs=True)
    assert c.fallback and c.status == "iteration_limit"
    c = select_plan("iteration_limit", sol, cand, tol=1e-6, policy=POL, compare_costs=True,
                    streak=1)
    assert c.plan is sol and not c.fallback and c.admissible and "in a row" in c.note
    never = FallbackPolicy(iterate_after=None)
    c = select_plan("time_limit", sol, cand, tol=1e-6, policy=never, compare_costs=True, streak=9)
    assert c.fallback
    # 3: no admissible fallback plan, a feasible point
    c = select_plan("solver_failure", sol, _plan(0.5, 1.0), tol=1e-6, policy=POL,
                    compare_costs=True)
    assert c.plan is sol and not c.fallback and c.admissible
    # 4: nothing admissible: the least violation, admissible False
    c = select_plan("solver_failure", _plan(1.0, 0.2), _plan(1.0, 0.1), tol=1e-6, policy=POL,
                    compare_costs=True)
    assert c.fallback and not c.admissible and c.plan.violation == 0.1
    c = select_plan("infeasible", None, _plan(math.nan, math.inf), tol=1e-6, policy=POL,
                    compare_costs=True)
    assert not c.admissible


def test_policy_options_are_checked():
    for kw in ({"warn_after": 0}, {"max_streak": -1}, {"iterate_after": 1.5},
               {"warn_after": True}):
        with pytest.raises(ParameterError):
            FallbackPolicy(**kw)


@pytest.fixture(scope="module")
def siso():
    return examples.siso()


def test_time_limit_far_too_short_warns_after_five_fallbacks(siso):
    # Clarabel stops at once: every step falls back, y never moves -- and the user is told
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, siso.N,
                        settings=SolverSettings(time_limit=1e-9))
    with pytest.warns(FallbackStreakWarning, match="5 consecutive steps") as rec:
        cl = simulate(ctrl, (siso.A, siso.B), [0, 0], np.full(12, 0.5))
    assert len([w for w in rec if issubclass(w.category, FallbackStreakWarning)]) == 1
    assert set(cl.statuses) == {"time_limit"} and cl.n_fallbacks == 12
    assert [r.fallback_streak for r in cl.results] == list(range(1, 13))
    assert cl.all_admissible and cl.n_non_optimal == 12


def test_max_streak_stops_the_run_with_the_steps_so_far(siso):
    pol = FallbackPolicy(max_streak=3, warn_after=None, iterate_after=None)
    ctrl = TrackingRHSC(siso.design, siso.X, siso.U, siso.N, fallback_policy=pol)
    good = ctrl.step([0, 0], 0.5)
    bad = ctrl.with_settings(max_iter=1)
    assert bad.fallback_policy == pol
    with pytest.raises(FallbackStreakError, match="4 consecutive steps") as info:
        simulate(bad, (siso.A, siso.B), [0, 0], np.full(10, 0.5))
    assert info.value.partial.steps == 3 and info.value.result.fallback_streak == 4
    assert good.optimal


def test_streak_policy_in_the_nonlinear_controller(monkeypatch):
    import rhsc_nonlinear.nlp
    from scipy.optimize import OptimizeResult

    osc = examples.oscillator()
    ctrl = oscillator_rhsc()
    res = ctrl.step([0.0, 0.0])

    def failing(*args, **kwargs):  # the solver stops at its first point (the warm start)
        return OptimizeResult(x=np.asarray(args[1], dtype=float), success=False, status=9,
                              message="stopped", nit=1, nfev=1)

    monkeypatch.setattr(rhsc_nonlinear.nlp, "minimize", failing)
    x, streaks = np.zeros(2), []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FallbackStreakWarning)
        for _ in range(4):
            x = osc.f(x, res.u)
            res = ctrl.step(x, previous=res)
            streaks.append((res.fallback, res.fallback_streak, res.status))
    # the first failure applies the shifted plan (3.33); at the second in a row the solver's last
    # point (its warm start, that same plan: feasible, same cost) is applied instead, which ends
    # the streak; and so on
    assert streaks[0] == (True, 1, "iteration_limit")
    assert streaks[1] == (False, 0, "iteration_limit")
    assert streaks[2:] == streaks[:2]
