"""The speed loop (7.51) and the steering RHSC (7.18)-(7.26) of chapter 7.

* :class:`SpeedLoop` -- ``a_k = k_p(ẋ^des - ẋ_k) + k_i Σ_{κ<k}(ẋ^des - ẋ_κ)`` while ``X_k <= 2 m``,
  ``a_k = 0`` afterwards (throttle release, section 7.4.1).  The printed sign of (7.51) would
  accelerate away from ``ẋ^des`` with ``k_p, k_i > 0`` (G7.2); the integral is a plain sum over
  the controller samples and frozen at its current value inside the prediction (G7.3).
* :func:`build_controller` -- ``RHSC`` with the Euler model (7.11), ``u = δ`` the only input and
  ``a = c(x)`` inside ``f``, the output ``h(x) = Y + η ψ`` (so that ``e = h - r`` with
  ``r = Y^des + η ψ^des`` is (7.19)), the operator ``s_k = ρ e_k - e_{k+1}`` (7.20), the
  difference formulation (7.25) with ``N = 15``, the steering bound ``|δ| <= 0.4333`` and the
  rate bound ``|δ_k - δ_{k-1}| <= 0.0433`` *per sample* (G7.1); analytic Jacobians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from invsets import Polytope
from invsets.errors import ParameterError
from rhsc_nonlinear import RHSC, DifferenceOperator, NLPSettings, NonlinearModel

from .model import MIN_SPEED, VehicleParameters, euler_jacobians, euler_step

__all__ = ["TUNING", "DEFAULT_SETTINGS", "SLSQP_SETTINGS", "SpeedLoop", "build_controller", "state_box"]

#: table 7.2 and section 7.5.1 (thesis values) -- ``rate`` is per sample (G7.1)
TUNING = dict(
    rho=0.9,
    eta=1.0,
    N=15,
    steer_max=0.4333,
    rate=0.0433,
    kp=0.8,
    ki=0.02,
    v_des=10.0,
    release_X=2.0,
)


@dataclass
class SpeedLoop:
    """The PI speed controller (7.51) with the sign of G7.2; ``integral`` is the running sum.

    ``accel(x)`` is the command of the current sample (it does not change the sum);
    ``advance(x)`` adds the sample's speed error to the sum (call once per sample after
    ``accel``); ``predicted(x)`` is ``c(x)`` of the prediction model with the sum frozen (G7.3)
    and ``gradient(x)`` its derivative w.r.t. the state.
    """

    kp: float = TUNING["kp"]
    ki: float = TUNING["ki"]
    v_des: float = TUNING["v_des"]
    release_X: float = TUNING["release_X"]
    integral: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "v_des", "release_X"):
            if not math.isfinite(getattr(self, name)):
                raise ParameterError(f"SpeedLoop.{name} must be finite")
        if self.kp < 0 or self.ki < 0:
            raise ParameterError(
                "SpeedLoop gains must be >= 0 (the sign of (7.51) is in the law, G7.2), got "
                f"kp={self.kp}, ki={self.ki}"
            )

    def active(self, x) -> bool:
        """``X_k <= 2 m``: the throttle is released 2 m after the start of the first cones."""
        return float(x[0]) <= self.release_X

    def predicted(self, x) -> float:
        if not self.active(x):
            return 0.0
        return self.kp * (self.v_des - float(x[4])) + self.ki * self.integral

    accel = predicted

    def gradient(self, x) -> np.ndarray:
        g = np.zeros(6)
        if self.active(x):
            g[4] = -self.kp
        return g

    def advance(self, x) -> None:
        if self.active(x):
            self.integral += self.v_des - float(x[4])


#: the steering RHSC's NLP settings: rhsc_nonlinear's SQP with DAQP subproblems (the 100 ms
#: sample with SLAM in the loop; ``benchmarks/results/lane_change.md``); SLSQP, the reference
#: solver of rhsc_nonlinear, is ``SLSQP_SETTINGS`` (``--solver slsqp``), same course to 1e-4 rad
DEFAULT_SETTINGS = NLPSettings(max_iterations=100, tol=1e-8, solver="sqp")
SLSQP_SETTINGS = NLPSettings(max_iterations=100, tol=1e-8, solver="slsqp")


def state_box(kind: str = "box") -> Polytope:
    """𝒳 (G7.13): ``"box"`` -- wide bounds (the course is well inside them) with ``ẋ >= 1 m/s``;
    ``"speed"`` -- the half-space ``ẋ >= 1 m/s`` alone (one row per predicted state)."""
    if kind == "box":
        return Polytope.box(
            [-100.0, -30.0, -math.pi, -3.0, MIN_SPEED, -10.0],
            [300.0, 30.0, math.pi, 3.0, 40.0, 10.0],
        )
    if kind == "speed":
        return Polytope([[0.0, 0.0, 0.0, 0.0, -1.0, 0.0]], [-MIN_SPEED])
    raise ParameterError(f"state set kind must be 'box' or 'speed', got {kind!r}")


def build_controller(
    speed: SpeedLoop,
    prm: VehicleParameters | None = None,
    *,
    rho: float = TUNING["rho"],
    eta: float = TUNING["eta"],
    N: int = TUNING["N"],
    steer_max: float = TUNING["steer_max"],
    rate: float = TUNING["rate"],
    settings: NLPSettings | None = None,
    analytic: bool = True,
    states: str = "speed",
) -> RHSC:
    """The steering RHSC (7.25)/(7.26) (see the module docstring).  ``speed`` is read by the
    model at every prediction (its frozen integral, G7.3).  ``analytic=False`` leaves the
    Jacobians to the toolkit's central differences (the benchmark's baseline).  ``states``
    picks 𝒳 (:func:`state_box`): the default ``"speed"`` (``ẋ >= 1 m/s`` only) gives the same
    plans as the wide ``"box"`` (none of its bounds is ever active) with 16 instead of 192
    state rows (about 8 % faster with SLSQP, ``benchmarks/results/lane_change.md``)."""
    prm = VehicleParameters() if prm is None else prm
    if not (eta > 0):
        raise ParameterError(f"η must be > 0 (7.19), got {eta}")
    if not (steer_max > 0 and rate > 0):
        raise ParameterError(f"steering bound and rate bound must be > 0, got {steer_max}, {rate}")

    def f(x, u):
        return euler_step(x, (speed.predicted(x), u[0]), prm)

    def f_jac(x, u):
        A, B = euler_jacobians(x, (speed.predicted(x), u[0]), prm)
        return A + np.outer(B[:, 0], speed.gradient(x)), B[:, 1:]

    C = np.array([[0.0, 1.0, eta, 0.0, 0.0, 0.0]])

    def h(x):
        return x[1] + eta * x[2]

    kw = dict(f_jac=f_jac, h_jac=lambda x: C) if analytic else {}
    model = NonlinearModel(f, h, n=6, m=1, p=1, **kw)
    settings = DEFAULT_SETTINGS if settings is None else settings
    return RHSC(
        model,
        [DifferenceOperator.first_order(rho)],
        state_box(states),
        Polytope.box([-steer_max], [steer_max]),
        N,
        formulation="difference",
        du_max=[rate],
        settings=settings,
    )
