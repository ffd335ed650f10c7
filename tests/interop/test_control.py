"""python-control at the boundary (issue 16): StateSpace in, StateSpace out, sign conventions.

References come from outside the code under test: the thesis' counts of section 4.4.1 (𝒯: 12
inequalities / 20 vertices, 𝒮̄: 6 / 6), python-control's own ``dlqr``, ``dcgain`` and
``poles``, and hand-derived facts about the SISO example (eq. 4.29-4.34): its transfer function
0.35 / (z² - 2.3 z + 1.52) has no finite zero, so the equivalent closed loop (4.8) has the
poles ρ = 0.6 (the sliding polynomial z - ρ) and 0 (deadbeat onto the surface).
"""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

control = pytest.importorskip("control")

from invsets import (  # noqa: E402
    AssumptionError,
    InvsetsError,
    Polytope,
    SlidingDesign,
    examples,
    invariant_sliding_domain,
    max_positive_invariant,
    n_step_controllable_set,
    one_step_controllable_set,
    pre_set,
    reduced_invariant_sliding_domain,
)
from invsets.errors import ArgumentTypeError  # noqa: E402
from invsets.interop import (  # noqa: E402
    discrete_system,
    gain_from_control,
    gain_to_control,
    is_statespace,
    sliding_closed_loop,
    to_statespace,
)

A = np.array([[0.7, 0.5], [-0.8, 1.6]])
B = np.array([[0.0], [0.7]])
C = np.array([[1.0, 0.0]])
X = Polytope.box([-1, -1], [1, 1])
U = Polytope.box([-1], [1])


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tolerance-stop notes of 𝒯, 𝒮̄ (documented behaviour)
        yield


def siso(dt=0.1, D=0.0):
    return control.ss(A, B, C, D, dt)


# -- the Done-when line ---------------------------------------------------------------------------


def test_statespace_through_sliding_design_gives_the_thesis_counts():
    d = SlidingDesign(siso(0.1), [[-0.6, 1.0]])
    T = invariant_sliding_domain(d, X, U)
    Sbar = reduced_invariant_sliding_domain(d, X, U)
    assert (T.n_facets, T.n_vertices) == (12, 20)  # thesis 4.4.1
    assert (Sbar.n_facets, Sbar.n_vertices) == (6, 6)
    assert d.dt == 0.1
    np.testing.assert_allclose(d.G, [[0.1, 0.5]], atol=1e-12)  # thesis: G = [0.1 0.5], H = 0.4
    np.testing.assert_allclose(d.H, [[0.4]], atol=1e-12)


def test_continuous_time_is_refused_with_a_hint():
    with pytest.raises(AssumptionError, match=r"continuous-time.*sys\.sample\(Ts\).*c2d"):
        SlidingDesign(siso(0), [[-0.6, 1.0]])
    with pytest.raises(AssumptionError, match="dt=None"):
        SlidingDesign(siso(None), [[-0.6, 1.0]])


def test_dt_true_is_read_as_one_and_the_design_equals_the_matrix_one():
    d = SlidingDesign(siso(True), alphas=[[-0.6, 1.0]])
    ref = SlidingDesign(A, B, C, [[-0.6, 1.0]])
    assert d.dt == 1.0 and ref.dt is None
    for name in ("G", "H", "K", "L", "Kbar", "N", "M"):
        np.testing.assert_array_equal(getattr(d, name), getattr(ref, name))


def test_nonzero_D_is_refused():
    with pytest.raises(AssumptionError, match="feedthrough D"):
        SlidingDesign(siso(0.1, D=0.5), [[-0.6, 1.0]])


def test_a_discretised_continuous_system_goes_through_the_assumption_checks():
    # (s + 3) / ((s + 1)(s + 2)) sampled with ZOH at 0.1: relative degree 1, and its zero
    # (near e^(-0.3) = 0.74) is inside the unit circle: minimum phase
    sysc = control.ss([[0, 1], [-2, -3]], [[0], [1]], [[3, 1]], 0)
    d = SlidingDesign(sysc.sample(0.1), [[1.0]])
    assert d.dt == pytest.approx(0.1) and d.relative_degrees == (1,)
    assert abs(d.zeros[0]) < 1 and abs(d.zeros[0] - np.exp(-0.3)) < 0.05
    # the ZOH double integrator has the sampling zero z = -1 exactly (T²(z + 1) / (2 (z - 1)²)):
    # not minimum phase, refused by assumption 4.1 whatever the period
    dbl = control.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0).sample(0.2)
    with pytest.raises(AssumptionError, match="minimum phase"):
        SlidingDesign(dbl, [[1.0]])


def test_bad_argument_combinations_are_named():
    s = siso()
    with pytest.raises(ArgumentTypeError, match="too many positional"):
        SlidingDesign(s, B, C, [[-0.6, 1.0]])
    with pytest.raises(ArgumentTypeError, match="missing argument"):
        SlidingDesign(s)
    with pytest.raises(ArgumentTypeError, match="control.ss"):
        SlidingDesign(control.tf([0.35], [1, -2.3, 1.52], 0.1), [[-0.6, 1.0]])
    with pytest.raises(ArgumentTypeError, match="needs A, B, C"):
        SlidingDesign(A, B)
    assert issubclass(ArgumentTypeError, InvsetsError)


def test_duck_typed_statespace_without_python_control_objects():
    class Plant:  # any object with A, B, C, D, dt
        def __init__(self):
            self.A, self.B, self.C, self.D, self.dt = A, B, C, np.zeros((1, 1)), 0.05

    assert is_statespace(Plant()) and not is_statespace(A)
    d = SlidingDesign(Plant(), [[-0.6, 1.0]])
    assert d.dt == 0.05
    np.testing.assert_allclose(d.K, SlidingDesign(A, B, C, [[-0.6, 1.0]]).K)


def test_discrete_system_reports_shapes_and_period():
    s = discrete_system(siso(0.25))
    assert s.dt == 0.25 and s.A.shape == (2, 2) and s.D.shape == (1, 1)
    assert not s.A.flags.writeable
    with pytest.raises(AssumptionError, match="dt must be"):
        discrete_system(type("S", (), dict(A=A, B=B, C=C, D=[[0.0]], dt=-1.0))())


# -- set functions --------------------------------------------------------------------------------


def test_set_functions_accept_a_statespace():
    Ad = np.array([[0.5, 1.0], [0.0, 0.5]])
    sa = control.ss(Ad, np.zeros((2, 1)), np.eye(2), 0, 0.1)
    O1 = max_positive_invariant(sa, X)
    assert O1.equals(max_positive_invariant(Ad, X)) and O1.n_facets == 6  # docstring example
    # the exact engine reads the StateSpace's matrix too (it used to get the StateSpace itself)
    assert max_positive_invariant(sa, X, exact=True).equals(O1)
    Ai, Bi = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0], [1.0]])
    si = control.ss(Ai, Bi, [[1.0, 0.0]], 0, True)
    Us = Polytope.box([-0.5], [0.5])
    P = pre_set(si, None, X, U=Us)
    # by hand: {|x1 + x2| <= 1, |x2| <= 1.5} (exists |u| <= 0.5 with |x2 + u| <= 1)
    assert P.equals(Polytope([[1, 1], [-1, -1], [0, 1], [0, -1]], [1, 1, 1.5, 1.5]))
    assert one_step_controllable_set(si, None, X, X, Us).equals(one_step_controllable_set(Ai, Bi, X, X, Us))
    assert n_step_controllable_set(si, None, X, X, Us, 2).equals(n_step_controllable_set(Ai, Bi, X, X, Us, 2))
    with pytest.raises(ArgumentTypeError, match="already gives B"):
        pre_set(si, Bi, X, U=Us)
    with pytest.raises(AssumptionError, match="continuous-time"):
        max_positive_invariant(control.ss(Ad, np.zeros((2, 1)), np.eye(2), 0), X)


# -- results back as StateSpace -------------------------------------------------------------------


def test_equivalent_closed_loop_tracks_with_the_sliding_pole():
    d = SlidingDesign(siso(0.1), [[-0.6, 1.0]])
    cl = sliding_closed_loop(d)
    assert cl.dt == 0.1 and control.isdtime(cl, strict=True)
    assert float(np.squeeze(control.dcgain(cl))) == pytest.approx(1.0, abs=1e-12)  # y settles at r~
    np.testing.assert_allclose(np.sort(np.abs(control.poles(cl))), [0.0, 0.6], atol=1e-7)
    # simulate the StateSpace with python-control: y follows r~ = 0.5 as e+ = ρ e after one step
    t, y = control.forced_response(cl, T=np.arange(12) * 0.1, U=0.5 * np.ones(12), X0=[0.0, 0.0])
    e = np.asarray(y).ravel() - 0.5
    np.testing.assert_allclose(e[3:], 0.6 * e[2:-1], atol=1e-12)


def test_sliding_closed_loop_conserves_s():
    d = SlidingDesign(A, B, C, [[-0.6, 1.0]])
    cl = sliding_closed_loop(d, "sliding", dt=0.1)
    np.testing.assert_allclose(d.G @ cl.A, d.G, atol=1e-12)  # G (A + B K̄) = G (4.13)-(4.14)
    assert cl.dt == 0.1
    assert sliding_closed_loop(d).dt is True  # no dt known: python-control's "discrete"


def test_to_statespace_round_trip_and_models():
    s = to_statespace(A, B, C, dt=0.1)
    back = discrete_system(s)
    np.testing.assert_array_equal(back.A, A)
    np.testing.assert_array_equal(back.C, C)
    d = SlidingDesign(s, [[-0.6, 1.0]])
    plant = to_statespace(d)
    assert plant.dt == 0.1 and np.array_equal(plant.B, B)
    ex = examples.siso()
    assert to_statespace(ex).dt is True and np.array_equal(to_statespace(ex).A, ex.A)
    with pytest.raises(AssumptionError, match="continuous"):
        to_statespace(A, B, C, dt=0)


# -- controllers and the sign convention ----------------------------------------------------------


def test_dlqr_sign_convention_against_python_control():
    from rhsc_linear import dlqr

    Q, R = np.diag([1.0, 2.0]), np.array([[0.5]])
    Kc, Sc, _ = control.dlqr(A, B, Q, R)  # python-control: u = -Kc x
    Kt, Pt = dlqr(A, B, Q, R)  # toolkit: u = Kt x
    np.testing.assert_allclose(Kt, -Kc, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Kt, gain_from_control(Kc), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(gain_to_control(Kt), Kc, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Pt, Sc, rtol=1e-9)
    # both laws give the same, stable closed loop A + B Kt = A - B Kc
    assert np.max(np.abs(np.linalg.eigvals(A + B @ Kt))) < 1
    Ks, _ = dlqr(siso(0.1), Q, R)  # python-control's call form dlqr(sys, Q, R)
    np.testing.assert_allclose(Ks, Kt, rtol=1e-12)


def test_controllers_accept_a_statespace():
    from rhsc_linear import TrackingMPC, TrackingRHSC

    ex = examples.siso()
    s = siso(0.1)
    Q, R = np.eye(2), np.eye(1)
    ref = TrackingMPC(ex.A, ex.B, ex.C, ex.X, ex.U, 5, Q, R, 100.0)
    for m in (TrackingMPC(s, ex.X, ex.U, 5, Q, R, 100.0),
              TrackingMPC(s, X=ex.X, U=ex.U, N=5, Q=Q, R=R, T=100.0),
              TrackingMPC(s, ex.X, ex.U, N=5, Q=Q, R=R, T=100.0)):
        assert m.dt == 0.1
        assert m.terminal_set.equals(ref.terminal_set)
        np.testing.assert_allclose(m.step([0.0, 0.0], 0.5).u, ref.step([0.0, 0.0], 0.5).u, atol=1e-7)
    np.testing.assert_allclose(m.K, -control.dlqr(s, Q, R)[0], rtol=1e-9)
    assert pickle.loads(pickle.dumps(m)).dt == 0.1
    with pytest.raises(AssumptionError, match="c2d"):
        TrackingMPC(siso(0), ex.X, ex.U, 5, Q, R, 1.0)
    with pytest.raises(ArgumentTypeError, match="missing"):
        TrackingMPC(s, ex.X, ex.U, 5, Q)
    with pytest.raises(ArgumentTypeError, match=r"SlidingDesign\(sys, alphas\)"):
        TrackingRHSC(s, ex.X, ex.U, 5)
    rh = TrackingRHSC(SlidingDesign(s, ex.alphas), ex.X, ex.U, 5)
    assert rh.dt == 0.1
    res = rh.step([0.0, 0.0], 0.5)
    np.testing.assert_allclose(res.u, [0.5714], atol=1e-4)  # TrackingRHSC's docstring value


def test_mimo_equivalent_closed_loop_decouples_with_unit_dc_gain():
    # section 4.4.2: y1 has relative degree 2 (polynomial z - 0.3), y2 relative degree 1; on the
    # surface each error obeys its own polynomial, so the DC gain from r~ to y is the identity
    ex = examples.mimo()
    d = SlidingDesign(control.ss(ex.A, ex.B, ex.C, np.zeros((2, 2)), 0.05), ex.alphas)
    np.testing.assert_allclose(d.G, [[-0.3, 1, 0], [0, 0, 1]], atol=1e-12)  # thesis (4.41)
    cl = sliding_closed_loop(d)
    np.testing.assert_allclose(control.dcgain(cl), np.eye(2), atol=1e-10)
    assert cl.dt == 0.05 and cl.ninputs == 2 and cl.noutputs == 2
    # the pole 0.3 of the sliding polynomial of y1 is among the closed-loop poles
    assert np.min(np.abs(control.poles(cl) - 0.3)) < 1e-7


def test_bind_statespace_args_rules():
    from invsets.interop.control import bind_statespace_args

    names = ["X", "U", "N", "Q", "R", "T"]
    full = ["X", "U", "N", "Q", "R", "T"]
    assert bind_statespace_args("f", full + [None, None], names, 2) == full  # all by position
    assert bind_statespace_args("f", [None, None] + full, names, 2) == full  # all by keyword
    assert bind_statespace_args("f", ["X", "U", "N", None, None, "Q", "R", "T"], names, 2) == full
    with pytest.raises(ArgumentTypeError, match="each once"):
        bind_statespace_args("f", ["X", None, "X2", "U", "N", "Q", "R", "T"], names, 2)
    with pytest.raises(ArgumentTypeError, match="missing argument.*T"):
        bind_statespace_args("f", ["X", "U", "N", "Q", "R", None, None, None], names, 2)


def test_simulate_takes_a_statespace_plant():
    """rhsc_core.simulate with a StateSpace as the plant runs the same loop as with (A, B);
    continuous time is refused with the c2d hint (a StateSpace is callable: it used to be
    called as x_next = plant(x, u) and failed inside python-control)."""
    from rhsc_core import simulate
    from rhsc_linear import TrackingRHSC

    ex = examples.siso()
    ctrl = TrackingRHSC(ex.design, ex.X, ex.U, 5)
    r = np.r_[np.full(6, 0.5), np.full(6, -0.5)]
    a = simulate(ctrl, siso(0.1), np.zeros(2), r)
    b = simulate(ctrl, (ex.A, ex.B), np.zeros(2), r)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.all_optimal and a.x[1, 1] == pytest.approx(0.4, abs=1e-6)  # B u_0 = 0.7 * 4/7
    with pytest.raises(AssumptionError, match="c2d"):
        simulate(ctrl, siso(0), np.zeros(2), r)
    # a TransferFunction is callable too: refused with the hint to convert, not called
    with pytest.raises(ArgumentTypeError, match="control.ss"):
        simulate(ctrl, control.ss2tf(siso(0.1)), np.zeros(2), r)
