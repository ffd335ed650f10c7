"""The HippoCampus micro AUV of chapter 5: (5.1)-(5.6), (5.20), inner loops (5.9)-(5.11).

State ``x = [X Y Z ε0 ε1 ε2 ε3 | ẋ ẏ ż φ̇ θ̇ ψ̇]`` (13 entries): inertial position, unit
quaternion (scalar first), body-fixed surge/sway/heave velocities and roll/pitch/yaw rates.

* (5.1) ``η̇ = J(η) ν`` with ``J = blkdiag(J1, J2)`` (5.3)-(5.5);
* (5.2) ``(M + M_A) ν̇ + C(ν)ν + C_A(ν)ν + D_A ν + g(η) = (M + M_A) [τ_ẋ 0 0 τ_φ̇ τ_θ̇ τ_ψ̇]``,
  so the inputs τ are body accelerations;
* (5.9)-(5.11) the inner loops: ``τ_ẋ = k_p,ẋ (ẋ - ẋ_des)``, ``τ_φ̇ = k_p,φ̇ φ + k_d,φ̇ φ̇``,
  ``φ = atan2(2(ε2ε3 + ε1ε0), 1 - 2(ε1² + ε2²))``; with them the model is (5.12)
  ``ẋ = f_c(x, u)``, ``u = [τ_θ̇ τ_ψ̇]``, and (5.13) its forward-Euler discretisation.

Substitutes for what the thesis does not give (``/work/shared/applications.md`` 1.5):
G5.1 rigid-body Coriolis of Fossen (2011) with the CG at the origin; G5.2 ``g(η) = 0``;
G5.3 ``ẋ_des = 1 m/s``, ``k_p,ẋ = -10``, ``k_p,φ̇ = -4``, ``k_d,φ̇ = -2``; G5.12 the plant
renormalises ``q`` after every RK4 step, the Euler prediction does not; G5.13 the prediction
evaluates the inner loops at the Euler sample.  (5.20) is used verbatim (G5.5).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from invsets.errors import DimensionError, NonFiniteError, ParameterError

__all__ = [
    "AUVParameters",
    "added_coriolis",
    "rigid_body_coriolis",
    "rotation",
    "quaternion_rates",
    "roll_angle",
    "roll_feedback",
    "continuous",
    "continuous_jacobians",
    "euler_step",
    "euler_jacobians",
    "RK4Plant",
]

N_STATES, N_INPUTS = 13, 2
POS, QUAT, LIN, ANG = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)


@dataclass(frozen=True)
class AUVParameters:
    """Parameters of (5.2) [thesis values] and of the inner loops [substitutes G5.3].

    ``ca_scale`` multiplies (5.20) and ``da_scale`` the damping ``D_A``: the perturbed
    controller model of section 5.4 is ``ca_scale=0``, ``da_scale=1.5`` (G5.6).
    """

    mass: float = 2.0
    M: tuple = (2.0, 2.0, 2.0, 0.1, 0.4, 0.4)
    MA: tuple = (1.0, 2.0, 2.0, 0.1, 0.5, 0.5)
    DA: tuple = (2.0, 5.0, 5.0, 3.0, 8.0, 8.0)
    ca_scale: float = 1.0
    da_scale: float = 1.0
    surge_des: float = 1.0  # G5.3
    kp_surge: float = -10.0  # G5.3, (5.9): the thesis' sign convention needs k < 0
    kp_roll: float = -4.0  # G5.3, (5.10)
    kd_roll: float = -2.0  # G5.3, (5.10)
    #: the angle fed back by (5.10): ``"euler"`` = φ of (5.11) (the thesis); ``"tilt"`` = the
    #: variant ``cos θ · φ`` of :func:`roll_feedback` (NOTES.md, roll study; not the thesis)
    roll: str = "euler"
    Ts: float = 0.1  # controller sample time [T]
    dt: float = 0.01  # plant RK4 step and inner-loop rate [T]

    def __post_init__(self) -> None:
        for name in ("M", "MA", "DA"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (6,):
                raise DimensionError(f"AUVParameters.{name} must have 6 diagonal entries, got {v.shape}")
            if not np.all(np.isfinite(v)):
                raise NonFiniteError(f"AUVParameters.{name} contains NaN or inf")
        if np.any(np.asarray(self.M) + np.asarray(self.MA) <= 0):
            raise ParameterError("M + M_A must be positive definite (diagonal entries > 0)")
        if self.roll not in ("euler", "tilt"):
            raise ParameterError(f"AUVParameters.roll must be 'euler' (5.11) or 'tilt', got {self.roll!r}")
        if not (self.Ts > 0 and self.dt > 0):
            raise ParameterError(f"Ts and dt must be positive, got Ts={self.Ts}, dt={self.dt}")

    def perturbed(self, da_scale: float = 1.5) -> AUVParameters:
        """The controller's model of the perturbed scenario: ``C_A ≡ 0``, ``1.5 D_A`` (G5.6;
        ``da_scale=0.5`` is the other direction of the thesis' "error of 50 %")."""
        return replace(self, ca_scale=0.0, da_scale=da_scale)

    @property
    def inertia(self) -> np.ndarray:
        """``I_b = diag(M_44, M_55, M_66)``, the rotational part of ``M`` (G5.1)."""
        return np.asarray(self.M[3:], dtype=float)

    @property
    def Minv(self) -> np.ndarray:
        """Diagonal of ``(M + M_A)^{-1}``."""
        return 1.0 / (np.asarray(self.M, dtype=float) + np.asarray(self.MA, dtype=float))

    @property
    def D(self) -> np.ndarray:
        return self.da_scale * np.asarray(self.DA, dtype=float)


def _skew(a) -> np.ndarray:
    """``S(a)`` with ``S(a) b = a × b``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def added_coriolis(nu) -> np.ndarray:
    """``C_A(ν)`` of (5.20), verbatim (skew-symmetric)."""
    u, v, w, p, q, r = nu
    return np.array(
        [
            [0, 0, 0, 0, -2 * w, 2 * v],
            [0, 0, 0, 2 * w, 0, -0.4 * u],
            [0, 0, 0, -2 * v, 0.4 * u, 0],
            [0, -2 * w, 2 * v, 0, -0.5 * r, 0.5 * q],
            [2 * w, 0, -0.4 * u, 0.5 * r, 0, -0.1 * p],
            [-2 * v, 0.4 * u, 0, -0.5 * q, 0.1 * p, 0],
        ],
        dtype=float,
    )


# C_A(ν) is linear in ν: C_A(ν) = Σ_i ν_i G_i; the G_i give the Jacobian of C_A(ν)ν.
_G = np.array([added_coriolis(e) for e in np.eye(6)])  # (6, 6, 6): _G[i] = ∂C_A/∂ν_i


def rigid_body_coriolis(nu, mass: float, inertia) -> np.ndarray:
    """``C_RB(ν) = [[0, -m S(ν1)], [-m S(ν1), -S(I_b ν2)]]`` (Fossen 2011, CG at the origin; G5.1)."""
    nu = np.asarray(nu, dtype=float)
    C = np.zeros((6, 6))
    S1 = _skew(nu[:3])
    C[:3, 3:] = -mass * S1
    C[3:, :3] = -mass * S1
    C[3:, 3:] = -_skew(np.asarray(inertia) * nu[3:])
    return C


def rotation(q) -> np.ndarray:
    """``J1(η)`` of (5.4): body to inertial rotation of the quaternion ``q = [ε0 ε1 ε2 ε3]``."""
    e0, e1, e2, e3 = q
    return np.array(
        [
            [1 - 2 * (e2 * e2 + e3 * e3), 2 * (e1 * e2 - e3 * e0), 2 * (e1 * e3 + e2 * e0)],
            [2 * (e1 * e2 + e3 * e0), 1 - 2 * (e1 * e1 + e3 * e3), 2 * (e2 * e3 - e1 * e0)],
            [2 * (e1 * e3 - e2 * e0), 2 * (e2 * e3 + e1 * e0), 1 - 2 * (e1 * e1 + e2 * e2)],
        ]
    )


def _J2(q) -> np.ndarray:
    """``J2(η)`` of (5.5)."""
    e0, e1, e2, e3 = q
    return 0.5 * np.array([[-e1, -e2, -e3], [e0, -e3, e2], [e3, e0, -e1], [-e2, e1, e0]])


def quaternion_rates(q, omega) -> np.ndarray:
    """``q̇ = J2(q) ω`` (5.1), (5.5)."""
    return _J2(q) @ np.asarray(omega, dtype=float)


def roll_angle(q) -> float:
    """``φ`` of (5.11)."""
    e0, e1, e2, e3 = q
    return float(np.arctan2(2 * (e2 * e3 + e1 * e0), 1 - 2 * (e1 * e1 + e2 * e2)))


def _roll_gradient(q) -> np.ndarray:
    e0, e1, e2, e3 = q
    a = 2 * (e2 * e3 + e1 * e0)
    b = 1 - 2 * (e1 * e1 + e2 * e2)
    da = np.array([2 * e1, 2 * e0, 2 * e3, 2 * e2])
    db = np.array([0.0, -4 * e1, -4 * e2, 0.0])
    return (b * da - a * db) / (a * a + b * b)


def roll_feedback(q, roll: str = "euler") -> float:
    """The angle the roll loop (5.10) regulates.

    ``"euler"``: φ of (5.11), ``atan2(R32, R33)`` with ``R = J1(q)`` (5.4): the ZYX-Euler roll.
    Its sensitivity to the attitude grows as ``1/cos θ`` (``(R32, R33) = cos θ (sin φ, cos φ)``),
    and its rate is ``φ̇ = p + tan θ (q sin φ + r cos φ)``: on the climbs of the path (θ ≈ 65°-71°)
    a body yaw rate ``r`` of the RHSC appears as 2-3 times as much Euler roll rate.

    ``"tilt"`` (variant, not the thesis): ``cos θ · φ = sqrt(R32² + R33²) · atan2(R32, R33)``,
    which equals φ in level flight, is ``≈ R32`` (the height of the body y axis: "wings
    level") for small φ at any pitch, and fades to 0 as the nose turns vertical, where roll has
    no meaning; its gradient is bounded.
    """
    e0, e1, e2, e3 = q
    a = 2 * (e2 * e3 + e1 * e0)
    b = 1 - 2 * (e1 * e1 + e2 * e2)
    phi = float(np.arctan2(a, b))
    if roll == "euler":
        return phi
    return float(np.hypot(a, b)) * phi


def _roll_feedback_gradient(q, roll: str) -> np.ndarray:
    if roll == "euler":
        return _roll_gradient(q)
    e0, e1, e2, e3 = q
    a = 2 * (e2 * e3 + e1 * e0)
    b = 1 - 2 * (e1 * e1 + e2 * e2)
    c = float(np.hypot(a, b))
    if c < 1e-12:  # nose exactly vertical: the tilt is 0 in every direction
        return np.zeros(4)
    da = np.array([2 * e1, 2 * e0, 2 * e3, 2 * e2])
    db = np.array([0.0, -4 * e1, -4 * e2, 0.0])
    phi = np.arctan2(a, b)
    return (phi * (a * da + b * db) + (b * da - a * db)) / c


def _rotation_times_jacobian(q, v) -> np.ndarray:
    """``∂(J1(q) v)/∂q`` (3×4)."""
    e0, e1, e2, e3 = q
    x, y, z = v
    return 2 * np.array(
        [
            [e2 * z - e3 * y, e2 * y + e3 * z, -2 * e2 * x + e1 * y + e0 * z, -2 * e3 * x - e0 * y + e1 * z],
            [e3 * x - e1 * z, e2 * x - 2 * e1 * y - e0 * z, e1 * x + e3 * z, e0 * x - 2 * e3 * y + e2 * z],
            [e1 * y - e2 * x, e3 * x + e0 * y - 2 * e1 * z, -e0 * x + e3 * y - 2 * e2 * z, e1 * x + e2 * y],
        ]
    )


def _inner_loops(x, prm: AUVParameters) -> tuple[float, float]:
    """``(τ_ẋ, τ_φ̇)`` of (5.9)-(5.10) at the state ``x``."""
    tau_x = prm.kp_surge * (x[7] - prm.surge_des)
    phi = roll_angle(x[QUAT]) if prm.roll == "euler" else roll_feedback(x[QUAT], prm.roll)
    tau_phi = prm.kp_roll * phi + prm.kd_roll * x[10]
    return tau_x, tau_phi


def _body_acceleration(nu, tau6, prm: AUVParameters) -> np.ndarray:
    """``ν̇`` of (5.2) with ``g = 0`` (G5.2)."""
    C = rigid_body_coriolis(nu, prm.mass, prm.inertia) + prm.ca_scale * added_coriolis(nu)
    return -prm.Minv * (C @ nu + prm.D * nu) + tau6


def continuous(x, u, prm: AUVParameters, inner=None) -> np.ndarray:
    """``f_c(x, u)`` of (5.12): (5.1)-(5.2) with the inner loops (5.9)-(5.10) closed.

    ``inner`` = ``(τ_ẋ, τ_φ̇)`` held from outside (the plant's 10 ms loop); evaluated at ``x``
    when omitted (the prediction model, G5.13).
    """
    x = np.asarray(x, dtype=float)
    q, nu = x[QUAT], x[7:]
    tau_x, tau_phi = _inner_loops(x, prm) if inner is None else inner
    tau6 = np.array([tau_x, 0.0, 0.0, tau_phi, u[0], u[1]])
    out = np.empty(13)
    out[POS] = rotation(q) @ nu[:3]
    out[QUAT] = quaternion_rates(q, nu[3:])
    out[7:] = _body_acceleration(nu, tau6, prm)
    return out


def continuous_jacobians(x, u, prm: AUVParameters) -> tuple[np.ndarray, np.ndarray]:
    """``(∂f_c/∂x, ∂f_c/∂u)`` of (5.12), analytic (inner loops included)."""
    x = np.asarray(x, dtype=float)
    q, nu = x[QUAT], x[7:]
    A = np.zeros((13, 13))
    A[POS, QUAT] = _rotation_times_jacobian(q, nu[:3])
    A[POS, LIN] = rotation(q)
    w = nu[3:]
    # q̇ = ½ Ω(ω) q: ∂/∂q = ½ Ω(ω)
    A[QUAT, QUAT] = 0.5 * np.array(
        [[0, -w[0], -w[1], -w[2]], [w[0], 0, w[2], -w[1]], [w[1], -w[2], 0, w[0]], [w[2], w[1], -w[0], 0]]
    )
    A[QUAT, ANG] = _J2(q)
    # ∂(C(ν)ν)/∂ν: rigid body top m ν2×ν1, bottom ν2×(I ν2); added C_A(ν) + [G_i ν]
    Ib = prm.inertia
    v1, v2 = nu[:3], nu[3:]
    dC = np.zeros((6, 6))
    dC[:3, :3] = prm.mass * _skew(v2)
    dC[:3, 3:] = -prm.mass * _skew(v1)
    dC[3:, 3:] = _skew(v2) @ np.diag(Ib) - _skew(Ib * v2)
    if prm.ca_scale:
        dC += prm.ca_scale * (added_coriolis(nu) + np.einsum("ijk,k->ji", _G, nu))
    A[7:, 7:] = -prm.Minv[:, None] * (dC + np.diag(prm.D))
    # inner loops: τ_ẋ on row 7 (surge), τ_φ̇ on row 10 (roll rate)
    A[7, 7] += prm.kp_surge
    A[10, QUAT] += prm.kp_roll * _roll_feedback_gradient(q, prm.roll)
    A[10, 10] += prm.kd_roll
    B = np.zeros((13, 2))
    B[11, 0] = B[12, 1] = 1.0
    return A, B


def euler_step(x, u, prm: AUVParameters) -> np.ndarray:
    """The prediction model (5.13): ``x_{k+1} = x_k + Ts f_c(x_k, u_k)`` (no renormalisation)."""
    x = np.asarray(x, dtype=float)
    return x + prm.Ts * continuous(x, u, prm)


def euler_jacobians(x, u, prm: AUVParameters) -> tuple[np.ndarray, np.ndarray]:
    """``(∂f/∂x, ∂f/∂u)`` of (5.13)."""
    A, B = continuous_jacobians(x, u, prm)
    return np.eye(13) + prm.Ts * A, prm.Ts * B


class RK4Plant:
    """The simulation plant of section 5.4: RK4 with ``dt = 10 ms``, the inner loops (5.9)-(5.10)
    updated every ``dt`` and held over the RK4 step, the RHSC input held for ``Ts``.

    ``plant(x, u)`` advances one controller sample; ``q`` is renormalised after every RK4 step
    (G5.12).  ``trace`` (optional list) collects ``(t, x)`` at every 10 ms step.
    """

    def __init__(self, prm: AUVParameters, trace: list | None = None) -> None:
        n = prm.Ts / prm.dt
        if abs(n - round(n)) > 1e-9:
            raise ParameterError(f"Ts = {prm.Ts} must be a multiple of dt = {prm.dt}")
        self.prm, self.substeps, self.trace = prm, int(round(n)), trace

    def __call__(self, x, u) -> np.ndarray:
        prm, h = self.prm, self.prm.dt
        x = np.array(x, dtype=float)
        u = np.asarray(u, dtype=float)
        for _ in range(self.substeps):
            inner = _inner_loops(x, prm)
            k1 = continuous(x, u, prm, inner)
            k2 = continuous(x + 0.5 * h * k1, u, prm, inner)
            k3 = continuous(x + 0.5 * h * k2, u, prm, inner)
            k4 = continuous(x + h * k3, u, prm, inner)
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            x[QUAT] /= np.linalg.norm(x[QUAT])
            if self.trace is not None:
                self.trace.append(x.copy())
        return x
