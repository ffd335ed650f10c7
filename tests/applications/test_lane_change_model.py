"""Vehicle model of chapter 7 against independent routes: hand-computed tyre forces (table 7.2),
central differences, a steady-state turn solved by bisection here, scipy's ODE solver."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from applications.lane_change import model as M
from invsets.errors import DimensionError, NonFiniteError, ParameterError

P = M.VehicleParameters()


def test_table_7_2_values():
    assert (P.M, P.Iz, P.lf, P.lr) == (1830.59, 3477.0, 1.1521, 1.6929)
    assert (P.Bf, P.Cf, P.Df, P.Ef) == (6.3846, 1.5606, 4538.5, -0.56)
    assert (P.Br, P.Cr, P.Dr, P.Er) == (13.2436, 1.5749, 3248.5, 0.4480)
    assert math.isclose(P.lf + P.lr, 2.845)  # the Azera's wheelbase 112.0 in = 2.845 m


def test_tyre_force_by_hand():
    # α = 0.05 rad at the front, written out step by step
    ba = 6.3846 * 0.05
    q = (1 + 0.56) * ba - 0.56 * math.atan(ba)
    hand = 2 * 4538.5 * math.sin(1.5606 * math.atan(q))
    assert math.isclose(float(M.tyre_force(0.05, P.Bf, P.Cf, P.Df, P.Ef)), hand, rel_tol=1e-13)
    assert math.isclose(hand, 4274.5, rel_tol=1e-4)  # ≈ 4.27 kN
    # cornering stiffness at α = 0 is 2 B C D (per axle); the peak force is 2 D (C > 1)
    for B, C, D, E in ((P.Bf, P.Cf, P.Df, P.Ef), (P.Br, P.Cr, P.Dr, P.Er)):
        assert math.isclose(
            float(M.tyre_force_derivative(0.0, B, C, D, E)), 2 * B * C * D, rel_tol=1e-12
        )
        a = np.linspace(0, 0.6, 60001)
        assert math.isclose(float(np.max(M.tyre_force(a, B, C, D, E))), 2 * D, rel_tol=1e-6)
    assert math.isclose(2 * P.Df, 9077.0) and math.isclose(2 * P.Dr, 6497.0)


def test_tyre_derivative_against_differences():
    for a in (-0.3, -0.05, 0.0, 0.02, 0.2):
        h = 1e-6
        fd = (
            M.tyre_force(a + h, P.Br, P.Cr, P.Dr, P.Er)
            - M.tyre_force(a - h, P.Br, P.Cr, P.Dr, P.Er)
        ) / (2 * h)
        assert math.isclose(
            float(M.tyre_force_derivative(a, P.Br, P.Cr, P.Dr, P.Er)), fd, rel_tol=1e-6
        )


def test_straight_line_deceleration_by_hand():
    # δ = 0, no yaw or sideslip: only (7.10) acts: F_x = -½·1.225·0.2838·2.348·10² - 186.8897
    Fx = -0.5 * 1.225 * 0.2838 * 2.348 * 100 - 186.8897
    d = M.continuous([3.0, 1.0, 0.0, 0.0, 10.0, 0.0], [0.0, 0.0])
    assert np.allclose(d, [10.0, 0.0, 0.0, 0.0, Fx / 1830.59, 0.0], atol=1e-12)
    assert math.isclose(Fx / 1830.59, -0.1243885, rel_tol=1e-6)
    # a heading of 90° turns the velocity into +Y (7.1)-(7.2)
    d = M.continuous([0.0, 0.0, math.pi / 2, 0.0, 10.0, 1.0], [0.5, 0.0])
    assert np.allclose(d[:2], [-1.0, 10.0], atol=1e-12)


def _invert(B, C, D, E, F):
    lo, hi = 0.0, 0.15  # the rising branch
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        val = 2 * D * math.sin(C * math.atan((1 - E) * B * mid + E * math.atan(B * mid)))
        lo, hi = (mid, hi) if val < F else (lo, mid)
    return 0.5 * (lo + hi)


def test_steady_state_turn():
    """A 40 m circle at 10 m/s: the axle forces from the moment and force balance by hand, the
    slip angles by bisection on (7.7), then ẏ and δ from (7.8)-(7.9); (7.4) and (7.6) must
    vanish."""
    vx, R = 10.0, 40.0
    r = vx / R
    L = P.lf + P.lr
    Fyr = P.M * vx * r * P.lf / L  # from ṙ = 0 and v̇y = 0 (δ small, cos δ solved below)
    ar = _invert(P.Br, P.Cr, P.Dr, P.Er, Fyr)
    vy = P.lr * r - ar * vx  # (7.9)
    # front: cos δ · F_yf = M vx r lr / L, α_f = δ - (vy + lf r)/vx: fixed point in δ
    delta = 0.0
    for _ in range(100):
        Fyf = P.M * vx * r * P.lr / L / math.cos(delta)
        delta = _invert(P.Bf, P.Cf, P.Df, P.Ef, Fyf) + (vy + P.lf * r) / vx
    d = M.continuous([0, 0, 0, r, vx, vy], [0.0, delta])
    assert abs(d[3]) < 1e-9 and abs(d[5]) < 1e-9
    assert 0.05 < delta < 0.1  # ≈ L/R = 0.071 plus understeer


@pytest.mark.parametrize("seed", range(5))
def test_jacobians_against_central_differences(seed):
    rng = np.random.default_rng(seed)
    x = np.array(
        [
            rng.uniform(-10, 60),
            rng.uniform(-2, 4),
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.6, 0.6),
            rng.uniform(5, 15),
            rng.uniform(-1, 1),
        ]
    )
    u = np.array([rng.uniform(-1, 1), rng.uniform(-0.4, 0.4)])
    A, B = M.continuous_jacobians(x, u)
    h = 1e-6
    An = np.column_stack(
        [(M.continuous(x + h * e, u) - M.continuous(x - h * e, u)) / (2 * h) for e in np.eye(6)]
    )
    Bn = np.column_stack(
        [(M.continuous(x, u + h * e) - M.continuous(x, u - h * e)) / (2 * h) for e in np.eye(2)]
    )
    assert np.allclose(A, An, rtol=1e-5, atol=1e-5)
    assert np.allclose(B, Bn, rtol=1e-5, atol=1e-5)
    Ad, Bd = M.euler_jacobians(x, u)
    assert np.allclose(Ad, np.eye(6) + 0.1 * An, atol=1e-6) and np.allclose(Bd, 0.1 * Bn, atol=1e-6)


def test_euler_step_is_7_11():
    x, u = np.array([0.0, 0.0, 0.1, 0.2, 10.0, 0.3]), [0.2, 0.05]
    assert np.allclose(M.euler_step(x, u), x + 0.1 * M.continuous(x, u), atol=0, rtol=0)


def test_rk4_plant_against_scipy():
    x0, u = np.array([-10.0, 0.0, 0.0, 0.0, 10.0, 0.0]), [0.3, 0.1]
    trace = [x0]
    plant = M.RK4Plant(trace=trace)
    x1 = plant(x0, u)
    assert len(trace) == 11 and np.array_equal(trace[-1], x1)
    sol = solve_ivp(lambda t, x: M.continuous(x, u), (0, 0.1), x0, rtol=1e-12, atol=1e-12)
    assert np.allclose(x1, sol.y[:, -1], atol=1e-8)
    # Euler at 0.1 s differs (first order)
    assert np.max(np.abs(M.euler_step(x0, u) - x1)) > 1e-4


def test_footprint_by_hand():
    c = M.footprint([1.0, 2.0, math.pi / 2, 0, 10, 0])
    front = P.lf + (4.92 - 2.845) / 2  # 2.18960
    rear = P.lr + (4.92 - 2.845) / 2
    assert math.isclose(front, 2.1896) and math.isclose(rear, 2.7304)
    assert np.allclose(c[0], [1.0 - 0.9295, 2.0 + front])
    assert np.allclose(c[2], [1.0 + 0.9295, 2.0 - rear])


def test_bad_input():
    with pytest.raises(DimensionError, match="6 entries"):
        M.continuous([0, 0, 0], [0, 0])
    with pytest.raises(NonFiniteError):
        M.continuous([0, 0, 0, 0, 10, np.nan], [0, 0])
    with pytest.raises(ParameterError, match="G7.13"):
        M.continuous([0, 0, 0, 0, 0.5, 0], [0, 0])
    with pytest.raises(ParameterError, match="multiple"):
        M.VehicleParameters(dt=0.03)
    with pytest.raises(ParameterError):
        M.VehicleParameters(M=-1.0)
