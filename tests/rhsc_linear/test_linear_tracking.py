"""TrackingRHSC (rhsc_linear/tracking.py): single steps, QP sizes, back ends, DPP, errors.

References: hand-derived values for the SISO example (4.29)-(4.34) and the
independent cvxpy formulation of the same problem (built from the thesis'
equations, not from the assembled matrices).
"""

import dataclasses

import numpy as np
import pytest

from invsets import Polytope
from invsets.errors import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    InvsetsError,
    NonFiniteError,
)
from rhsc_linear import (
    ConfigurationError,
    StepResult,
    TrackingRHSC,
    offset_weight_matrix,
)


# -- hand-derived steps ----------------------------------------------------------------------------
def test_first_step_reaches_the_surface(siso_reduced, siso_augmented):
    # From x = 0 the equivalent control (4.8) puts x_{k+1} on the surface of r = 0.5:
    # s_1 = G B u - H r = 0.35 u - 0.2 = 0  =>  u = 4/7, and S = 0, r~ = r: the optimal cost is 0.
    for ctrl in (siso_reduced, siso_augmented):
        res = ctrl.step([0.0, 0.0], 0.5)
        assert res.solver_status == "Solved" and res.status == "optimal"
        assert res.optimal and not res.fallback and res.admissible
        assert res.u[0] == pytest.approx(4 / 7, abs=1e-6)
        assert res.r_tilde[0] == pytest.approx(0.5, abs=1e-7)
        assert abs(res.cost) < 1e-8
        assert res.x_pred.shape == (6, 2) and res.u_pred.shape == (5, 1)
        np.testing.assert_allclose(res.x_pred[1], [0.0, 0.4], atol=1e-6)  # B u = (0, 0.7 * 4/7)


def test_steady_state_is_kept(siso_reduced):
    # x~ = N r with N = (1, 0.6), u~ = M r with M = 0.44/0.7 (from x = A x + B u, y = x1; eq. 4.18)
    res = siso_reduced.step([0.5, 0.3], 0.5)
    assert res.u[0] == pytest.approx(0.5 * 0.44 / 0.7, abs=1e-6)
    np.testing.assert_allclose(res.x_pred, np.tile([0.5, 0.3], (6, 1)), atol=1e-6)
    assert abs(res.cost) < 1e-8


def test_offset_cost_when_reference_is_infeasible(siso_reduced):
    # SISO 𝒴ˢˢ = [-1, 1] (steady input 0.6286 r in [-1, 1], steady state (r, 0.6 r) in X):
    # from the steady state x = (1, 0.6) and r = 2 the best plan stays there, cost ||T (1 - 2)||_1 =
    # H = 0.4
    res = siso_reduced.step([1.0, 0.6], 2.0)
    assert res.optimal
    assert res.r_tilde[0] == pytest.approx(1.0, abs=1e-6)
    assert res.cost == pytest.approx(0.4, abs=1e-6)


def test_qp_sizes_counted_by_hand(siso_reduced, siso_augmented, mimo_reduced, mimo_augmented):
    # variables: x_{k+1..k+N} (nN) + u (mN) [+ r~ (m)] + t (m); equalities: dynamics nN;
    # inequalities: U rows * N + X rows * (N-1) + terminal rows + 2m (1-norm).
    # SISO: n = 2, m = 1, N = 5, |U| = 2, |X| = 4, |𝒮̄| = 6, |𝒯| = 12 (thesis 4.4.1)
    s = siso_reduced.qp_size
    assert (s.variables, s.equalities, s.inequalities) == (16, 10, 2 * 5 + 4 * 4 + 6 + 2)
    s = siso_augmented.qp_size
    assert (s.variables, s.equalities, s.inequalities) == (17, 10, 2 * 5 + 4 * 4 + 12 + 2)
    # MIMO: n = 3, m = 2, N = 10, |U| = 4, |X| = 6, |𝒮̄| = 8, |𝒯| = 16 (thesis 4.4.2)
    s = mimo_reduced.qp_size
    assert (s.variables, s.equalities, s.inequalities) == (52, 30, 4 * 10 + 6 * 9 + 8 + 4)
    s = mimo_augmented.qp_size
    assert (s.variables, s.equalities, s.inequalities) == (54, 30, 4 * 10 + 6 * 9 + 16 + 4)
    assert str(siso_reduced.qp_size) == "16 variables, 44 constraints (10 eq + 34 ineq)"


def test_terminal_sets_have_the_thesis_counts(
    siso_reduced, siso_augmented, mimo_reduced, mimo_augmented
):
    assert siso_reduced.terminal_set.n_facets == 6 and siso_augmented.terminal_set.n_facets == 12
    assert mimo_reduced.terminal_set.n_facets == 8 and mimo_augmented.terminal_set.n_facets == 16


# -- the cvxpy formulation and the back ends -------------------------------------------------------
@pytest.mark.parametrize(
    "name", ["siso_reduced", "siso_augmented", "mimo_reduced", "mimo_augmented"]
)
def test_cvxpy_problem_is_dpp(name, request):
    model = request.getfixturevalue(name).cvxpy_problem
    assert model.problem.is_dpp()
    assert model.problem.is_qp() or model.problem.is_dcp()


def _states(ctrl, k, seed):
    """k states in 0.9 x the terminal set (feasible for the QP: the terminal law keeps them)."""
    rng = np.random.default_rng(seed)
    V = np.asarray(ctrl.terminal_set.vertices)[:, : ctrl.n]
    w = rng.dirichlet(np.ones(len(V)), size=k)
    return 0.9 * w @ V


@pytest.mark.parametrize("name", ["siso_reduced", "siso_augmented", "mimo_reduced"])
def test_backends_solve_the_same_problem(name, request):
    ctrl = request.getfixturevalue(name)
    dpp = ctrl.with_settings(backend="cvxpy")
    rebuild = ctrl.with_settings(backend="cvxpy-rebuild")
    seed = 7
    print("seed", seed)
    rng = np.random.default_rng(seed)
    for x in _states(ctrl, 4, seed):
        r = rng.uniform(-0.6, 0.6, ctrl.m)
        a, b, c = ctrl.step(x, r), dpp.step(x, r), rebuild.step(x, r)
        assert a.solver_status == "Solved" and b.solver_status == "optimal"
        assert c.solver_status == "optimal"
        assert a.status == b.status == c.status == "optimal"
        # the optimal value is unique: compare it with cvxpy's objective (the thesis' cost, built
        # separately)
        assert a.cost == pytest.approx(dpp.cvxpy_problem.problem.value, abs=1e-7)
        assert a.cost == pytest.approx(c.cost, abs=1e-7)
        np.testing.assert_allclose(a.u, b.u, atol=1e-5)
        np.testing.assert_allclose(b.u, c.u, atol=1e-6)


def test_cost_is_the_thesis_cost(siso_augmented):
    # (4.22)/(4.24): ||S_{k+1}||_F^2 + ||T (r~ - r)||_1 recomputed from the plan
    res = siso_augmented.step([0.2, -0.1], -0.4)
    d = siso_augmented.design
    S = res.x_pred[1:] @ np.asarray(d.G).T - np.asarray(d.H) @ res.r_tilde
    assert res.cost == pytest.approx(
        float(np.sum(S**2) + 0.4 * abs(res.r_tilde[0] + 0.4)), abs=1e-12
    )
    assert res.optimal


# -- offset weight (remark 4.2) --------------------------------------------------------------------
def test_offset_weight_choices(mimo):
    d = mimo.design
    np.testing.assert_array_equal(offset_weight_matrix("H", d), np.diag([0.7, 1.0]))
    np.testing.assert_array_equal(offset_weight_matrix("I", d), np.eye(2))
    np.testing.assert_array_equal(offset_weight_matrix(3.0, d), 3 * np.eye(2))
    with pytest.raises(AssumptionError, match="non-singular"):
        offset_weight_matrix([[1.0, 2.0], [2.0, 4.0]], d)
    with pytest.raises(ConfigurationError):
        offset_weight_matrix("Q", d)
    with pytest.raises(NonFiniteError):
        offset_weight_matrix([[np.nan, 0], [0, 1]], d)
    with pytest.raises(DimensionError):
        offset_weight_matrix(np.eye(3), d)


def test_identity_offset_weight_changes_the_cost(siso, siso_reduced):
    ctrl_I = TrackingRHSC(
        siso.design, siso.X, siso.U, 5, offset_weight="I", terminal_set=siso_reduced.terminal_set
    )
    # from the steady state (1, 0.6) with r = 2: offset cost 1 * |1 - 2| = 1 with T = I (0.4 with T
    # = H)
    assert ctrl_I.step([1.0, 0.6], 2.0).cost == pytest.approx(1.0, abs=1e-6)


# -- immutability ----------------------------------------------------------------------------------
def test_controller_and_result_are_immutable(siso_reduced):
    with pytest.raises(AttributeError):
        siso_reduced.N = 3
    res = siso_reduced.step([0.0, 0.0], 0.5)
    assert isinstance(res, StepResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.status = "x"
    with pytest.raises(ValueError):
        res.u[0] = 1.0
    with pytest.raises(ValueError):
        res.x_pred[0, 0] = 1.0


# -- bad input -------------------------------------------------------------------------------------
def test_bad_constructor_arguments(siso, siso_reduced):
    d, X, U = siso.design, siso.X, siso.U
    with pytest.raises(TypeError):
        TrackingRHSC((siso.A, siso.B, siso.C), X, U, 5)
    with pytest.raises(DimensionError):
        TrackingRHSC(d, Polytope.box([-1] * 3, [1] * 3), U, 5)
    with pytest.raises(DimensionError):
        TrackingRHSC(d, X, X, 5)
    with pytest.raises(ConfigurationError):
        TrackingRHSC(d, X, U, 0)
    with pytest.raises(ConfigurationError):
        TrackingRHSC(d, X, U, 2.5)
    with pytest.raises(ConfigurationError, match="formulation"):
        TrackingRHSC(d, X, U, 5, formulation="full")
    with pytest.raises(AssumptionError, match="origin"):
        TrackingRHSC(d, Polytope.box([0.1, -1], [1, 1]), U, 5)
    with pytest.raises(AssumptionError, match="origin"):
        TrackingRHSC(
            d, Polytope.box([0.1, -1], [1, 1]), U, 5, terminal_set=siso_reduced.terminal_set
        )
    with pytest.raises(DimensionError, match="R\\^3"):
        TrackingRHSC(d, X, U, 5, formulation="augmented", terminal_set=siso_reduced.terminal_set)
    with pytest.raises(EmptySetError):
        TrackingRHSC(d, X, U, 5, terminal_set=Polytope([[1, 0], [-1, 0]], [-1, -1]))
    with pytest.raises(TypeError):
        TrackingRHSC(d, X, U, 5, terminal_set=np.eye(2))
    with pytest.raises(TypeError):
        TrackingRHSC(d, X, U, 5, settings={"max_iter": 3})


def test_bad_step_arguments(siso_reduced, mimo_reduced):
    c = siso_reduced
    with pytest.raises(DimensionError):
        c.step([0.0, 0.0, 0.0], 0.5)
    with pytest.raises(DimensionError):
        c.step([0.0, 0.0], [0.5, 0.5])
    with pytest.raises(NonFiniteError):
        c.step([np.nan, 0.0], 0.5)
    with pytest.raises(NonFiniteError):
        c.step([0.0, 0.0], np.inf)
    with pytest.raises(DimensionError):
        c.step("ab", 0.5)
    with pytest.raises(TypeError):
        c.step([0.0, 0.0], 0.5, previous="last time")
    with pytest.raises(DimensionError, match="plan"):
        c.step([0.0, 0.0], 0.5, previous=mimo_reduced.step([0, 0, 0], [0, 0]))
    with pytest.raises(InvsetsError):  # every error above is one of the family
        c.step([0.0], 0.5)
