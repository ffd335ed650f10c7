"""The chapter-5 controller: the relative-degree finding, the thesis mode, a short closed loop."""

import numpy as np
import pytest

from applications.auv.experiment import (
    SCENARIOS,
    THESIS_TABLE_5_2,
    _segment_model,
    build_controller,
    operator,
    run,
)
from applications.auv.model import AUVParameters
from applications.auv.path import WaypointPath
from invsets import Polytope
from rhsc_core.errors import ConfigurationError
from rhsc_nonlinear import RHSC, RelativeDegreeError

X, U = Polytope.full(13), Polytope.box([-25, -25], [25, 25])


@pytest.fixture(scope="module")
def model():
    return _segment_model(AUVParameters(), WaypointPath(), 0)


def test_thesis_operator_is_refused_by_default(model):
    # applications.md 1.6: the moments reach the position through the attitude -> relative degree 3
    with pytest.raises(RelativeDegreeError, match="relative degree exceeds 2"):
        RHSC(model, [operator(0.9)], X, U, 8, formulation="difference", equivalent_control=lambda x, r: np.zeros(2))


def test_relative_degree_is_three_by_direct_rollout(model):
    # independent of the controller's check: e_{k+1}, e_{k+2} bit-identical for two inputs, e_{k+3} not
    x = np.array([2.0, 1.0, 0.5, 0.9, 0.1, -0.2, 0.3, 0.8, 0.1, -0.1, 0.2, 0.1, -0.3])
    x[3:7] /= np.linalg.norm(x[3:7])
    ys = []
    for u0 in ([0.0, 0.0], [1.0, -1.0]):
        Us = np.vstack([u0, np.zeros((2, 2))])
        ys.append([float(model.output(xx)[0]) for xx in model.rollout(x, Us)])
    assert ys[0][1] == ys[1][1] and ys[0][2] == ys[1][2]
    assert abs(ys[0][3] - ys[1][3]) > 1e-6


def test_thesis_mode_accepts_first_order_and_consistent_operator_passes_exact_check(model):
    ctrl = RHSC(model, [operator(0.9)], X, U, 8, formulation="difference", relative_degree="at_least")
    assert ctrl.horizon == 9 and ctrl.relative_degree == "at_least"
    res = ctrl.step([1.0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    assert res.status == "optimal" and np.all(np.abs(res.u_pred) <= 25 + 1e-9)
    # s_{k+1} = e_{k+2} - ρ e_{k+1} is independent of the plan: it is the same for any inputs
    s1 = [ctrl.cost_of(res.x_pred[0], Uq) for Uq in (res.u_pred, np.zeros((9, 2)))]
    assert s1[0] < s1[1]
    # the consistent operator (z - ρ)² has 3 coefficients: the exact relative-degree check passes
    cons = RHSC(model, [operator(0.9, "consistent")], X, U, 8, formulation="difference",
                relative_degree="at_least")
    cons.surface.check_relative_degrees(X, U, 8, exact=True)  # does not raise
    # too long (4 coefficients) is refused in both modes
    from rhsc_nonlinear import DifferenceOperator
    with pytest.raises(RelativeDegreeError):
        RHSC(model, [DifferenceOperator.from_poles([0.9, 0.9, 0.9])], X, U, 8, relative_degree="at_least")


def test_thesis_mode_refuses_terminal_set_and_unknown_modes(model):
    with pytest.raises(ConfigurationError):
        RHSC(model, [operator(0.9)], X, U, 8, relative_degree="at_least", terminal_set=X)
    with pytest.raises(ConfigurationError):
        RHSC(model, [operator(0.9)], X, U, 8, relative_degree="thesis")


def test_short_closed_loop_nominal():
    # 4 s of section 5.4 at ρ = 0.9: from 1/√2 m off AB the AUV turns onto the path
    r = run(0.9, "nominal", steps=40)
    assert r.cross_track[0] == pytest.approx(1 / np.sqrt(2))
    assert np.max(np.abs(r.u)) <= SCENARIOS["nominal"].bound + 1e-9
    assert np.max(np.abs(np.linalg.norm(r.x[:, 3:7], axis=1) - 1)) <= 1e-9
    assert r.cross_track[-1] < 0.15 and np.all(r.segment == 0)
    assert r.x.shape == (41, 13) and r.u.shape == (40, 2) and len(r.iterations) == 40


def test_bank_switches_controller_with_the_closest_segment():
    ctrl = build_controller(0.9, SCENARIOS["perturbed"])
    assert len(ctrl.controllers) == 4
    x = np.array([13.5, 10, 4.5, 1, 0, 0, 0, 0.9, 0, 0, 0, 0, 0])
    res = ctrl.step(x)
    assert ctrl.segments == [2] and np.all(np.abs(res.u_pred) <= 10 + 1e-9)


@pytest.mark.slow
def test_nominal_row_of_table_5_2():
    # five full runs (46 s with the default SQP at load 1.9; ~5 min with SLSQP under load): excluded by
    # addopts' -m 'not slow'; ./test.sh -m slow runs it
    rms = []
    for rho in (0.975, 0.95, 0.9, 0.8, 0.6):
        r = run(rho, "nominal")
        assert r.reached_DE
        assert abs(r.rms / THESIS_TABLE_5_2["nominal"][rho] - 1) <= 0.25
        rms.append(r.rms)
    # strictly decreasing from ρ = 0.975 to 0.6 (issue 11); with the default SQP the last margin is
    # 0.0096 m, with SLSQP (--solver slsqp) the order of 0.8 / 0.6 reverses by 0.003 m (NOTES.md)
    assert rms[0] > rms[1] > rms[2] > rms[3] > rms[4]


def test_table_summary_mean_spread_and_fail_verdict_by_hand():
    # three seeds with hand-chosen RMS 0.3, 0.4, 0.5: mean 0.4, sample std 0.1; one misses D–E
    from types import SimpleNamespace

    from applications.auv.cli import format_table, summarise

    def fake(rms, seed, reached):
        x = np.zeros((3, 13))
        x[:, 3] = 1.0
        return SimpleNamespace(scenario="perturbed", rho=0.8, seed=seed, rms=rms, reached_DE=reached,
                               u=np.array([[10.0, -10.0]]), bound=10.0, x=x,
                               step_times=np.array([0.05]), iterations=np.array([7]))

    summ = summarise([fake(0.3, 0, True), fake(0.4, 1, False), fake(0.5, 2, True)])
    s = summ[("perturbed", 0.8)]
    assert s["rms"] == pytest.approx(0.4, abs=1e-15) and s["rms_std"] == pytest.approx(0.1, abs=1e-15)
    assert (s["rms_min"], s["rms_max"], s["reached_count"], s["runs"]) == (0.3, 0.5, 2, 3)
    assert s["within_bounds"] and s["quaternion_ok"]
    text = format_table(summ)
    assert "0.4000 ± 0.1000 [0.3000, 0.5000] (D–E 2/3)" in text
    assert "thesis 'fail' at ρ=0.8: reproduced (D–E reached in 2/3 seeds)" in text


def test_first_step_optimum_is_the_same_for_sqp_and_a_tight_slsqp():
    # two independent solvers on the NLP (5.18)-(5.19) from the initial state: the default SQP/DAQP
    # (G5.16) and scipy's SLSQP at ftol 1e-12 reach the same optimal cost
    from applications.auv.experiment import SETTINGS, X0
    from rhsc_nonlinear import NLPSettings

    costs = []
    for settings in (SETTINGS, NLPSettings(solver="slsqp", tol=1e-12, max_iterations=500)):
        bank = build_controller(0.6, SCENARIOS["nominal"], settings=settings)
        res = bank.step(X0, u_prev=np.zeros(2))
        assert res.status == "optimal" and np.all(np.abs(res.u_pred) <= 25 + 1e-9)
        costs.append(res.cost)
    assert costs[0] == pytest.approx(costs[1], rel=1e-8)
    # bounds by hand: s_{k+1} = e_{k+2} - ρ e_{k+1} does not depend on the plan (relative degree 3),
    # so its square (from any rollout) is a lower bound; the zero plan's cost an upper bound
    ctrl = bank.controllers[0]
    zero = np.zeros((9, 2))
    e = [float(ctrl.model.output(x)[0]) for x in ctrl.model.rollout(X0, zero)]
    assert (e[2] - 0.6 * e[1]) ** 2 - 1e-12 <= costs[0] <= ctrl.cost_of(X0, zero)
