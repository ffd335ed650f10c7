"""UKF and UKF-SLAM (algorithm 5): the UKF equals the Kalman filter on a linear model, weights of
the scaled unscented transform by hand, the PD repair, and noise-free SLAM checks."""

import math

import numpy as np
import pytest

from applications.lane_change import estimation as S
from applications.lane_change import model as M
from applications.lane_change import track as T
from invsets.errors import DimensionError, ParameterError


def test_weights_by_hand():
    # λ = α²(n + κ) - n = 0.25·5 - 6 = -4.75, n + λ = 1.25
    wm, wc, g = S.sigma_weights(6, 0.5, 2.0, -1.0)
    assert math.isclose(wm[0], -4.75 / 1.25) and math.isclose(wc[0], -3.8 + 1 - 0.25 + 2)
    assert np.allclose(wm[1:], 1 / 2.5) and math.isclose(g, 0.5 * math.sqrt(5))
    assert math.isclose(wm.sum(), 1.0)
    wm, _, _ = S.sigma_weights(66)
    assert math.isclose(wm[0], (0.25 * 65 - 66) / (0.25 * 65), rel_tol=1e-12)  # -3.06
    assert math.isclose(wm[0], -3.0615, abs_tol=1e-4)
    with pytest.raises(ParameterError):
        S.sigma_weights(1, 0.5, 2.0, -1.0)  # n + κ = 0


def _kf(x, P, A, B, u, Q, H, R, z):
    x, P = A @ x + B @ u, A @ P @ A.T + Q
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    return x + K @ (z - H @ x), (np.eye(len(x)) - K @ H) @ P


@pytest.mark.parametrize("seed", range(3))
def test_ukf_equals_kalman_filter_on_a_linear_model(seed):
    rng = np.random.default_rng(seed)
    n, m, p = 6, 2, 3
    A = np.eye(n) + 0.1 * rng.standard_normal((n, n))
    B, H = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    Q, R = np.diag(rng.uniform(0.01, 0.1, n)), np.diag(rng.uniform(0.1, 0.5, p))
    x0, P0 = rng.standard_normal(n), np.diag(rng.uniform(0.5, 2, n))
    ukf = S.UKF(x0, P0)  # α = 0.5, κ = -1: negative central weights
    x, P = x0.copy(), P0.copy()
    for _ in range(10):
        u, z = rng.standard_normal(m), rng.standard_normal(p)
        ukf.predict(lambda xx, uu: A @ xx + B @ uu, u, Q)
        ukf.update(lambda xx: H @ xx, z, R)
        x, P = _kf(x, P, A, B, u, Q, H, R, z)
        assert np.allclose(ukf.x, x, atol=1e-9) and np.allclose(ukf.P, P, atol=1e-9)


def test_psd_repair():
    S_ = np.array([[1.0, 2.0], [2.0, 1.0]])  # eigenvalues 3, -1
    L, rep = S.psd_factor(S_)
    assert rep and np.all(np.linalg.eigvalsh(L @ L.T) > 0)
    assert np.allclose(L @ L.T, [[1.5, 1.5], [1.5, 1.5]], atol=1e-9)  # the clipped part
    L, rep = S.psd_factor(np.diag([4.0, 1.0]))
    assert not rep and np.allclose(L, np.diag([2.0, 1.0]))


def _drive(cones, steps, rng_range=200.0, x0=(-5.0, 0.0, 0.0, 0.0, 10.0, 0.0), delta=0.0):
    x = np.array(x0)
    plant = M.RK4Plant()
    slam = S.UKFSLAM(M.euler_step, x)
    u = None
    counts = []
    for _ in range(steps):
        z, _ = T.lidar_scan(x, cones, rng_range)
        slam.step(u, x, z)
        counts.append(slam.n_landmarks)
        u = np.array([0.0, delta])
        x = plant(x, u)
    return slam, x, counts


def test_slam_noise_free_no_duplicates():
    cones = np.array([[0.0, -1.5], [0.0, 1.5], [8.0, -1.2], [8.0, 1.8], [15.0, -2.0], [15.0, 1.0]])
    slam, x, counts = _drive(cones, 15, delta=0.02)
    assert counts[0] == 6 and counts[-1] == 6  # seen again at every scan, never duplicated
    assert slam.associations.count(-1) == 6 and len(slam.associations) == 6 * 15
    err = np.linalg.norm(slam.landmarks - cones, axis=1)  # created in the order of the scan
    assert err.max() < 0.05
    assert np.all(np.linalg.eigvalsh(slam.cov) > 0) and slam.repairs == 0
    assert np.allclose(slam.cov, slam.cov.T, atol=0)


def test_slam_limited_range_maps_late_cones():
    cones = np.array([[0.0, -1.5], [0.0, 1.5], [30.0, -1.5], [30.0, 1.5]])
    slam, _, counts = _drive(cones, 20, rng_range=20.0)
    assert counts[0] == 2 and counts[-1] == 4
    assert np.linalg.norm(slam.landmarks[2:] - cones[2:], axis=1).max() < 0.05


def test_new_landmark_covariance_by_first_order_hand_computation():
    """Pose at the origin, heading 0, Σˣˣ = diag(σ²): a return 10 m ahead gives
    Σ_m ≈ Σ_XY + Ω + 10² σ_ψ² e_y e_yᵀ (the unscented transform adds only small terms)."""
    P0 = np.diag([1e-4, 1e-4, 1e-6, 1e-6, 1e-6, 1e-6])
    slam = S.UKFSLAM(M.euler_step, [0, 0, 0, 0, 10, 0], P0)
    slam.augment(np.array([10.0, 0.0]))
    assert np.allclose(slam.landmarks[0], [10.0, 0.0], atol=1e-3)
    Pm = slam.landmark_covariances()[0]
    expect = np.diag([1e-4 + 0.01, 1e-4 + 0.01 + 100 * 1e-6])
    assert np.allclose(Pm, expect, rtol=1e-3, atol=1e-7)
    # cross-covariance to the vehicle: E[(X - X̂)(m_x - m̂_x)] = σ_X²
    assert math.isclose(slam.cov[0, 6], 1e-4, rel_tol=1e-6)
    assert math.isclose(slam.cov[2, 7], 10 * 1e-6, rel_tol=1e-3)


def test_bad_arguments():
    with pytest.raises(DimensionError):
        S.UKFSLAM(M.euler_step, [0, 0, 0])
    with pytest.raises(ParameterError):
        S.UKFSLAM(M.euler_step, [0, 0, 0, 0, 10, 0], gate=0)
    with pytest.raises(ParameterError):
        S.UKFSLAM(M.euler_step, [0, 0, 0, 0, 10, 0], cross="other")
