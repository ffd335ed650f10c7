"""The vehicle of chapter 7: dynamic bicycle model with Pacejka tyres (7.1)-(7.11), table 7.2.

State ``x = [X, Y, ψ, ψ̇, ẋ, ẏ]`` (7.12): inertial position of the centre of gravity, yaw angle,
yaw rate, body-fixed longitudinal and lateral velocity; input ``u = [a, δ]`` (7.13): longitudinal
acceleration command and front steering angle.

* (7.1)-(7.6) :func:`continuous`, with the tyre forces (7.7)-(7.9) :func:`tyre_force` and the
  drag/rolling resistance (7.10);
* (7.11) :func:`euler_step`, the forward-Euler model of the controller and of the UKF
  (``Ts = 0.1 s``), with analytic Jacobians :func:`euler_jacobians`;
* :class:`RK4Plant`, the simulation plant of section 7.5.2: the continuous model integrated by
  RK4 at a fixed 10 ms, the inputs held over the sample ``Ts`` (zero-order hold, G7.12).

Typos of the printed model corrected as in ``/work/shared/applications.md`` 3.1: (7.4) is
``dψ̇/dt`` and (7.9) reads ``α_r = -(ẏ - l_r ψ̇)/ẋ``.  The model divides by ``ẋ``; it is only
meaningful for ``ẋ >= 1 m/s`` (G7.13), smaller speeds raise :class:`ParameterError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from invsets.errors import DimensionError, NonFiniteError, ParameterError

__all__ = [
    "VehicleParameters",
    "tyre_force",
    "tyre_force_derivative",
    "slip_angles",
    "continuous",
    "continuous_jacobians",
    "euler_step",
    "euler_jacobians",
    "RK4Plant",
    "footprint",
    "N_STATES",
    "MIN_SPEED",
]

N_STATES = 6
MIN_SPEED = 1.0  # G7.13: the slip angles (7.8)-(7.9) divide by ẋ


@dataclass(frozen=True)
class VehicleParameters:
    """Table 7.2 (thesis values) and the vehicle's outline (G7.11, Hyundai Azera 5th gen.)."""

    M: float = 1830.59
    Iz: float = 3477.0
    lf: float = 1.1521
    lr: float = 1.6929
    Bf: float = 6.3846
    Cf: float = 1.5606
    Df: float = 4.5385e3
    Ef: float = -0.56
    Br: float = 13.2436
    Cr: float = 1.5749
    Dr: float = 3.2485e3
    Er: float = 0.4480
    da: float = 1.225  # air density
    Cd: float = 0.2838
    Af: float = 2.348
    Rx: float = 186.8897
    Ts: float = 0.1  # controller / filter sample time [T]
    dt: float = 0.01  # RK4 step of the simulation plant [T]
    width: float = 1.859  # G7.11 (73.2 in)
    length: float = 4.92  # G7.11 (193.7 in)

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not math.isfinite(value):
                raise NonFiniteError(f"VehicleParameters.{name} is {value}; give a finite number")
        for name in ("M", "Iz", "lf", "lr", "Ts", "dt", "width", "length"):
            if getattr(self, name) <= 0:
                raise ParameterError(
                    f"VehicleParameters.{name} must be > 0, got {getattr(self, name)}"
                )
        n = self.Ts / self.dt
        if abs(n - round(n)) > 1e-9:
            raise ParameterError(
                f"Ts = {self.Ts} must be a multiple of the plant step dt = {self.dt}"
            )

    @property
    def front_overhang(self) -> float:
        """Distance from the COG to the front edge: ``l_f`` plus half the overhangs (G7.11)."""
        return self.lf + 0.5 * (self.length - self.lf - self.lr)

    @property
    def rear_overhang(self) -> float:
        """Distance from the COG to the rear edge (G7.11)."""
        return self.lr + 0.5 * (self.length - self.lf - self.lr)


def tyre_force(alpha, B: float, C: float, D: float, E: float):
    """(7.7): lateral force of one axle, ``2 D sin(C atan((1 - E) B α + E atan(B α)))``."""
    ba = B * alpha
    return 2.0 * D * np.sin(C * np.arctan((1.0 - E) * ba + E * np.arctan(ba)))


def tyre_force_derivative(alpha, B: float, C: float, D: float, E: float):
    """``dF_y/dα`` of (7.7)."""
    ba = B * alpha
    q = (1.0 - E) * ba + E * np.arctan(ba)
    dq = (1.0 - E) * B + E * B / (1.0 + ba * ba)
    return 2.0 * D * np.cos(C * np.arctan(q)) * C * dq / (1.0 + q * q)


def slip_angles(x, delta: float, prm: VehicleParameters | None = None) -> tuple[float, float]:
    """(7.8)-(7.9): ``(α_f, α_r)`` at the state ``x`` and steering angle ``δ``."""
    prm = _DEFAULT if prm is None else prm
    x, _, delta = _check(x, [0.0, delta])
    return _slip(x, delta, prm)


def _slip(x, delta, prm):
    r, vx, vy = x[3], x[4], x[5]
    return delta - (vy + prm.lf * r) / vx, -(vy - prm.lr * r) / vx


def _check(x, u) -> tuple[np.ndarray, float, float]:
    x = np.asarray(x, dtype=float)
    if x.shape != (N_STATES,):
        raise DimensionError(
            f"the vehicle state has {N_STATES} entries [X Y ψ ψ̇ ẋ ẏ], got shape {x.shape}"
        )
    if len(u) != 2:
        raise DimensionError(f"the vehicle input is [a, δ] (2 entries), got {len(u)}")
    a, delta = float(u[0]), float(u[1])
    if not (np.all(np.isfinite(x)) and math.isfinite(a) and math.isfinite(delta)):
        raise NonFiniteError(f"NaN or inf in the vehicle state {x.tolist()} or input {[a, delta]}")
    if x[4] < MIN_SPEED:
        raise ParameterError(
            f"longitudinal speed ẋ = {x[4]:.4g} m/s is below {MIN_SPEED} m/s: the slip angles "
            "(7.8)-(7.9) divide by ẋ (G7.13); the model does not cover standstill"
        )
    return x, a, delta


def continuous(x, u, prm: VehicleParameters | None = None) -> np.ndarray:
    """``dx/dt`` of (7.1)-(7.6) at ``x = [X Y ψ ψ̇ ẋ ẏ]``, ``u = [a, δ]``."""
    prm = _DEFAULT if prm is None else prm
    x, a, delta = _check(x, u)
    return _f(x, a, delta, prm)


def _f(x, a, delta, prm):
    psi, r, vx, vy = x[2], x[3], x[4], x[5]
    af, ar = _slip(x, delta, prm)
    Fyf = tyre_force(af, prm.Bf, prm.Cf, prm.Df, prm.Ef)
    Fyr = tyre_force(ar, prm.Br, prm.Cr, prm.Dr, prm.Er)
    Fx = -0.5 * prm.da * prm.Cd * prm.Af * vx * vx - prm.Rx  # (7.10)
    c, s = math.cos(psi), math.sin(psi)
    cd, sd = math.cos(delta), math.sin(delta)
    return np.array(
        [
            vx * c - vy * s,  # (7.1)
            vx * s + vy * c,  # (7.2)
            r,  # (7.3)
            (cd * prm.lf * Fyf - prm.lr * Fyr) / prm.Iz,  # (7.4)
            (Fx - sd * Fyf) / prm.M + vy * r + a,  # (7.5)
            (cd * Fyf + Fyr) / prm.M - vx * r,  # (7.6)
        ]
    )


def continuous_jacobians(
    x, u, prm: VehicleParameters | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Analytic ``(∂f_c/∂x (6×6), ∂f_c/∂u (6×2))`` of (7.1)-(7.6), ``u = [a, δ]``."""
    prm = _DEFAULT if prm is None else prm
    x, a, delta = _check(x, u)
    psi, r, vx, vy = x[2], x[3], x[4], x[5]
    af, ar = _slip(x, delta, prm)
    Fyf = float(tyre_force(af, prm.Bf, prm.Cf, prm.Df, prm.Ef))
    dFf = float(tyre_force_derivative(af, prm.Bf, prm.Cf, prm.Df, prm.Ef))
    dFr = float(tyre_force_derivative(ar, prm.Br, prm.Cr, prm.Dr, prm.Er))
    # slip-angle gradients w.r.t. (r, vx, vy)
    daf = np.array([-prm.lf / vx, (vy + prm.lf * r) / vx**2, -1.0 / vx])
    dar = np.array([prm.lr / vx, (vy - prm.lr * r) / vx**2, -1.0 / vx])
    gf, gr = dFf * daf, dFr * dar  # ∂F_yf, ∂F_yr w.r.t. (r, vx, vy)
    c, s = math.cos(psi), math.sin(psi)
    cd, sd = math.cos(delta), math.sin(delta)
    A = np.zeros((6, 6))
    A[0, 2], A[0, 4], A[0, 5] = -vx * s - vy * c, c, -s
    A[1, 2], A[1, 4], A[1, 5] = vx * c - vy * s, s, c
    A[2, 3] = 1.0
    A[3, 3:] = (cd * prm.lf * gf - prm.lr * gr) / prm.Iz
    A[4, 3:] = -sd * gf / prm.M
    A[4, 3] += vy
    A[4, 4] += -prm.da * prm.Cd * prm.Af * vx / prm.M
    A[4, 5] += r
    A[5, 3:] = (cd * gf + gr) / prm.M
    A[5, 3] -= vx
    A[5, 4] -= r
    B = np.zeros((6, 2))
    B[4, 0] = 1.0
    B[3, 1] = prm.lf * (-sd * Fyf + cd * dFf) / prm.Iz
    B[4, 1] = (-cd * Fyf - sd * dFf) / prm.M
    B[5, 1] = (-sd * Fyf + cd * dFf) / prm.M
    return A, B


def euler_step(x, u, prm: VehicleParameters | None = None) -> np.ndarray:
    """(7.11) with ``θ = 0``: ``x_{k+1} = x_k + Ts f_c(x_k, u_k)``."""
    prm = _DEFAULT if prm is None else prm
    x, a, delta = _check(x, u)
    return x + prm.Ts * _f(x, a, delta, prm)


def euler_jacobians(x, u, prm: VehicleParameters | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(∂f/∂x, ∂f/∂u)`` of (7.11)."""
    prm = _DEFAULT if prm is None else prm
    A, B = continuous_jacobians(x, u, prm)
    return np.eye(6) + prm.Ts * A, prm.Ts * B


class RK4Plant:
    """The simulated car of section 7.5.2: (7.1)-(7.6) by classical RK4 with a fixed ``dt``
    (10 ms), ``u = [a, δ]`` held over the sample ``Ts`` (zero-order hold, G7.12).

    ``plant(x, u)`` advances one sample and returns the state after ``Ts``; :attr:`trace` (if
    a list was given) receives every 10 ms state.
    """

    def __init__(self, prm: VehicleParameters | None = None, trace: list | None = None) -> None:
        self.prm = _DEFAULT if prm is None else prm
        self.substeps = int(round(self.prm.Ts / self.prm.dt))
        self.trace = trace

    def __call__(self, x, u) -> np.ndarray:
        prm, h = self.prm, self.prm.dt
        x, a, d = _check(x, u)
        for _ in range(self.substeps):
            k1 = _f(x, a, d, prm)
            k2 = _f(x + 0.5 * h * k1, a, d, prm)
            k3 = _f(x + 0.5 * h * k2, a, d, prm)
            k4 = _f(x + h * k3, a, d, prm)
            x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            if x[4] < MIN_SPEED or not np.all(np.isfinite(x)):
                raise ParameterError(
                    f"the plant left the model's range (ẋ >= {MIN_SPEED} m/s): x = {x.tolist()}"
                )
            if self.trace is not None:
                self.trace.append(x.copy())
        return x


def footprint(x, prm: VehicleParameters | None = None) -> np.ndarray:
    """The vehicle rectangle's four corners (4×2) at the pose ``x[:3]`` (G7.11)."""
    prm = _DEFAULT if prm is None else prm
    X, Y, psi = float(x[0]), float(x[1]), float(x[2])
    c, s = math.cos(psi), math.sin(psi)
    w = 0.5 * prm.width
    local = np.array(
        [
            [prm.front_overhang, w],
            [prm.front_overhang, -w],
            [-prm.rear_overhang, -w],
            [-prm.rear_overhang, w],
        ]
    )
    return np.column_stack(
        [X + c * local[:, 0] - s * local[:, 1], Y + s * local[:, 0] + c * local[:, 1]]
    )


_DEFAULT = VehicleParameters()
