"""The AUV model of chapter 5 against independent routes (energy, rotation matrices, hand values)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from applications.auv.model import (  # noqa: I001
    AUVParameters,
    _inner_loops,
    RK4Plant,
    added_coriolis,
    continuous,
    continuous_jacobians,
    euler_jacobians,
    euler_step,
    quaternion_rates,
    rigid_body_coriolis,
    roll_angle,
    roll_feedback,
    rotation,
)
from invsets.errors import DimensionError, ParameterError

SEED = 20261217


def _unit_quaternion(rng):
    q = rng.standard_normal(4)
    return q / np.linalg.norm(q)


def test_coriolis_matrices_do_no_work():
    # (5.20) and Fossen's C_RB are skew-symmetric: ν' C(ν) ν = 0 (passivity), for any ν
    rng = np.random.default_rng(SEED)
    prm = AUVParameters()
    for _ in range(20):
        nu = rng.standard_normal(6)
        CA, CRB = added_coriolis(nu), rigid_body_coriolis(nu, prm.mass, prm.inertia)
        np.testing.assert_allclose(CA, -CA.T, atol=0)
        assert abs(nu @ CA @ nu) < 1e-12 and abs(nu @ CRB @ nu) < 1e-12


def test_energy_balance_without_inputs():
    # with the inner loops off and τ = 0: d/dt ½ ν'(M+M_A)ν = -ν' D_A ν (Coriolis does no work)
    prm = AUVParameters(kp_surge=0.0, kp_roll=0.0, kd_roll=0.0, surge_des=0.0)
    rng = np.random.default_rng(SEED + 1)
    Mt = np.array(prm.M) + np.array(prm.MA)
    for _ in range(10):
        x = np.concatenate([rng.standard_normal(3), _unit_quaternion(rng), rng.standard_normal(6)])
        nu_dot = continuous(x, [0.0, 0.0], prm)[7:]
        nu = x[7:]
        assert nu @ (Mt * nu_dot) == pytest.approx(-nu @ (np.array(prm.DA) * nu), rel=1e-12)


def test_rotation_matrix_matches_scipy():
    # (5.4) with scalar-first quaternions = scipy's rotation of [ε1 ε2 ε3 ε0] (scalar last)
    rng = np.random.default_rng(SEED + 2)
    for _ in range(10):
        q = _unit_quaternion(rng)
        R = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
        np.testing.assert_allclose(rotation(q), R, atol=1e-14)


def test_quaternion_kinematics_against_rotation_matrix_exponential():
    # q̇ = J2(q) ω (5.5) with a constant body rate: R(q(t)) = R(q0) expm(S(ω) t), an independent route
    rng = np.random.default_rng(SEED + 3)
    q0, w = _unit_quaternion(rng), rng.standard_normal(3)
    t = 2.0
    sol = solve_ivp(lambda _t, q: quaternion_rates(q, w), (0, t), q0, rtol=1e-12, atol=1e-12)
    qT = sol.y[:, -1]
    S = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    np.testing.assert_allclose(rotation(qT), rotation(q0) @ expm(S * t), atol=1e-9)
    assert np.linalg.norm(qT) == pytest.approx(1.0, abs=1e-9)


def test_roll_angle_of_a_pure_roll():
    # (5.11): q = [cos φ/2, sin φ/2, 0, 0] is a rotation by φ about the body x axis
    for phi in (-2.5, -0.3, 0.0, 0.7, 3.0):
        assert roll_angle([math.cos(phi / 2), math.sin(phi / 2), 0, 0]) == pytest.approx(phi, abs=1e-14)


@pytest.mark.parametrize("theta", [0.0, 30.0, 70.5, -64.8])
def test_roll_feedback_against_scipy_euler_angles(theta):
    # an attitude built from ZYX angles (ψ, θ, φ) by scipy: "euler" returns φ (5.11), "tilt"
    # returns cos θ · φ, which is sin-free only in level flight; the swap φ -> φ ± 180° with
    # θ -> 180° - θ is the same attitude and the same angle mod 2π
    for psi, phi in ((45.0, 20.0), (-120.0, -150.0), (10.0, 0.0)):
        x, y, z, w = Rotation.from_euler("ZYX", [psi, theta, phi], degrees=True).as_quat()
        q = [w, x, y, z]
        assert math.degrees(roll_feedback(q, "euler")) == pytest.approx(phi, abs=1e-9)
        assert roll_feedback(q, "euler") == roll_angle(q)
        want = math.cos(math.radians(theta)) * math.radians(phi)
        assert roll_feedback(q, "tilt") == pytest.approx(want, abs=1e-12)


def test_tilt_roll_variant_selected_by_the_parameters():
    with pytest.raises(ParameterError, match="roll"):
        AUVParameters(roll="body")
    # the inner loop feeds back cos θ · φ: at θ = 60° half the (5.11) angle
    x_, y_, z_, w_ = Rotation.from_euler("ZYX", [0.0, 60.0, 10.0], degrees=True).as_quat()
    x = np.zeros(13)
    x[3:7] = [w_, x_, y_, z_]
    tilt = _inner_loops(x, AUVParameters(roll="tilt"))[1]
    euler = _inner_loops(x, AUVParameters())[1]
    assert euler == pytest.approx(-4.0 * math.radians(10.0), rel=1e-12)
    assert tilt == pytest.approx(0.5 * euler, rel=1e-12)


@pytest.mark.parametrize("perturbed,roll", [(False, "euler"), (True, "euler"), (False, "tilt")])
def test_analytic_jacobians_against_central_differences(perturbed, roll):
    prm = AUVParameters(roll=roll)
    prm = prm.perturbed() if perturbed else prm
    rng = np.random.default_rng(SEED + 4)
    for _ in range(5):
        x = np.concatenate([rng.standard_normal(3), _unit_quaternion(rng), rng.standard_normal(6)])
        u = rng.standard_normal(2)
        A, B = euler_jacobians(x, u, prm)
        h = 1e-6
        An = np.array([(euler_step(x + h * e, u, prm) - euler_step(x - h * e, u, prm)) / (2 * h)
                       for e in np.eye(13)]).T
        Bn = np.array([(euler_step(x, u + h * e, prm) - euler_step(x, u - h * e, prm)) / (2 * h)
                       for e in np.eye(2)]).T
        np.testing.assert_allclose(A, An, atol=1e-8)
        np.testing.assert_allclose(B, Bn, atol=1e-8)
        # the inputs are body accelerations (5.2): only the pitch and yaw rates move
        Ac, Bc = continuous_jacobians(x, u, prm)
        np.testing.assert_array_equal(Bc[11:], np.eye(2))
        assert not np.any(Bc[:11])


def test_plant_surge_settles_at_the_hand_computed_speed_and_keeps_unit_quaternion():
    # (5.9) with k = -10, ẋ_des = 1 and damping 2/(M+M_A) = 2/3 on a straight run:
    # 0 = -(2/3) ẋ - 10 (ẋ - 1)  ->  ẋ = 10 / (10 + 2/3) = 0.9375 m/s (G5.3's "≈ 0.94")
    prm = AUVParameters()
    plant = RK4Plant(prm)
    x = np.array([1.0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    for _ in range(50):
        x = plant(x, [0.0, 0.0])
    assert x[7] == pytest.approx(10 / (10 + 2 / 3), abs=1e-6)
    np.testing.assert_allclose(x[1:3], 0.0, atol=1e-12)  # straight along X
    # turning with inputs: |q| stays 1 within 1e-9 (renormalised after every 10 ms RK4 step)
    for k in range(30):
        x = plant(x, [3.0 * math.sin(k), -2.0])
        assert abs(np.linalg.norm(x[3:7]) - 1) <= 1e-9


def test_plant_rk4_converges_to_a_fine_solution():
    # RK4 at 10 ms vs scipy at tight tolerances over one controller sample (inner loops held 10 ms,
    # so compare against a held-loop reference with the same 10 ms zero-order hold)
    prm = AUVParameters()
    rng = np.random.default_rng(SEED + 5)
    x0 = np.concatenate([[0, 0, 0], _unit_quaternion(rng), 0.5 * rng.standard_normal(6)])
    u = np.array([1.0, -0.5])
    x_ref = x0.copy()
    for _ in range(10):
        inner = _inner_loops(x_ref, prm)
        sol = solve_ivp(lambda _t, z: continuous(z, u, prm, inner), (0, prm.dt), x_ref, rtol=1e-12, atol=1e-12)
        x_ref = sol.y[:, -1]
        x_ref[3:7] /= np.linalg.norm(x_ref[3:7])
    # fourth order: the gap is the RK4 truncation error, O(dt^4) over the sample (~1e-7 here)
    np.testing.assert_allclose(RK4Plant(prm)(x0, u), x_ref, atol=2e-6)


def test_parameter_errors():
    with pytest.raises(DimensionError):
        AUVParameters(M=(1.0, 2.0))
    with pytest.raises(ParameterError):
        RK4Plant(AUVParameters(Ts=0.105))
    p = AUVParameters().perturbed()
    assert (p.ca_scale, p.da_scale) == (0.0, 1.5)
