"""Closed-loop simulation (algorithm 2 / algorithm 3 of the thesis).

:func:`simulate` measures ``x(k)``, asks the controller for ``u(k)`` (passing
the previous step's result for the warm start and fallback (3.33)), and lets the
plant evolve by ``x(k+1) = f(x(k), u(k))``.  The plant may differ from the
controller's prediction model (robustness studies); the thesis' analysis
assumes it does not.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from invsets import _validate as check
from invsets.errors import DimensionError, NonFiniteError

from .controller import StepResult, _ro
from .model import NonlinearModel, _as_vector

__all__ = ["simulate", "SimulationResult"]


@dataclass(frozen=True)
class SimulationResult:
    """A closed-loop run.

    Attributes
    ----------
    x : ndarray (steps + 1, n)
        States ``x(0) .. x(steps)``.
    u : ndarray (steps, m)
        Applied inputs ``u(0) .. u(steps - 1)``.
    y : ndarray (steps, p)
        Outputs ``y(k) = h(x(k))``, ``k = 0 .. steps - 1`` (one row per step).
    r : ndarray (steps, p)
        Reference ``r(k)`` at each step.
    results : tuple of StepResult
        The controller's result at each step.
    y_final : ndarray (p,)
        ``h(x(steps))``, the output after the last input.
    """

    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    r: np.ndarray
    results: tuple
    y_final: np.ndarray

    @property
    def steps(self) -> int:
        return self.u.shape[0]

    @property
    def statuses(self) -> tuple[str, ...]:
        return tuple(res.status for res in self.results)

    @property
    def fallbacks(self) -> np.ndarray:
        return np.array([res.fallback for res in self.results], dtype=bool)

    @property
    def solve_times(self) -> np.ndarray:
        return np.array([res.solve_time for res in self.results])

    @property
    def iterations(self) -> np.ndarray:
        return np.array([res.iterations for res in self.results], dtype=int)

    @property
    def costs(self) -> np.ndarray:
        return np.array([res.cost for res in self.results])

    @property
    def all_ok(self) -> bool:
        """Every step applied a verified feasible plan (``status`` optimal or fallback)."""
        return all(res.ok for res in self.results)


def simulate(
    controller, f: Callable | NonlinearModel, x0, r=None, steps: int = 50, *, u_prev=None
) -> SimulationResult:
    """Run ``controller`` in closed loop with the plant ``f`` for ``steps`` steps.

    Parameters
    ----------
    controller : RHSC or DeltaInputMPC
        Anything with ``step(x, r, u_prev=, previous=)`` and a ``model``.
    f : callable or NonlinearModel
        Plant ``x(k+1) = f(x(k), u(k))``.
    x0 : array_like, shape (n,)
    r : array_like, optional
        ``None`` (controller default), a constant vector of ``p`` entries, or
        one row per step ``r(0), r(1), ..`` (the controller sees the rows ahead
        as its preview; the last row is held beyond the end).
    steps : int
    u_prev : array_like, optional
        ``u(-1)`` for rate bounds and the delta-input cost.

    Returns
    -------
    SimulationResult

    Raises
    ------
    DimensionError
        ``x0``, ``u_prev``, ``r`` or the plant's value of the wrong shape (or not numeric).
    NonFiniteError
        NaN or inf in ``x0``, ``u_prev``, ``r`` or the plant's value.
    """
    steps = check.positive_int(steps, "steps", func="simulate")
    mdl = controller.model
    plant = f.step if isinstance(f, NonlinearModel) else f
    if not callable(plant):
        raise DimensionError("f must be callable f(x, u) or a NonlinearModel")
    n, m, p = mdl.n, mdl.m, mdl.p
    x = _as_vector("x0", x0, n)
    if r is None:
        Rall = np.tile(np.asarray(controller.reference), (1, 1))
    else:
        Rall = np.asarray(r, dtype=float)
        if Rall.ndim == 0 or (Rall.ndim == 1 and Rall.size == p):
            Rall = Rall.reshape(1, p)
        elif Rall.ndim == 1 and p == 1:
            Rall = Rall.reshape(-1, 1)
        if Rall.ndim != 2 or Rall.shape[1] != p:
            raise DimensionError(
                f"r must be a vector of {p} entries or rows of {p}, got shape {np.shape(r)}"
            )
    preview = Rall.shape[0] > 1
    X = np.empty((steps + 1, n))
    Uapp = np.empty((steps, m))
    Y = np.empty((steps, p))
    Rk = np.empty((steps, p))
    X[0] = x
    results = []
    prev: StepResult | None = None
    up = None if u_prev is None else _as_vector("u_prev", u_prev, m)
    for k in range(steps):
        rk = Rall[min(k, Rall.shape[0] - 1) :] if preview else Rall[0]
        res = controller.step(X[k], rk, u_prev=up, previous=prev)
        results.append(res)
        Uapp[k] = res.u
        Y[k] = mdl.output(X[k])
        Rk[k] = np.atleast_2d(rk)[0]
        try:
            X[k + 1] = _as_vector("the plant f(x, u)", plant(X[k], res.u), n)
        except DimensionError as exc:
            raise DimensionError(f"{exc} (step {k}, x = {X[k].tolist()})") from None
        except NonFiniteError:
            raise NonFiniteError(
                f"the plant returned NaN or inf at step {k}: x = {X[k].tolist()}, "
                f"u = {res.u.tolist()}"
            ) from None
        prev, up = res, np.array(res.u)
    return SimulationResult(
        x=_ro(X),
        u=_ro(Uapp),
        y=_ro(Y),
        r=_ro(Rk),
        results=tuple(results),
        y_final=_ro(mdl.output(X[-1])),
    )
