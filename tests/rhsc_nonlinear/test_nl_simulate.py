"""simulate(), result objects and immutability (the thesis rows / figure 3.6: tests/test_thesis.py)."""

from __future__ import annotations

import dataclasses
import doctest
import importlib

import numpy as np
import pytest

from invsets import NonFiniteError, ParameterError
from rhsc_nonlinear import simulate
from rhsc_nonlinear.examples import oscillator_model


def test_simulation_arrays(osc, ctrl_psi):
    sim = simulate(ctrl_psi, osc.f, [0.0, 0.0], steps=12)
    assert sim.x.shape == (13, 2) and sim.u.shape == (12, 1) and sim.y.shape == (12, 1)
    assert sim.r.shape == (12, 1) and len(sim.results) == 12 and sim.steps == 12
    np.testing.assert_allclose(sim.y[:, 0], sim.x[:-1, 0])  # y = x1 (3.51)
    for k in range(12):  # x(k+1) = f(x(k), u(k)) (3.50)
        np.testing.assert_allclose(sim.x[k + 1], osc.f(sim.x[k], sim.u[k]), atol=0)
        assert sim.results[k].u[0] == sim.u[k, 0]
    assert sim.y_final[0] == sim.x[-1, 0]
    assert sim.results[0].warm_start == "cold" and all(
        r.warm_start == "shifted" for r in sim.results[1:]
    )
    assert sim.solve_times.shape == (12,) and np.all(sim.solve_times > 0)
    assert sim.iterations.dtype.kind == "i" and not sim.fallbacks.any()
    # the NLP model and the plant may be given as a NonlinearModel too
    sim2 = simulate(ctrl_psi, oscillator_model(osc), [0.0, 0.0], steps=12)
    np.testing.assert_allclose(sim2.x, sim.x, atol=1e-14)


def test_plant_mismatch_runs_and_reports(osc, ctrl_psi):
    """A 10 % heavier plant: no certificate, but the loop runs; no offset (u_ss = c exp(-r) r is mass-free)."""
    heavy = dataclasses.replace(osc, m=osc.m * 1.1)
    sim = simulate(ctrl_psi, heavy.f, [0.0, 0.0], steps=60)
    from rhsc_core import STATUSES

    assert set(sim.statuses) <= set(STATUSES)
    assert np.all((sim.u >= -1e-9) & (sim.u <= 5 + 1e-9))
    assert abs(sim.y_final[0] - osc.r) < 1e-3


def test_results_are_immutable(ctrl_psi):
    res = ctrl_psi.step([0.0, 0.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.u = np.zeros(1)
    with pytest.raises(ValueError):
        res.u_pred[0, 0] = 1.0
    with pytest.raises(AttributeError):
        ctrl_psi.N = 5
    other = ctrl_psi.with_settings(max_iterations=7)
    assert other.settings.max_iterations == 7 and ctrl_psi.settings.max_iterations == 100


def test_simulate_bad_arguments(osc, ctrl_psi):
    with pytest.raises(ParameterError, match="steps must be an integer >= 1"):
        simulate(ctrl_psi, osc.f, [0.0, 0.0], steps=0)
    with pytest.raises(NonFiniteError):
        simulate(ctrl_psi, osc.f, [np.nan, 0.0], steps=3)
    with pytest.raises(NonFiniteError, match="plant returned NaN"):
        simulate(ctrl_psi, lambda x, u: np.array([np.nan, 0.0]), [0.0, 0.0], steps=3)


@pytest.mark.parametrize("module", ["model", "sliding", "examples"])
def test_module_doctests(module):
    mod = importlib.import_module(f"rhsc_nonlinear.{module}")
    failed, attempted = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
    assert attempted > 0 and failed == 0
