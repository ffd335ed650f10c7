"""The chapter-6 engine model (6.1)-(6.17): equilibrium, Jacobians, relative degrees, units.

Reference values are derived by hand (arithmetic in the comments), not by the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from applications.engine import model as M
from applications.engine import scenario as S
from invsets.errors import DimensionError, NonFiniteError, ParameterError
from rhsc_nonlinear import RHSC, DifferenceOperator, RelativeDegreeError


def test_idle_equilibrium_by_hand():
    # T_e = 0 (G6.1): mdot_ao = beta0 sigma0 w / (H_l (eta0 + eta1 w))
    #   = 7 * 14.7 * 125 / (42.5e6 * (0.3 - 0.0375)) = 12862.5 / 11156250 = 1.152941e-3 kg/s
    x, u = M.idle_equilibrium(125.0, 14.7, 650.0)
    assert M.air_flow(x[0], x[1]) == pytest.approx(12862.5 / 11156250, rel=1e-12)
    # (6.3) at w = 125: P2 = -0.1636*15625 - 7.093*125 - 1750 = -5192.875,
    # P1 = 0.0029*15625 - 0.4033*125 + 85.38 = 80.28, P0 = 0.165625 - 0.2625 - 0.2719 = -0.368775;
    # at m_a = 8.4e-4: eta = -5192.875*7.056e-7 + 80.28*8.4e-4 + 0.368775 = 0.4325461
    assert M.eta_vol(8.4e-4, 125.0) == pytest.approx(-5192.875 * 7.056e-7 + 80.28 * 8.4e-4
                                                     + 0.368775, rel=1e-12)
    assert M.eta_vol(8.4e-4, 125.0) == pytest.approx(0.4325461, abs=1e-7)
    # mdot_ao(8.4e-4, 125) = 0.0254*8.4e-4*125*0.4325461 = 1.153634e-3, slightly above the
    # equilibrium flow, so m_a is a little below 8.4e-4 g: 0.8396 g (applications.md: 0.840 g)
    assert 8.3e-4 < x[0] < 8.4e-4 and x[0] == pytest.approx(8.396e-4, rel=1e-3)
    # u: mdot_ai = mdot_ao, mdot_fc = mdot_f = mdot_ao / 14.7,
    # Delta = (650 / cos(0.13 * 1.2) - 600) / 7.5 = (650 / 0.9878566 - 600) / 7.5 = 7.7320
    assert u[0] == pytest.approx(12862.5 / 11156250, rel=1e-12)
    assert u[1] == pytest.approx(12862.5 / 11156250 / 14.7, rel=1e-12)
    assert u[2] == pytest.approx((650 / math.cos(0.156) - 600) / 7.5, rel=1e-12)
    assert u[2] == pytest.approx(7.7320, abs=1e-4)
    # an equilibrium of the Euler map (6.13)
    assert np.all(np.abs(M.f(x, u) - x) <= 1e-12 * np.abs(x) + 1e-15)
    assert M.afr(x) == pytest.approx(14.7, rel=1e-12)


def test_units_and_scales():
    # [S] G6.2: tau_e = 4 pi / w: 0.1005 s at 125 rad/s; Ts / tau_f = 0.016 / 0.06 = 0.2667
    x = np.array([8.4e-4, 125.0, 8e-5, 200.0])
    u = np.array([0.0, 8e-5, 0.0])
    F = M.continuous(x, u)
    # dT/dt = (SI*AI - T) / tau_e with SI = 600 (Delta = 0), AFR = mdot_ao/mdot_f
    afr = 0.0254 * 8.4e-4 * 125 * 0.4325461 / 8e-5
    assert F[3] == pytest.approx((600 * math.cos(0.13 * (afr - 13.5)) - 200) / (4 * math.pi / 125),
                                 rel=1e-6)
    assert F[2] == 0.0 and F[0] == pytest.approx(-0.0254 * 8.4e-4 * 125 * 0.4325461, rel=1e-6)
    # G6.3: with the printed prefactor 0.13, T_exh <= 0.13 * (7.5 * 40 + 600) = 117 degC < 650
    assert M.AI_GAIN_PRINTED * (7.5 * M.U_UP[2] + 600) == pytest.approx(117.0)
    assert M.AI_GAIN * (7.5 * M.U_UP[2] + 600) > S.T_DES


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_jacobians_against_central_differences(seed):
    rng = np.random.default_rng(seed)
    print("seed", seed)
    for _ in range(5):
        x = np.array([rng.uniform(4e-4, 2e-3), rng.uniform(80, 200), rng.uniform(3e-5, 2e-4),
                      rng.uniform(100, 900)])
        u = np.array([rng.uniform(0, 6.3e-3), rng.uniform(0, 4.1e-3), rng.uniform(-10, 40)])
        A, B = M.jacobians(x, u)
        hx = 1e-5 * np.abs(x)  # relative steps: the states differ by 7 orders of magnitude
        hu = 1e-6 * np.array([6.3e-3, 4.1e-3, 50.0])
        Afd = np.column_stack([(M.f(x + hx[j] * np.eye(4)[j], u) - M.f(x - hx[j] * np.eye(4)[j], u))
                               / (2 * hx[j]) for j in range(4)])
        Bfd = np.column_stack([(M.f(x, u + hu[j] * np.eye(3)[j]) - M.f(x, u - hu[j] * np.eye(3)[j]))
                               / (2 * hu[j]) for j in range(3)])
        np.testing.assert_allclose(A, Afd, rtol=1e-6, atol=1e-9 * np.abs(Afd).max())
        np.testing.assert_allclose(B, Bfd, rtol=1e-6, atol=1e-9 * np.abs(Bfd).max())


def test_relative_degrees_by_hand():
    # omega_{k+1} = omega_k + Ts T_e(m_a,k, omega_k)/J: row 1 of B is zero (no input);
    # omega_{k+2} depends on mdot_ai through m_a,k+1: (A B)[1, 0] = Ts^2 dT_e/dm_a / J != 0
    x, u = M.idle_equilibrium()
    A, B = M.jacobians(x, u)
    assert np.all(B[1] == 0.0)
    CAB = (A @ B)[1]
    assert CAB[0] > 0 and CAB[1] == 0 and CAB[2] == 0
    # dT_e/dm_a ~ 9.5e3 N m/kg at idle (applications.md G6.1):
    # (H_l/sigma0)(eta0/w + eta1) d mdot_ao/dm_a
    dTe = (A @ B)[1, 0] / (M.TS ** 2 / M.J)
    assert 8e3 < dTe < 1.1e4
    # mdot_f,k+1 and T_exh,k+1 depend on u_k: relative degree 1; B[2,1] = Ts/tau_f
    assert B[2, 1] == pytest.approx(0.016 / 0.06) and B[3, 2] > 0
    # the decoupling matrix [(AB)[1]; B[2]; B[3]] is diagonal with a nonzero diagonal
    D = np.vstack([(A @ B)[1], B[2], B[3]])
    assert np.count_nonzero(D - np.diag(np.diag(D))) == 0 and np.all(np.diag(D) != 0)


def test_relative_degrees_by_the_toolkit():
    S.make_rhsc(0.9, [1, 1e5, 0.05])  # the operators (6.19) are accepted
    mdl, X, U = M.engine_model(), M.state_set(), M.input_set()
    wrong = [DifferenceOperator((1.0,)), DifferenceOperator((1.0,)), DifferenceOperator((1.0,))]
    with pytest.raises(RelativeDegreeError, match="output 0"):
        RHSC(mdl, wrong, X, U, 4, reference=list(S.REFERENCE))
    wrong2 = [DifferenceOperator.first_order(0.9), DifferenceOperator.first_order(0.9),
              DifferenceOperator((1.0,))]
    with pytest.raises(RelativeDegreeError, match="output 1"):
        RHSC(mdl, wrong2, X, U, 4, reference=list(S.REFERENCE))


def test_equivalent_control_zeroes_the_next_sliding_variable():
    # s_{k+1} of (6.19) by stepping the model twice: rho e1_{k+1} - e1_{k+2}, e2_{k+1}, e3_{k+1}
    rho = 0.9
    x = np.array([8.4e-4, 125.0, 8e-5, 200.0])
    R = S.reference_window(0, x)
    u = M.equivalent_control(x, R[1:3], rho)
    x1 = M.f(x, u)
    x2 = M.f(x1, u)  # omega_{k+2} does not depend on u_{k+1}
    e1 = x1[1] - R[1, 0]
    e2 = x2[1] - R[2, 0]
    assert rho * e1 - e2 == pytest.approx(0.0, abs=1e-9)
    assert x1[2] == pytest.approx(R[1, 1], rel=1e-12)
    assert x1[3] == pytest.approx(R[1, 2], rel=1e-12)


def test_bad_input_errors():
    with pytest.raises(DimensionError):
        M.f([1.0, 2.0], [0.0, 0.0, 0.0])
    with pytest.raises(NonFiniteError):
        M.f([8e-4, np.nan, 8e-5, 200.0], [0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match="positive"):
        M.f([8e-4, 125.0, 0.0, 200.0], [0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match="rho"):
        S.make_rhsc(1.2, [1, 1, 1])
    with pytest.raises(ParameterError, match="positive"):
        S.make_mpc([1, -1, 1], [1, 1, 1])


def test_nearest_real_root_by_hand_and_against_numpy_roots():
    """(m - 1)(m - 2)(m - 3) = m^3 - 6 m^2 + 11 m - 6: nearest roots by hand; m^3 + m has the
    one real root 0; random cubics against numpy.roots (seed printed)."""
    from applications.engine import model as M
    assert M.nearest_real_root(1.0, -6.0, 11.0, -6.0, 2.4) == pytest.approx(2.0, abs=1e-14)
    assert M.nearest_real_root(1.0, -6.0, 11.0, -6.0, -5.0) == pytest.approx(1.0, abs=1e-14)
    assert M.nearest_real_root(1.0, -6.0, 11.0, -6.0, 2.9) == pytest.approx(3.0, abs=1e-14)
    assert M.nearest_real_root(1.0, 0.0, 1.0, 0.0, 7.0) == pytest.approx(0.0, abs=1e-14)
    print("numpy seed 11")
    rng = np.random.default_rng(11)
    for _ in range(2000):
        a, b, c, d = rng.normal(size=4) * 10.0 ** rng.uniform(-3, 3, 4)
        x0 = 3.0 * rng.normal()
        roots = np.roots([a, b, c, d])
        real = roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real
        ref = float(real[np.argmin(np.abs(real - x0))])
        assert M.nearest_real_root(a, b, c, d, x0) == pytest.approx(ref, rel=1e-9, abs=1e-9)
