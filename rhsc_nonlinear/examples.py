"""The thesis' nonlinear example, ready to run: the oscillator of section 3.5.

* :func:`oscillator_model` -- (3.50)-(3.51) as a :class:`~rhsc_nonlinear.NonlinearModel`
  with analytic Jacobians.
* :func:`oscillator_rhsc` -- the controller of section 3.5: ``s = rho e_k - e_{k+1}``
  (3.54), ρ = 0.8, r = 0.8, N = 4, 𝒳 = [-1, 1]^2 (3.52), 𝒰 = [0, 5] (3.53),
  terminal set 𝒮 from :func:`invsets.examples.oscillator_sets`, equivalent
  control (3.59).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from invsets.examples import Oscillator, oscillator, oscillator_sets

from .controller import RHSC, NLPSettings
from .model import NonlinearModel
from .sliding import DifferenceOperator

__all__ = [
    "oscillator_model",
    "oscillator_equivalent_control",
    "oscillator_rhsc",
    "oscillator_terminal_set",
]


def oscillator_model(
    osc: Oscillator | None = None, analytic_derivatives: bool = True
) -> NonlinearModel:
    """The mass-spring-damper (3.50)-(3.51): ``x = [position, velocity]``, ``y = x1``.

    Jacobians: ``A = [[1, Ts], [-(Ts/m) c exp(-x1) (1 - x1), 1 - Ts d / m]]``,
    ``B = [[0], [Ts/m]]``, ``C = [[1, 0]]``.
    """
    osc = oscillator() if osc is None else osc
    Ts, m, c, d = osc.Ts, osc.m, osc.c, osc.d

    def f(x, u):
        x1, x2, uu = x[0], x[1], u[0]
        return np.array([x1 + Ts * x2, x2 + Ts / m * (uu - c * math.exp(-x1) * x1 - d * x2)])

    def h(x):
        return x[0]

    def f_jac(x, u):
        x1 = x[0]
        A = np.array([[1.0, Ts], [-Ts / m * c * math.exp(-x1) * (1.0 - x1), 1.0 - Ts * d / m]])
        return A, np.array([[0.0], [Ts / m]])

    def h_jac(x):
        return np.array([[1.0, 0.0]])

    if analytic_derivatives:
        return NonlinearModel(
            f, h, n=2, m=1, p=1, f_jac=f_jac, h_jac=h_jac, name="oscillator (3.50)"
        )
    return NonlinearModel(f, h, n=2, m=1, p=1, name="oscillator (3.50)")


def oscillator_equivalent_control(osc: Oscillator | None = None):
    """Closed-form equivalent control of the oscillator, ``u_eq(x, R1)``.

    ``s_{k+1} = rho e_{k+1} - e_{k+2} = 0`` with ``e_{k+1} = x1 + Ts x2 - r_{k+1}`` and
    ``e_{k+2} = x1 + 2 Ts x2 + (Ts^2/m)(u - c exp(-x1) x1 - d x2) - r_{k+2}`` gives

        ``u = c exp(-x1) x1 + d x2 + (m/Ts^2) (rho (x1 + Ts x2 - r_{k+1}) - (x1 + 2 Ts x2 - r_{k+2}))``,

    which for a constant reference ``r_{k+1} = r_{k+2} = R`` is (3.59).
    """
    osc = oscillator() if osc is None else osc
    Ts, m, c, d, rho = osc.Ts, osc.m, osc.c, osc.d, osc.rho

    def u_eq(x, R1):
        R1 = np.asarray(R1, dtype=float).reshape(-1)
        r1, r2 = R1[0], R1[1] if R1.size > 1 else R1[0]
        x1, x2 = float(x[0]), float(x[1])
        return np.array(
            [
                c * math.exp(-x1) * x1
                + d * x2
                + m / Ts**2 * (rho * (x1 + Ts * x2 - r1) - (x1 + 2 * Ts * x2 - r2))
            ]
        )

    return u_eq


@lru_cache(maxsize=1)
def _sets():
    return oscillator_sets()


def oscillator_terminal_set():
    """𝒮 of figure 3.5 (cached :func:`invsets.examples.oscillator_sets` ``["S"]``)."""
    return _sets()["S"]


def oscillator_rhsc(
    N: int = 4,
    formulation: str = "psi",
    *,
    settings: NLPSettings | None = None,
    terminal: bool = True,
    explicit_equivalent_control: bool = True,
    analytic_derivatives: bool = True,
) -> RHSC:
    """The RHSC of section 3.5 for the oscillator, ready to run.

    Parameters
    ----------
    N : int
        Horizon (the thesis uses 4).
    formulation : {"psi", "difference"}
        (3.22) or (3.25).
    settings : NLPSettings
    terminal : bool
        Use 𝒮 (3.17) as the terminal set (as the thesis); ``False`` drops it.
    explicit_equivalent_control : bool
        (3.59) in closed form; ``False`` finds it by root finding on (3.14).
    analytic_derivatives : bool
        Analytic Jacobians of (3.50); ``False`` uses finite differences.

    Examples
    --------
    >>> from rhsc_nonlinear.examples import oscillator_rhsc
    >>> ctrl = oscillator_rhsc()
    >>> res = ctrl.step([0.0, 0.0])
    >>> res.status, res.u_pred.shape, round(res.cost, 4)
    ('optimal', (4, 1), 0.0056)
    """
    osc = oscillator()
    return RHSC(
        oscillator_model(osc, analytic_derivatives),
        (DifferenceOperator.first_order(osc.rho, "thesis"),),
        osc.X,
        osc.U,
        N,
        formulation=formulation,
        terminal_set=oscillator_terminal_set() if terminal else None,
        reference=[osc.r],
        equivalent_control=oscillator_equivalent_control(osc)
        if explicit_equivalent_control
        else None,
        settings=NLPSettings() if settings is None else settings,
    )
