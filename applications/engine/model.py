"""The 4-state mean-value cold-start engine model of chapter 6, (6.1)-(6.17).

State, input and output (6.10)-(6.12)::

    x = [m_a, omega_e, mdot_f, T_exh]      intake-manifold air mass [kg], engine speed [rad/s],
                                           fuel mass flow into the cylinders [kg/s], exhaust gas
                                           temperature [degC]
    u = [mdot_ai, mdot_fc, Delta]          throttle air mass flow [kg/s], commanded fuel mass
                                           flow [kg/s], spark timing [deg]
    y = [omega_e, mdot_f, T_exh]           h linear, a selection (6.12), (6.14)

Continuous dynamics (6.1)-(6.9), discretised by forward Euler with ``Ts = 16 ms`` (6.13)::

    dm_a/dt     = mdot_ai - mdot_ao(m_a, omega_e)                          (6.1)
    mdot_ao     = 0.0254 m_a omega_e eta_vol(m_a, omega_e)                 (6.2), (6.3)
    domega_e/dt = T_e(m_a, omega_e) / J,  J = 0.1454                       (6.4)
    dmdot_f/dt  = (mdot_fc - mdot_f) / tau_f,  tau_f = 0.06                (6.5)
    AFR         = mdot_ao / mdot_f                                         (6.6)
    SI          = 7.5 Delta + 600                                          (6.7)
    AI          = cos(0.13 (AFR - 13.5))                                   (6.8) [S: G6.3]
    dT_exh/dt   = (SI AI - T_exh) / tau_e(omega_e)                         (6.9)

Substitutes for gaps of the thesis (``/work/shared/applications.md`` section 2.5), each marked
[S] where it is used:

* G6.1 -- the torque map ``T_e`` is not given ("a polynomial approximation ... fitted to a torque
  map").  [S] the mean-value torque of Guzzella & Onder's idle-speed model with stoichiometric
  fuelling, ``T_e = H_l (eta_0 + eta_1 omega_e) mdot_ao / (sigma_0 omega_e) - beta_0``, which
  depends on ``(m_a, omega_e)`` only, as (6.4) requires.
* G6.2 -- ``tau_e(omega_e)`` is not given.  [S] one four-stroke cycle, ``tau_e = 4 pi / omega_e``.
* G6.3 -- (6.8) as printed, ``AI = 0.13 cos(...)``, bounds the steady ``T_exh`` by
  ``0.13 (7.5*40 + 600) = 117 degC``, so the thesis' 650 degC target is unreachable.  [S] the
  prefactor is dropped (``AI_GAIN = 1``; the printed 0.13 is kept as ``AI_GAIN_PRINTED``).
* G6.6 -- units are not stated.  [S, inferred] kg, rad/s, kg/s, deg, degC, kg m^2, s.

Jacobians are analytic (:func:`jacobians`), checked against central differences in
``tests/applications/test_engine_model.py`` and by :class:`rhsc_nonlinear.RHSC` when built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from invsets import Polytope
from invsets.errors import DimensionError, NonFiniteError, NotConvergedError, ParameterError
from rhsc_nonlinear import NonlinearModel

__all__ = [
    "TS", "J", "TAU_F", "U_LOW", "U_UP", "U_RATE", "AI_GAIN_PRINTED", "TorqueParameters",
    "TORQUE", "AI_GAIN", "eta_vol", "air_flow", "air_flow_gradient", "torque", "afr",
    "continuous", "f", "jacobians", "h", "h_jac", "engine_model", "input_set", "state_set",
    "idle_equilibrium", "steady_inputs",
]

TS = 0.016  #: sample time [s], section 6.4.1
J = 0.1454  #: engine inertia [kg m^2], (6.4)
TAU_F = 0.06  #: fuel evaporation time constant [s], (6.5)
U_LOW = (0.0, 0.0, -10.0)  #: u_l of (6.17)
U_UP = (0.0063, 0.0041, 40.0)  #: u_u of (6.17)
U_RATE = (0.012, 0.04099, 5.0)  #: u_r of (6.17), verbatim (G6.8: only Delta's can be active)
AI_GAIN_PRINTED = 0.13  #: the prefactor of (6.8) as printed (G6.3)
AI_GAIN = 1.0  #: [S] G6.3: the prefactor used here
STOICH = 14.7  #: stoichiometric air-fuel ratio sigma_0


@dataclass(frozen=True)
class TorqueParameters:
    """[S] G6.1: ``T_e = H_l (eta_0 + eta_1 w) mdot_ao / (sigma_0 w) - beta_0`` (Guzzella & Onder,
    *Introduction to Modeling and Control of Internal Combustion Engine Systems*, idle-speed model;
    values as used in public course material following that textbook)."""

    H_l: float = 42.5e6  #: lower heating value of the fuel [J/kg]
    sigma0: float = STOICH  #: stoichiometric air-fuel ratio [-]
    eta0: float = 0.3  #: efficiency at w = 0 [-]
    eta1: float = -3e-4  #: efficiency slope [s/rad]
    beta0: float = 7.0  #: friction and pumping torque [N m]


TORQUE = TorqueParameters()

# (6.3): eta_vol = m^2 P2(w) + m P1(w) - P0(w)
_P2 = (-0.1636, -7.093, -1750.0)
_P1 = (0.0029, -0.4033, 85.38)
_P0 = (1.06e-5, -0.0021, -0.2719)


def _poly(c, w):
    return (c[0] * w + c[1]) * w + c[2]


def _dpoly(c, w):
    return 2.0 * c[0] * w + c[1]


def eta_vol(m_a: float, w: float) -> float:
    """Volumetric efficiency (6.3)."""
    return m_a * m_a * _poly(_P2, w) + m_a * _poly(_P1, w) - _poly(_P0, w)


def air_flow(m_a: float, w: float) -> float:
    """Air mass flow out of the manifold into the cylinders, ``mdot_ao`` (6.2) [kg/s]."""
    return 0.0254 * m_a * w * eta_vol(m_a, w)


def air_flow_gradient(m_a: float, w: float) -> tuple[float, float]:
    """``(d mdot_ao / d m_a, d mdot_ao / d w)`` of (6.2)-(6.3), by hand."""
    eta = eta_vol(m_a, w)
    deta_dm = 2.0 * m_a * _poly(_P2, w) + _poly(_P1, w)
    deta_dw = m_a * m_a * _dpoly(_P2, w) + m_a * _dpoly(_P1, w) - _dpoly(_P0, w)
    return 0.0254 * w * (eta + m_a * deta_dm), 0.0254 * m_a * (eta + w * deta_dw)


def torque(m_a: float, w: float, tp: TorqueParameters = TORQUE) -> float:
    """[S] G6.1 engine torque ``T_e(m_a, w)`` [N m] (the thesis' (6.4) torque map is not given)."""
    return tp.H_l / tp.sigma0 * (tp.eta0 / w + tp.eta1) * air_flow(m_a, w) - tp.beta0


def afr(x) -> float:
    """Air-fuel ratio (6.6), ``mdot_ao / mdot_f``."""
    return air_flow(x[0], x[1]) / x[2]


def _check(x, u):
    """``x``, ``u`` as Python floats (4 and 3 of them), checked (cheaply: ~10^3 calls a step)."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    if x.shape != (4,) or u.shape != (3,):
        raise DimensionError(f"engine model: x must have 4 entries and u 3, got shapes "
                             f"{x.shape} and {u.shape}")
    xs, us = x.tolist(), u.tolist()
    if not math.isfinite(math.fsum(map(abs, xs + us))):
        raise NonFiniteError(f"engine model: non-finite state or input x = {xs}, u = {us}")
    if xs[1] <= 0.0 or xs[2] <= 0.0:
        raise ParameterError(f"engine model: omega_e and mdot_f must be positive (tau_e = 4 pi / "
                             f"omega_e, AFR = mdot_ao / mdot_f), got x = {xs}")
    return xs, us


def continuous(x, u) -> np.ndarray:
    """The right-hand sides of (6.1), (6.4), (6.5), (6.9) at ``(x, u)``."""
    x, u = _check(x, u)
    m_a, w, mf, T = x
    mai, mfc, delta = u
    mao = air_flow(m_a, w)
    ai = AI_GAIN * math.cos(0.13 * (mao / mf - 13.5))
    si = 7.5 * delta + 600.0
    return np.array([mai - mao, torque(m_a, w) / J, (mfc - mf) / TAU_F,
                     w / (4.0 * math.pi) * (si * ai - T)])  # [S] G6.2: 1/tau_e = w / (4 pi)


def f(x, u, Ts: float = TS) -> np.ndarray:
    """Forward-Euler step (6.13): ``x_{k+1} = x_k + Ts * F(x_k, u_k)``."""
    F = continuous(x, u)
    return np.asarray(x, dtype=float) + Ts * F


def jacobians(x, u, Ts: float = TS) -> tuple[np.ndarray, np.ndarray]:
    """Analytic ``(A, B) = (df/dx, df/du)`` of (6.13), derived by hand from (6.1)-(6.9)."""
    x, u = _check(x, u)
    m_a, w, mf, T = x
    delta = u[2]
    tp = TORQUE
    mao = air_flow(m_a, w)
    g_m, g_w = air_flow_gradient(m_a, w)
    k = tp.H_l / tp.sigma0
    c = 0.13 * (mao / mf - 13.5)
    ai, dai = AI_GAIN * math.cos(c), -AI_GAIN * 0.13 * math.sin(c)  # dAI/dAFR
    si = 7.5 * delta + 600.0
    inv_tau = w / (4.0 * math.pi)
    Fx = np.zeros((4, 4))
    Fx[0, 0], Fx[0, 1] = -g_m, -g_w
    Fx[1, 0] = k * (tp.eta0 / w + tp.eta1) * g_m / J
    Fx[1, 1] = k * (-tp.eta0 / (w * w) * mao + (tp.eta0 / w + tp.eta1) * g_w) / J
    Fx[2, 2] = -1.0 / TAU_F
    Fx[3, 0] = inv_tau * si * dai * g_m / mf
    Fx[3, 1] = (si * ai - T) / (4.0 * math.pi) + inv_tau * si * dai * g_w / mf
    Fx[3, 2] = -inv_tau * si * dai * mao / (mf * mf)
    Fx[3, 3] = -inv_tau
    Fu = np.zeros((4, 3))
    Fu[0, 0] = 1.0
    Fu[2, 1] = 1.0 / TAU_F
    Fu[3, 2] = inv_tau * 7.5 * ai
    return np.eye(4) + Ts * Fx, Ts * Fu


_C = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
_C.setflags(write=False)


def h(x) -> np.ndarray:
    """Outputs (6.12), (6.14): ``y = [omega_e, mdot_f, T_exh]``."""
    return np.asarray(x, dtype=float)[1:4].copy()


def h_jac(x) -> np.ndarray:
    """``dh/dx`` (constant)."""
    return _C.copy()


def engine_model() -> NonlinearModel:
    """The prediction model (6.13)-(6.14) with analytic Jacobians."""
    return NonlinearModel(f, h, n=4, m=3, p=3, f_jac=jacobians, h_jac=h_jac, name="engine (6.13)")


def input_set() -> Polytope:
    """𝒰 = {u_l <= u <= u_u} (6.15), (6.17)."""
    return Polytope.box(list(U_LOW), list(U_UP))


#: [S] the thesis has no state constraints; this box only keeps the model defined
#: (omega_e > 0, mdot_f > 0) and is never active in the scenario.
X_LOW = (0.0, 40.0, 1e-6, -50.0)
X_UP = (0.01, 400.0, 0.0041, 1500.0)


def state_set() -> Polytope:
    """[S] a wide state box (never active); the thesis states no state constraints."""
    return Polytope.box(list(X_LOW), list(X_UP))


def idle_equilibrium(w: float = 125.0, afr_target: float = STOICH, T: float = 650.0):
    """Equilibrium ``(x, u)`` at speed ``w``, air-fuel ratio ``afr_target`` and exhaust
    temperature ``T``: ``T_e = 0`` fixes ``mdot_ao`` in closed form, (6.2)-(6.3) then give
    ``m_a`` (the smallest positive root of a cubic), and (6.1), (6.5), (6.9) the inputs."""
    tp = TORQUE
    mao = tp.beta0 * tp.sigma0 * w / (tp.H_l * (tp.eta0 + tp.eta1 * w))
    # 0.0254 w (m^3 P2 + m^2 P1 - m P0) = mao
    coeffs = [0.0254 * w * _poly(_P2, w), 0.0254 * w * _poly(_P1, w), -0.0254 * w * _poly(_P0, w),
              -mao]
    roots = [r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-12 and r.real > 0]
    if not roots:
        raise NotConvergedError(
            f"idle_equilibrium: no positive m_a gives mdot_ao = {mao} at w = {w}")
    m_a = min(roots)
    mf = mao / afr_target
    x = np.array([m_a, w, mf, T])
    return x, steady_inputs(x)


def steady_inputs(x) -> np.ndarray:
    """Inputs that hold ``m_a``, ``mdot_f`` and ``T_exh`` of ``x`` constant (6.1), (6.5), (6.9)."""
    m_a, w, mf, T = np.asarray(x, dtype=float)
    mao = air_flow(m_a, w)
    ai = AI_GAIN * math.cos(0.13 * (mao / mf - 13.5))
    return np.array([mao, mf, (T / ai - 600.0) / 7.5])


def _roots_real(a, b, c, d):
    """Real roots of ``a m^3 + b m^2 + c m + d`` by :func:`numpy.roots` (complex roots whose
    imaginary part is below ``1e-9 max(1, |root|)`` count as real)."""
    roots = np.roots([a, b, c, d])
    real = roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real
    if real.size == 0:  # a cubic has a real root; rounding aside
        real = roots.real[[int(np.argmin(np.abs(roots.imag)))]]
    return [float(r) for r in real]


def nearest_real_root(a: float, b: float, c: float, d: float, x0: float) -> float:
    """The real root of ``a m^3 + b m^2 + c m + d`` (``a != 0``) nearest to ``x0``.

    Newton's method from ``x0`` finds one real root ``r`` (the cubic's slope near the operating
    point makes this a few iterations); the other two are those of the deflated quadratic
    ``a m^2 + (b + a r) m + (c + (b + a r) r)`` in closed form, complex ones with an imaginary part
    below ``1e-9 max(1, |root|)`` counted as real (as :func:`_roots_real`).  Without convergence
    in 50 iterations the roots come from :func:`numpy.roots`.  About 50 times faster than
    :func:`numpy.roots` here (two calls per RHSC step).
    """
    r = float(x0)
    for _ in range(50):
        g = ((a * r + b) * r + c) * r + d
        dg = (3.0 * a * r + 2.0 * b) * r + c
        if dg == 0.0 or not math.isfinite(dg):
            break
        step = g / dg
        r -= step
        if abs(step) <= 1e-15 * max(1.0, abs(r)):
            break
    else:
        r = math.nan
    if not math.isfinite(r) or abs(((a * r + b) * r + c) * r + d) > 1e-9 * (
            abs(a * r ** 3) + abs(b * r * r) + abs(c * r) + abs(d)):
        real = _roots_real(a, b, c, d)
    else:
        B = b + a * r
        C = c + B * r
        disc = B * B - 4.0 * a * C
        real = [r]
        if disc >= 0.0:
            q = -0.5 * (B + math.copysign(math.sqrt(disc), B))
            if q != 0.0:
                real += [q / a, C / q]
            else:
                real += [0.0, 0.0]
        else:
            re, im = -B / (2.0 * a), math.sqrt(-disc) / (2.0 * abs(a))
            if im <= 1e-9 * max(1.0, math.hypot(re, im)):
                real.append(re)
    return min(real, key=lambda v: abs(v - x0))


def equivalent_control(x, R1, rho: float, Ts: float = TS) -> np.ndarray:
    """Closed-form equivalent control (3.34) of the operators (6.19): the ``u`` with
    ``s_{k+1} = 0``, ``R1`` the reference rows ``r_{k+1}, r_{k+2}``.

    The model is decoupled: ``mdot_fc`` alone moves ``mdot_f,k+1`` (6.5), ``Delta`` alone
    ``T_exh,k+1`` (6.9), and ``mdot_ai`` alone ``m_a,k+1`` and so ``omega_e,k+2`` (6.1), (6.4).

    * ``s2 = e2_{k+1} = 0``: ``mdot_fc = mdot_f + tau_f / Ts (mdot_f^des_{k+1} - mdot_f)``;
    * ``s3 = e3_{k+1} = 0``: ``SI = (T + tau_e / Ts (T^des_{k+1} - T)) / AI``, ``Delta =
      (SI - 600) / 7.5`` (6.7);
    * ``s1 = rho e1_{k+1} - e1_{k+2} = 0``: ``omega_{k+2} = omega^des_{k+2} + rho e1_{k+1}``
      fixes ``T_e(m_a,k+1, omega_{k+1})``, a cubic in ``m_a,k+1`` ((6.2)-(6.3) times the [S]
      torque of G6.1); its real root nearest to ``m_a,k`` gives ``mdot_ai = (m_a,k+1 - m_a,k) /
      Ts + mdot_ao(x_k)`` (6.1).
    """
    x = np.asarray(x, dtype=float)
    R1 = np.asarray(R1, dtype=float).reshape(-1, 3)
    r1, r2 = R1[0], R1[min(1, len(R1) - 1)]
    m_a, w, mf, T = x
    mao = air_flow(m_a, w)
    tp = TORQUE
    w1 = w + Ts * torque(m_a, w) / J
    w2 = r2[0] + rho * (w1 - r1[0])
    te = J * (w2 - w1) / Ts
    c = tp.H_l / tp.sigma0 * (tp.eta0 / w1 + tp.eta1) * 0.0254 * w1
    m1 = nearest_real_root(c * _poly(_P2, w1), c * _poly(_P1, w1), -c * _poly(_P0, w1),
                           -(te + tp.beta0), m_a)
    mai = (m1 - m_a) / Ts + mao
    mfc = mf + TAU_F / Ts * (r1[1] - mf)
    ai = AI_GAIN * math.cos(0.13 * (mao / mf - 13.5))
    tau_e = 4.0 * math.pi / w
    si = (T + tau_e / Ts * (r1[2] - T)) / ai
    return np.array([mai, mfc, (si - 600.0) / 7.5])
