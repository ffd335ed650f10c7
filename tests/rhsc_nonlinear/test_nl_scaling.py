"""Scaling of the horizon NLP: the same plant with its input in other units gives the same loop.

The plant is the oscillator (3.50) with ``u_phys = s * u`` and 𝒰 = [0, 5/s], finite-difference
Jacobians (no ``f_jac``).  In the NLP's scaled variables ``ũ = u / d_u`` (``d_u`` the half-width
of 𝒰) this problem is the same for every ``s``; only rounding differs (``u * s`` products and
difference quotients, relative 1e-15 .. 1e-10), so the physical inputs and states of the closed
loops agree far below the solver tolerance effects (``ftol = 1e-10`` on a cost of order 1e-2).
Before the scaling, SLSQP stopped after 2 iterations at s = 1e-6 with "optimal" and J = 8.7e-3
(optimum 5.6e-3), and reported "infeasible" at s = 1e6.
"""

from __future__ import annotations

import numpy as np
import pytest

from invsets import Polytope
from rhsc_nonlinear import RHSC, DifferenceOperator, NLPSettings, NonlinearModel, simulate
from rhsc_nonlinear.examples import oscillator_terminal_set

STEPS = 30


def _controller(osc, s, transcription):
    def f(x, u):
        return osc.f(x, np.asarray(u) * s)

    mdl = NonlinearModel(f, lambda x: x[0], 2, 1, 1)
    c = RHSC(
        mdl,
        [DifferenceOperator.first_order(0.8)],
        osc.X,
        Polytope.box([0.0], [5.0 / s]),
        4,
        terminal_set=oscillator_terminal_set(),
        reference=[0.8],
        settings=NLPSettings(transcription=transcription),
    )
    return c, f


@pytest.mark.parametrize("transcription", ["sequential", "simultaneous"])
def test_input_units_do_not_change_the_closed_loop(osc, transcription):
    base_c, base_f = _controller(osc, 1.0, transcription)
    base = simulate(base_c, base_f, [0.0, 0.0], steps=STEPS)
    assert base.all_admissible
    for s in (1e-4, 1e4):
        c, f = _controller(osc, s, transcription)
        first = c.step([0.0, 0.0])
        assert first.status == "optimal"
        assert first.cost == pytest.approx(base.results[0].cost, rel=1e-6)
        sim = simulate(c, f, [0.0, 0.0], steps=STEPS)
        assert sim.statuses == base.statuses
        # tolerance: rounding only (module docstring); 1e-7 leaves room for the solver's ftol
        np.testing.assert_allclose(sim.u * s, base.u, atol=1e-7)
        np.testing.assert_allclose(sim.x, base.x, atol=1e-7)


def test_extreme_units_first_step(osc):
    """The audit's reproducer: s = 1e-6 and 1e6 reach the optimum J = 5.6e-3 at [0, 0]."""
    base = _controller(osc, 1.0, "sequential")[0].step([0.0, 0.0])
    for s in (1e-6, 1e6):
        r = _controller(osc, s, "sequential")[0].step([0.0, 0.0])
        assert r.status == "optimal", (s, r.status, r.message)
        assert r.cost == pytest.approx(base.cost, rel=1e-6)
        assert r.u[0] * s == pytest.approx(base.u[0], abs=1e-7)
