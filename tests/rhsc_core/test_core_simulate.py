"""One simulate for both packages: plants, hooks (measure, callable references), progress,
results (vocabulary, counts, save/load)."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import examples
from invsets.errors import ArgumentTypeError, DimensionError, FormatError, ParameterError
from rhsc_core import STATUSES, ClosedLoopResult, StepResult, linear_plant, simulate
from rhsc_core import status as ST
from rhsc_linear import TrackingRHSC
from rhsc_nonlinear import DeltaInputMPC
from rhsc_nonlinear.examples import oscillator_model, oscillator_rhsc


@pytest.fixture(scope="module")
def siso():
    return examples.siso()


@pytest.fixture(scope="module")
def lin(siso):
    return TrackingRHSC(siso.design, siso.X, siso.U, siso.N)


def test_one_function_in_both_packages():
    import rhsc_linear
    import rhsc_nonlinear

    assert rhsc_linear.simulate is rhsc_nonlinear.simulate is simulate
    assert rhsc_linear.StepResult is rhsc_nonlinear.StepResult is StepResult
    assert rhsc_nonlinear.SimulationResult is rhsc_linear.ClosedLoopResult is ClosedLoopResult


def test_plant_forms_agree(siso, lin):
    r = np.full(15, 0.5)
    a = simulate(lin, (siso.A, siso.B), [0, 0], r)
    b = simulate(lin, linear_plant(siso.A, siso.B), [0, 0], r)
    c = simulate(lin, lambda x, u: siso.A @ x + siso.B @ u, [0, 0], r)
    with pytest.warns(DeprecationWarning, match="deprecated"):
        d = simulate(lin, siso.A, siso.B, [0, 0], r)  # the former rhsc_linear form
    for other in (b, c, d):
        np.testing.assert_array_equal(a.x, other.x)
    assert a.steps == 15 and a.complete and a.y_final.shape == (1,)


def test_measure_hook_is_what_the_controller_sees(siso, lin):
    seen = []

    def measure(x, k):
        seen.append(k)
        return x + np.array([0.0, 1e-3 * k])

    cl = simulate(lin, (siso.A, siso.B), [0, 0], np.full(6, 0.3), measure=measure)
    assert seen == list(range(6))
    for k, res in enumerate(cl.results):
        np.testing.assert_allclose(res.x_pred[0], cl.x[k] + [0.0, 1e-3 * k])
        np.testing.assert_allclose(cl.x_hat[k], res.x_pred[0])
    np.testing.assert_allclose(cl.v[:, 1], 1e-3 * np.arange(6), atol=1e-15)


def test_callable_reference_gets_step_estimate_and_previous(siso, lin):
    calls = []

    def reference(k, x_hat, previous):
        calls.append((k, previous is None))
        return [0.5 if k < 5 else -0.5]

    cl = simulate(lin, (siso.A, siso.B), [0, 0], reference, steps=8)
    assert calls[0] == (0, True) and all(not first for _, first in calls[1:])
    np.testing.assert_array_equal(cl.r[:, 0], [0.5] * 5 + [-0.5] * 3)
    with pytest.raises(ParameterError, match="steps="):
        simulate(lin, (siso.A, siso.B), [0, 0], reference)


def test_nonlinear_preview_window_and_u_prev():
    osc = examples.oscillator()
    mpc = DeltaInputMPC(oscillator_model(osc), osc.X, osc.U, 3, reference=[osc.r])
    windows = []

    def reference(k, x_hat, previous):
        w = np.full((4, 1), 0.2 + 0.1 * k)
        windows.append(w)
        return w

    cl = simulate(mpc, osc.f, [0.0, 0.0], reference, steps=3, u_prev=[1.0])
    for k, res in enumerate(cl.results):
        np.testing.assert_allclose(res.reference, windows[k])
    assert cl.u.shape == (3, 1) and cl.all_admissible


def test_progress_callback_and_bar(siso, lin, capsys):
    seen = []
    simulate(lin, (siso.A, siso.B), [0, 0], np.full(4, 0.2),
             progress=lambda k, steps, res: seen.append((k, steps, res.status)))
    assert seen == [(k, 4, "optimal") for k in range(4)]
    simulate(lin, (siso.A, siso.B), [0, 0], np.full(40, 0.2), progress=True)
    err = capsys.readouterr().err
    assert "40/40 steps" in err
    simulate(lin, (siso.A, siso.B), [0, 0], np.full(4, 0.2))
    assert capsys.readouterr().err == ""  # silent by default


def test_bad_plants_and_hooks(siso, lin):
    with pytest.raises(ArgumentTypeError):
        simulate(lin, "plant", [0, 0], np.zeros(3))
    with pytest.raises(ArgumentTypeError):
        simulate(lin, (siso.A, siso.B), [0, 0], np.zeros(3), measure=3)
    with pytest.raises(DimensionError, match="measure"):
        simulate(lin, (siso.A, siso.B), [0, 0], np.zeros(3), measure=lambda x, k: x[:1])
    with pytest.raises(DimensionError, match="B has shape"):
        simulate(lin, (siso.A, np.ones((2, 2))), [0, 0], np.zeros(3))
    with pytest.warns(DeprecationWarning, match="steps= not given"):
        cl = simulate(oscillator_rhsc(), examples.oscillator().f, [0, 0])
    assert cl.steps == 50


def test_step_results_share_the_vocabulary(siso, lin):
    osc = examples.oscillator()
    a = lin.step([0, 0], 0.5)
    b = oscillator_rhsc().step([0.0, 0.0])
    for res in (a, b):
        assert res.status in STATUSES and res.optimal and res.admissible and not res.fallback
        for name in ("u", "status", "fallback", "solve_time", "iterations", "cost", "x_pred",
                     "u_pred", "solver_status", "y_pred", "s_pred", "fallback_streak"):
            assert getattr(res, name) is not None, name
        assert res.x_pred.shape[0] == res.u_pred.shape[0] + 1
    assert a.solver_status == "Solved" and "successfully" in b.solver_status
    with pytest.warns(DeprecationWarning):
        assert b.U is b.u_pred
    with pytest.raises(ValueError):
        StepResult(u=[0], status="Solved", fallback=False, admissible=True, cost=0.0,
                   x_pred=np.zeros((2, 1)), u_pred=np.zeros((1, 1)), solve_time=0.0,
                   iterations=1, solver_status="Solved")
    assert osc is not None


def test_status_maps():
    assert [ST.from_clarabel(s) for s in ("Solved", "AlmostSolved", "PrimalInfeasible",
                                          "AlmostPrimalInfeasible", "MaxIterations", "MaxTime",
                                          "NumericalError")] == [
        "optimal", "suboptimal", "infeasible", "solver_failure", "iteration_limit",
        "time_limit", "solver_failure"]
    assert ST.from_cvxpy("user_limit", 5, 5) == "iteration_limit"
    assert ST.from_cvxpy("user_limit", 2, 5) == "time_limit"
    assert ST.from_cvxpy("infeasible_inaccurate") == "solver_failure"
    assert ST.from_scipy("slsqp", 4, False) == "solver_failure"  # "Inequality constraints incompatible"
    assert ST.from_scipy("slsqp", 9, False) == "iteration_limit"
    assert ST.from_scipy("trust-constr", 1, True) == "optimal"
    assert ST.from_scipy("trust-constr", 0, False) == "iteration_limit"


@pytest.mark.parametrize("which", ["linear", "nonlinear"])
def test_save_load_round_trip(which, tmp_path, siso, lin):
    if which == "linear":
        cl = simulate(lin, (siso.A, siso.B), [0, 0], np.full(10, 0.5),
                      noise=np.random.default_rng(3), noise_scale=1e-3)
    else:
        osc = examples.oscillator()
        cl = simulate(oscillator_rhsc(), osc.f, [0.0, 0.0], steps=6)
    path = cl.save(tmp_path / "loop.npz")
    back = ClosedLoopResult.load(path)
    for name in ("x", "u", "y", "r", "x_hat", "w", "v", "y_final"):
        np.testing.assert_array_equal(getattr(back, name), getattr(cl, name))
    for a, b in zip(back.results, cl.results, strict=True):
        np.testing.assert_equal(a.to_dict(), b.to_dict())  # NaN == NaN here
    assert back.statuses == cl.statuses and back.complete
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(FormatError):
        ClosedLoopResult.load(tmp_path / "junk.npz")


def test_deprecated_names_still_work(siso, lin):
    osc = examples.oscillator()
    res = oscillator_rhsc().step([0.0, 0.0])
    with pytest.warns(DeprecationWarning):
        assert res.X is res.x_pred and res.Y is res.y_pred and res.S is res.s_pred
    with pytest.warns(DeprecationWarning):
        assert res.ok is True and res.solver_success is True and res.solver_message == res.message
    sim = simulate(oscillator_rhsc(), osc.f, [0.0, 0.0], steps=2)
    with pytest.warns(DeprecationWarning):
        assert sim.all_ok and sim.costs.shape == (2,)
    from rhsc_linear import SolverSettings

    with pytest.warns(DeprecationWarning, match="with_settings"):
        c = lin.with_settings(SolverSettings(max_iter=7))
    assert c.settings.max_iter == 7


def test_callable_preview_for_one_output_is_kept_whole():
    osc = examples.oscillator()
    ctrl = oscillator_rhsc(terminal=False)
    seen = []

    def reference(k, x_hat, previous):
        return np.linspace(0.1, 0.5, 5)  # a 1-D preview of five rows for p = 1

    sim = simulate(ctrl, osc.f, [0.0, 0.0], reference, steps=2,
                   progress=lambda k, n, res: seen.append(res.reference[:, 0].copy()))
    np.testing.assert_allclose(seen[0][:5], np.linspace(0.1, 0.5, 5))
    assert sim.r[0, 0] == pytest.approx(0.1)
