"""Unscented Kalman filtering and the UKF-SLAM of algorithm 5 (section 7.3.2, (7.27)-(7.50)).

* :func:`sigma_weights`, :func:`sigma_points` -- the scaled unscented transform: with
  ``λ = α²(n + κ) - n``, ``γ = √(n + λ) = α√(n + κ)``, ``w_m⁰ = λ/(n + λ)``,
  ``w_c⁰ = w_m⁰ + 1 - α² + β``, ``wⁱ = 1/(2(n + λ))``.  Table 7.2's ``α = 0.5, κ = -1`` make the
  central weights negative (``w_m⁰ = -3.8`` for ``n = 6``), so a covariance assembled from
  the sigma points need not be positive definite.
* **Positive definiteness** (the method asked for by issue 13): every covariance is symmetrised
  after each prediction and update, and the factor of (7.29) is a Cholesky factor of the
  symmetrised matrix; if that fails (an indefinite matrix), :func:`psd_factor` uses the
  eigen-decomposition with the eigenvalues clipped at ``1e-12 · max(trace/n, 1e-300)`` (the
  nearest positive semidefinite matrix in the Frobenius norm, lifted to definite) and counts
  the repair in :attr:`UKFSLAM.repairs`.  The noise-free course needs no repair.
* :class:`UKF` -- a plain UKF (prediction and update) for a fixed state dimension; on a linear
  model it equals the Kalman filter (``tests/applications/test_lane_change_estimation.py``).
* :class:`UKFSLAM` -- algorithm 5 for the car: line 3 the UKF prediction of the vehicle block
  (7.28)-(7.31) with ``Θ``; line 4 (map prediction) skipped, the map is static (section 7.4.3);
  line 5 the vehicle measurement ``y = x + φ`` by the linear Kalman update (section 7.4.3,
  ``g(x) = x``); lines 6-13 for each LIDAR return: data association with the nearest
  *hypothetical* landmark (the inverse of (7.16) at the current estimate) and, when none lies
  within ``gate`` (G7.6, 1 m), state augmentation, otherwise the full-state UKF update
  (7.44)-(7.50) with ``h^j`` (7.16).

Substitutes (``/work/shared/applications.md`` 3.7): G7.5 covariances, G7.6 the threshold, G7.7 a
new landmark's mean, covariance and cross-covariances by the unscented transform of the inverse
of (7.16) over the vehicle block and ``Ω``; the measurement that created a landmark is not used
a second time in an update (that would count it twice).  The cross-covariance between vehicle
and map after the prediction: (7.43) keeps it at ``k - 1`` (``cross="thesis"``); the default
``cross="linearised"`` propagates it with the statistical linearisation ``P_{x⁺x} Σˣˣ⁻¹`` of the
unscented prediction, which is what the full-state UKF prediction would give for a linear ``f``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from invsets.errors import DimensionError, NonFiniteError, ParameterError

from .track import landmark_from_measurement

__all__ = [
    "UT_PARAMETERS",
    "sigma_weights",
    "sigma_points",
    "psd_factor",
    "unscented_transform",
    "UKF",
    "UKFSLAM",
    "NOISE",
]

#: table 7.2: α, β, κ
UT_PARAMETERS = (0.5, 2.0, -1.0)

#: G7.5 (from table 7.1): measurement Φ, LIDAR Ω, process Θ; Σ₀ = Φ
NOISE = dict(
    Phi=np.diag([0.02**2, 0.02**2, math.radians(0.1) ** 2, 1e-3**2, 0.01**2, 0.01**2]),
    Omega=0.1**2 * np.eye(2),
    Theta=np.diag([0.01**2, 0.01**2, 1e-3**2, 1e-2**2, 1e-2**2, 1e-2**2]),
)


def sigma_weights(n: int, alpha: float = 0.5, beta: float = 2.0, kappa: float = -1.0):
    """``(w_m, w_c, γ)`` of the scaled unscented transform for dimension ``n``.

    >>> wm, wc, g = sigma_weights(6)
    >>> [round(float(v), 12) for v in (wm[0], wc[0], wm[1], g)]
    [-3.8, -1.05, 0.4, 1.11803398875]
    """
    if n < 1:
        raise DimensionError(f"the unscented transform needs n >= 1, got {n}")
    c = alpha * alpha * (n + kappa)
    if not (c > 0 and math.isfinite(c)):
        raise ParameterError(
            f"α²(n + κ) must be > 0 for the sigma points, got α={alpha}, κ={kappa}, n={n}"
        )
    lam = c - n
    wm = np.full(2 * n + 1, 0.5 / c)
    wm[0] = lam / c
    wc = wm.copy()
    wc[0] += 1.0 - alpha * alpha + beta
    return wm, wc, math.sqrt(c)


def psd_factor(S) -> tuple[np.ndarray, bool]:
    """``(L, repaired)`` with ``L Lᵀ`` = the symmetrised ``S`` (Cholesky), or, if that is not
    positive definite, the eigenvalue-clipped repair described in the module docstring."""
    S = 0.5 * (S + S.T)
    try:
        return np.linalg.cholesky(S), False
    except np.linalg.LinAlgError:
        w, V = np.linalg.eigh(S)
        floor = 1e-12 * max(float(np.trace(S)) / len(S), 1e-300)
        w = np.maximum(w, floor)
        return V * np.sqrt(w), True


def sigma_points(mean, cov, gamma: float) -> tuple[np.ndarray, bool]:
    """``2n + 1`` sigma points (rows) ``[μ, μ + γ Lᵢ, μ - γ Lᵢ]`` (7.29)-(7.30)."""
    L, rep = psd_factor(np.asarray(cov, dtype=float))
    mean = np.asarray(mean, dtype=float)
    return np.vstack([mean, mean + gamma * L.T, mean - gamma * L.T]), rep


def unscented_transform(g: Callable, mean, cov, params=UT_PARAMETERS):
    """``(mean, cov, cross)`` of ``g`` over ``N(mean, cov)``: ``cross`` = ``E[(x - μ)(g - ḡ)ᵀ]``.

    ``g`` maps the rows of a sigma-point array (``(2n+1) × n``) to rows of outputs.
    """
    n = len(mean)
    wm, wc, gamma = sigma_weights(n, *params)
    chi, _ = sigma_points(mean, cov, gamma)
    Y = np.asarray(g(chi), dtype=float).reshape(2 * n + 1, -1)
    ym = wm @ Y
    dY = Y - ym
    dX = chi - chi[0]
    return ym, (wc[:, None] * dY).T @ dY, (wc[:, None] * dX).T @ dY


def _sym(S):
    return 0.5 * (S + S.T)


class UKF:
    """A plain unscented Kalman filter for a fixed dimension (the vehicle-block filter of
    (7.28)-(7.31), (7.36)-(7.42)).  ``f(x, u)`` and ``h(x)`` act on single states."""

    def __init__(self, x0, P0, params=UT_PARAMETERS) -> None:
        self.x = np.array(x0, dtype=float)
        self.P = _sym(np.array(P0, dtype=float))
        if self.P.shape != (len(self.x), len(self.x)):
            raise DimensionError(f"P0 must be {len(self.x)}×{len(self.x)}, got {self.P.shape}")
        self.params = params

    def predict(self, f: Callable, u, Q) -> None:
        g = lambda chi: np.array([f(c, u) for c in chi])  # noqa: E731
        self.x, P, _ = unscented_transform(g, self.x, self.P, self.params)
        self.P = _sym(P + Q)

    def update(self, h: Callable, z, R) -> None:
        g = lambda chi: np.array([np.atleast_1d(h(c)) for c in chi])  # noqa: E731
        zm, S, Pxz = unscented_transform(g, self.x, self.P, self.params)
        S = S + R
        K = np.linalg.solve(S.T, Pxz.T).T
        self.x = self.x + K @ (np.atleast_1d(z) - zm)
        self.P = _sym(self.P - K @ S @ K.T)


def _h_landmark(chi, j):
    """(7.16) at the rows of ``chi`` for landmark ``j``: body-frame ``[Δx, Δy]``."""
    X, Y, psi = chi[:, 0], chi[:, 1], chi[:, 2]
    mx, my = chi[:, 6 + 2 * j], chi[:, 7 + 2 * j]
    c, s = np.cos(psi), np.sin(psi)
    dx, dy = mx - X, my - Y
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy])


class UKFSLAM:
    """Algorithm 5 (see the module docstring): the state ``[x (6), m (2 n_m)]`` grows with the map.

    Parameters
    ----------
    f : callable
        ``f(x, u)`` the vehicle's discrete model (7.11) (the Euler model with ``u = [a, δ]``).
    x0, P0 : the initial estimate and its covariance (G7.4, G7.5: ``Σ₀ = Φ``).
    Theta, Phi, Omega : process, vehicle-measurement and LIDAR covariances (G7.5).
    gate : float
        Association threshold (G7.6): a return whose hypothetical landmark is farther than this
        from every landmark of the map creates a new one.
    cross : {"linearised", "thesis"}
        Vehicle-map cross-covariance after the prediction (see the module docstring).
    """

    def __init__(
        self,
        f: Callable,
        x0,
        P0=None,
        *,
        Theta=None,
        Phi=None,
        Omega=None,
        gate: float = 1.0,
        params=UT_PARAMETERS,
        cross: str = "linearised",
    ) -> None:
        self.f = f
        self.mean = np.array(x0, dtype=float)
        if self.mean.shape != (6,):
            raise DimensionError(f"x0 must be the 6 vehicle states, got shape {self.mean.shape}")
        if not np.all(np.isfinite(self.mean)):
            raise NonFiniteError("x0 contains NaN or inf")
        self.Theta = NOISE["Theta"] if Theta is None else np.asarray(Theta, dtype=float)
        self.Phi = NOISE["Phi"] if Phi is None else np.asarray(Phi, dtype=float)
        self.Omega = NOISE["Omega"] if Omega is None else np.asarray(Omega, dtype=float)
        self.cov = _sym(self.Phi.copy() if P0 is None else np.array(P0, dtype=float))
        for name, M, k in (
            ("Theta", self.Theta, 6),
            ("Phi", self.Phi, 6),
            ("Omega", self.Omega, 2),
            ("P0", self.cov, 6),
        ):
            if M.shape != (k, k):
                raise DimensionError(f"{name} must be {k}×{k}, got {M.shape}")
        if not (gate > 0):
            raise ParameterError(f"the association threshold must be > 0 m, got {gate}")
        if cross not in ("linearised", "thesis"):
            raise ParameterError(f"cross must be 'linearised' or 'thesis', got {cross!r}")
        self.gate, self.params, self.cross = float(gate), params, cross
        self.repairs = 0
        self.associations: list[int] = []  # landmark index of every return (-1: new)

    # -- views -------------------------------------------------------------------------
    @property
    def n_landmarks(self) -> int:
        return (len(self.mean) - 6) // 2

    @property
    def vehicle(self) -> np.ndarray:
        return self.mean[:6].copy()

    @property
    def landmarks(self) -> np.ndarray:
        return self.mean[6:].reshape(-1, 2).copy()

    def landmark_covariances(self) -> np.ndarray:
        """``n_m × 2 × 2`` marginal covariances of the landmarks."""
        idx = 6 + 2 * np.arange(self.n_landmarks)
        return np.array([self.cov[i : i + 2, i : i + 2] for i in idx]).reshape(-1, 2, 2)

    # -- algorithm 5 -------------------------------------------------------------------
    def predict(self, u) -> None:
        """Line 3: the unscented prediction of the vehicle block with ``u_{k-1}`` and ``Θ``."""
        x, Pxx = self.mean[:6], self.cov[:6, :6]
        wm, wc, gamma = sigma_weights(6, *self.params)
        chi, rep = sigma_points(x, Pxx, gamma)
        self.repairs += rep
        Y = np.array([self.f(c, u) for c in chi])
        xm = wm @ Y
        dY = Y - xm
        self.cov[:6, :6] = _sym((wc[:, None] * dY).T @ dY + self.Theta)
        if self.cross == "linearised" and self.n_landmarks:
            Pyx = (wc[:, None] * dY).T @ (chi - chi[0])
            A = np.linalg.solve(Pxx.T, Pyx.T).T  # statistical linearisation of f
            Pxm = A @ self.cov[:6, 6:]
            self.cov[:6, 6:] = Pxm
            self.cov[6:, :6] = Pxm.T
        self.mean[:6] = xm

    def update_vehicle(self, y) -> None:
        """Line 5: ``y = x + φ`` (``g(x) = x``), the linear Kalman update on the full state."""
        y = np.asarray(y, dtype=float)
        P = self.cov
        S = P[:6, :6] + self.Phi
        K = np.linalg.solve(S, P[:6, :]).T  # (n̄ × 6): P Hᵀ S⁻¹, S symmetric
        self.mean = self.mean + K @ (y - self.mean[:6])
        self.cov = _sym(P - K @ S @ K.T)

    def associate(self, z) -> tuple[int, float]:
        """Nearest landmark to the hypothetical one of the return ``z``: ``(index, distance)``
        (``(-1, inf)`` for an empty map)."""
        if self.n_landmarks == 0:
            return -1, math.inf
        hyp = landmark_from_measurement(self.mean, z)
        d = np.hypot(*(self.landmarks - hyp).T)
        j = int(np.argmin(d))
        return j, float(d[j])

    def augment(self, z) -> None:
        """Add a landmark initialised from the return ``z`` (G7.7)."""
        n_bar = len(self.mean)
        mu = np.concatenate([self.mean[:6], z])
        P = np.zeros((8, 8))
        P[:6, :6] = self.cov[:6, :6]
        P[6:, 6:] = self.Omega

        def g(chi):
            X, Y, psi, zx, zy = chi[:, 0], chi[:, 1], chi[:, 2], chi[:, 6], chi[:, 7]
            c, s = np.cos(psi), np.sin(psi)
            return np.column_stack([X + c * zx - s * zy, Y + s * zx + c * zy])

        m, Pmm, cross = unscented_transform(g, mu, P, self.params)
        Pxm = cross[:6]  # E[(x - x̂)(m - m̂)ᵀ]
        G = np.linalg.solve(self.cov[:6, :6], Pxm).T  # (2 × 6): m ≈ m̂ + G (x - x̂) + ...
        new_rows = G @ self.cov[:6, :]  # cross-covariance with the whole state (2 × n̄)
        new_rows[:, :6] = Pxm.T
        cov = np.zeros((n_bar + 2, n_bar + 2))
        cov[:n_bar, :n_bar] = self.cov
        cov[n_bar:, :n_bar] = new_rows
        cov[:n_bar, n_bar:] = new_rows.T
        cov[n_bar:, n_bar:] = _sym(Pmm)
        self.mean = np.concatenate([self.mean, m])
        self.cov = cov

    def update_landmark(self, j: int, z) -> None:
        """(7.44)-(7.50): the full-state UKF update with the return ``z`` of landmark ``j``."""
        n_bar = len(self.mean)
        wm, wc, gamma = sigma_weights(n_bar, *self.params)
        chi, rep = sigma_points(self.mean, self.cov, gamma)
        self.repairs += rep
        Z = _h_landmark(chi, j)
        zm = wm @ Z
        dZ = Z - zm
        S = (wc[:, None] * dZ).T @ dZ + self.Omega
        Pxz = (wc[:, None] * (chi - chi[0])).T @ dZ
        K = np.linalg.solve(S.T, Pxz.T).T
        self.mean = self.mean + K @ (np.asarray(z, dtype=float) - zm)
        self.cov = _sym(self.cov - K @ S @ K.T)

    def observe(self, returns) -> None:
        """Lines 6-13 for every LIDAR return (rows ``[Δx, Δy]``) of one scan."""
        for z in np.asarray(returns, dtype=float).reshape(-1, 2):
            j, d = self.associate(z)
            if j < 0 or d > self.gate:
                self.associations.append(-1)
                self.augment(z)
            else:
                self.associations.append(j)
                self.update_landmark(j, z)

    def step(self, u_prev, y, returns) -> None:
        """One pass of algorithm 5: predict with ``u_prev`` (``None`` at the first sample: no
        prediction), update with the vehicle measurement ``y`` and the LIDAR ``returns``."""
        if u_prev is not None:
            self.predict(u_prev)
        self.update_vehicle(y)
        self.observe(returns)
