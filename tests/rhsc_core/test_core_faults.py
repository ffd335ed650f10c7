"""Nothing is lost when a closed loop stops: plant, hook and controller errors and Ctrl-C keep the
steps run so far in ``partial`` (both controller packages, one simulate)."""

from __future__ import annotations

import numpy as np
import pytest

from invsets import examples
from invsets.errors import DimensionError
from rhsc_core import ClosedLoopResult, simulate
from rhsc_linear import TrackingRHSC
from rhsc_nonlinear.examples import oscillator_rhsc


@pytest.fixture(scope="module")
def siso():
    return examples.siso()


@pytest.fixture(scope="module")
def linear(siso):
    return TrackingRHSC(siso.design, siso.X, siso.U, siso.N)


@pytest.fixture(scope="module")
def osc():
    return examples.oscillator()


@pytest.fixture(scope="module")
def nonlinear():
    return oscillator_rhsc()


def _cases(siso, linear, osc, nonlinear):
    lin_plant = lambda x, u: siso.A @ x + siso.B @ u  # noqa: E731
    return [
        ("linear", linear, lin_plant, np.zeros(2), np.full(60, 0.5)),
        ("nonlinear", nonlinear, osc.f, np.zeros(2), None),
    ]


class PlantFault(RuntimeError):
    pass


def _raising(plant, at, exc):
    calls = {"k": 0}

    def f(x, u):
        if calls["k"] == at:
            raise exc
        calls["k"] += 1
        return plant(x, u)

    return f


@pytest.mark.parametrize("which", ["linear", "nonlinear"])
def test_plant_raising_at_step_20_keeps_20_steps(which, siso, linear, osc, nonlinear):
    name, ctrl, plant, x0, r = {c[0]: c for c in _cases(siso, linear, osc, nonlinear)}[which]
    with pytest.raises(PlantFault) as info:
        simulate(ctrl, _raising(plant, 20, PlantFault("sensor bus down")), x0, r, steps=60)
    part = info.value.partial
    assert isinstance(part, ClosedLoopResult) and not part.complete
    assert part.steps == 20 and info.value.step == 20
    assert part.x.shape == (21, 2) and part.u.shape == (20, 1) and len(part.results) == 20
    # the partial run is the same as a complete run of 20 steps
    ref = simulate(ctrl, plant, x0, None if r is None else r[:20], steps=20)
    np.testing.assert_allclose(part.x, ref.x, atol=1e-12)
    np.testing.assert_allclose(part.u, ref.u, atol=1e-12)


@pytest.mark.parametrize("which", ["linear", "nonlinear"])
def test_ctrl_c_at_step_30_keeps_30_steps_and_stays_ctrl_c(which, siso, linear, osc, nonlinear):
    name, ctrl, plant, x0, r = {c[0]: c for c in _cases(siso, linear, osc, nonlinear)}[which]
    with pytest.raises(KeyboardInterrupt) as info:
        simulate(ctrl, _raising(plant, 30, KeyboardInterrupt()), x0, r, steps=60)
    assert type(info.value) is KeyboardInterrupt  # not wrapped: Ctrl-C ends the program as usual
    assert info.value.partial.steps == 30 and info.value.step == 30
    assert all(res.optimal for res in info.value.partial.results)


def test_hook_and_controller_errors_keep_the_steps(siso, linear):
    def measure(x, k):
        if k == 7:
            raise ValueError("estimator diverged")
        return x

    with pytest.raises(ValueError, match="estimator diverged") as info:
        simulate(linear, (siso.A, siso.B), [0, 0], np.full(20, 0.5), measure=measure)
    assert info.value.partial.steps == 7

    class Flaky:
        n, m, p = linear.n, linear.m, linear.p
        output = linear.output

        def __init__(self):
            self.k = 0

        def step(self, x, r, *, u_prev=None, previous=None):
            self.k += 1
            if self.k == 12:
                raise MemoryError("out of memory")
            return linear.step(x, r, previous=previous)

    with pytest.raises(MemoryError) as info:
        simulate(Flaky(), (siso.A, siso.B), [0, 0], np.full(20, 0.5))
    assert info.value.partial.steps == 11

    def reference(k, x_hat, previous):
        return [0.5] if k < 4 else [[0.5, 0.5]]  # wrong shape at k = 4

    with pytest.raises(DimensionError) as info:
        simulate(linear, (siso.A, siso.B), [0, 0], reference, steps=10)
    assert info.value.partial.steps == 4


def test_partial_result_saves_and_loads(tmp_path, siso, linear):
    with pytest.raises(KeyboardInterrupt) as info:
        simulate(linear, _raising(lambda x, u: siso.A @ x + siso.B @ u, 9, KeyboardInterrupt()),
                 [0, 0], np.full(30, 0.5))
    path = info.value.partial.save(tmp_path / "run")
    back = ClosedLoopResult.load(path)
    assert not back.complete and back.steps == 9
    np.testing.assert_array_equal(back.x, info.value.partial.x)
