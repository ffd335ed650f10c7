"""The wrong answers of issue 10 stay fixed: far references, solver failures named as
infeasibility, non-invariant terminal sets, references a terminal set was not built for."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from invsets import Polytope, examples
from invsets.errors import AssumptionError
from rhsc_core import TerminalSetWarning, simulate
from rhsc_linear import TrackingMPC, TrackingRHSC, best_feasible_output
from rhsc_nonlinear import RHSC, DifferenceOperator
from rhsc_nonlinear.examples import oscillator_model, oscillator_rhsc


@pytest.fixture(scope="module")
def siso():
    return examples.siso()


@pytest.fixture(scope="module")
def controllers(siso):
    n, m = siso.B.shape
    return {
        "(4.23)": TrackingRHSC(siso.design, siso.X, siso.U, siso.N),
        "(4.22)": TrackingRHSC(siso.design, siso.X, siso.U, siso.N, "augmented"),
        "(2.27)": TrackingMPC(siso.A, siso.B, siso.C, siso.X, siso.U, siso.N, np.eye(n),
                              np.eye(m), 100.0),
    }


@pytest.mark.parametrize("r", [1e17, -1e20, 1e300, -1e17])
@pytest.mark.parametrize("eq", ["(4.23)", "(4.22)", "(2.27)"])
def test_far_references_end_at_the_best_feasible_output(r, eq, siso, controllers):
    # (4.28): the best feasible setpoint, an LP over the steady outputs (independent of the QP)
    y_best = best_feasible_output(siso.design, siso.X, siso.U, [r], np.asarray(siso.design.H))
    assert abs(abs(y_best[0]) - 1.0) < 1e-9  # |y| <= 1 at steady state: ±1
    cl = simulate(controllers[eq], (siso.A, siso.B), [0, 0], np.full(80, r))
    assert cl.all_optimal, cl.statuses
    assert cl.y[-1, 0] == pytest.approx(y_best[0], abs=1e-3)
    assert cl.constraint_violation(siso.X, siso.U) <= 1e-6
    assert np.isfinite(cl.cost).all() or abs(r) > 1e200


def test_oscillator_far_reference_is_not_infeasible():
    osc = examples.oscillator()
    ctrl = oscillator_rhsc(terminal=False)  # 𝒮 is built for r = 0.8; this test is about r
    res = ctrl.step([0.0, 0.0], 1e12)
    assert res.status != "infeasible" and res.admissible and not res.fallback
    assert "clipped" in res.message
    lo, hi = ctrl.output_range()
    assert (lo[0], hi[0]) == pytest.approx((-1.0, 1.0), abs=1e-9)  # y = x1 over [-1, 1]^2
    sim = simulate(ctrl, osc.f, [0.0, 0.0], 1e12, steps=40)
    assert sim.all_admissible and np.all(sim.u >= -1e-9) and np.all(sim.u <= 5 + 1e-9)
    assert set(sim.statuses) == {"optimal"}
    assert sim.y_final[0] > 0.9  # pushed toward the boundary x1 = 1 of 𝒳


def test_linear_non_invariant_terminal_set_is_refused(siso):
    # X itself is not invariant under A + B K̄ (its corners leave it)
    with pytest.raises(AssumptionError, match="not invariant") as info:
        TrackingRHSC(siso.design, siso.X, siso.U, siso.N, terminal_set=siso.X)
    assert "largest violation" in str(info.value)
    with pytest.warns(TerminalSetWarning, match="largest violation"):
        c = TrackingRHSC(siso.design, siso.X, siso.U, siso.N, terminal_set=siso.X,
                         terminal_check="warn")
    assert c.terminal_set_check.invariance_violation > 0.1
    assert c.terminal_set_check.method == "exact certificate" and not c.terminal_set_check.certified
    # the controller's own 𝒮̄ passes (invariant up to its tolerance 1e-6)
    good = TrackingRHSC(siso.design, siso.X, siso.U, siso.N)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        again = TrackingRHSC(siso.design, siso.X, siso.U, siso.N, terminal_set=good.terminal_set)
    assert again.terminal_set_check.ok and again.terminal_set_check.invariance_violation < 1e-5
    # an exactly invariant set is certified
    small = TrackingRHSC(siso.design, siso.X, siso.U, siso.N, terminal_set=0.5 * good.terminal_set)
    assert small.terminal_set_check.ok


def test_mpc_non_invariant_terminal_set_is_refused(siso):
    n, m = siso.B.shape
    W = Polytope.box([-1, -1, -1], [1, 1, 1])  # 𝒳 × [-1, 1] for w = [x; θ]: not invariant
    with pytest.raises(AssumptionError, match="not invariant"):
        TrackingMPC(siso.A, siso.B, siso.C, siso.X, siso.U, siso.N, np.eye(n), np.eye(m), 100.0,
                    terminal_set=W)


def test_nonlinear_non_invariant_terminal_set_warns_with_its_violation():
    osc = examples.oscillator()
    with pytest.warns(TerminalSetWarning, match="largest violation") as rec:
        c = RHSC(oscillator_model(osc), [DifferenceOperator.first_order(osc.rho, "thesis")],
                 osc.X, osc.U, osc.N, terminal_set=osc.X, reference=[osc.r])
    assert "sampled" in str(rec[0].message)
    chk = c.terminal_set_check
    assert not chk.ok and max(chk.invariance_violation, chk.constraint_violation) > 1e-3
    with pytest.raises(AssumptionError):
        RHSC(oscillator_model(osc), [DifferenceOperator.first_order(osc.rho, "thesis")],
             osc.X, osc.U, osc.N, terminal_set=osc.X, reference=[osc.r], terminal_check="raise")


def test_reference_outside_what_the_terminal_set_was_built_for_warns():
    osc = examples.oscillator()
    ctrl = oscillator_rhsc()  # 𝒮 for r = 0.8
    assert ctrl.terminal_set_check.ok  # the thesis' 𝒮 passes the sampled check
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctrl.step([0.0, 0.0])  # r = 0.8: no warning
    with pytest.warns(TerminalSetWarning, match=r"built for r = \[0.8\]"):
        sim = simulate(ctrl, osc.f, [0.0, 0.0], -0.5, steps=3)
    assert sim.steps == 3
