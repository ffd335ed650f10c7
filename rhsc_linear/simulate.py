"""Closed loop of algorithm 4: measure, solve, apply the first input, let the plant evolve."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from invsets.errors import DimensionError, ParameterError

from . import _validate as V
from .result import StepResult

__all__ = ["simulate", "ClosedLoopResult"]


def _ro(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class ClosedLoopResult:
    """A simulated closed loop (arrays read-only, one row per time step).

    Attributes
    ----------
    x : ndarray, shape (steps + 1, n)
        Plant states ``x(0) ... x(steps)``.
    u : ndarray, shape (steps, m)
        Applied inputs ``u(0) ... u(steps - 1)``.
    y : ndarray, shape (steps, p)
        Outputs ``y(k) = C x(k)``, ``k = 0 ... steps - 1`` (aligned with ``r``).
    r : ndarray, shape (steps, p)
        The reference.
    r_tilde : ndarray, shape (steps, p)
        The artificial reference of each step (see :attr:`StepResult.r_tilde`).
    w, v : ndarray, shapes (steps, n)
        Additive state disturbance and measurement noise that were applied.
    results : tuple of StepResult
        The controller's result of every step.
    """

    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    r: np.ndarray
    r_tilde: np.ndarray
    w: np.ndarray
    v: np.ndarray
    results: tuple

    def __post_init__(self):
        for name in ("x", "u", "y", "r", "r_tilde", "w", "v"):
            object.__setattr__(self, name, _ro(getattr(self, name)))

    @property
    def steps(self) -> int:
        return self.u.shape[0]

    @property
    def all_optimal(self) -> bool:
        """Every step's QP was solved to optimality (no fallback)."""
        return all(res.optimal for res in self.results)

    @property
    def n_fallbacks(self) -> int:
        return sum(res.fallback for res in self.results)

    @property
    def statuses(self) -> tuple:
        return tuple(res.status for res in self.results)

    @property
    def cost(self) -> np.ndarray:
        """Cost ``V`` of each step's plan (the optimal value when the step was optimal)."""
        return np.array([res.cost for res in self.results])

    @property
    def solve_times(self) -> np.ndarray:
        return np.array([res.solve_time for res in self.results])

    def constraint_violation(self, X, U) -> float:
        """Largest violation of ``x(k) ∈ X`` (k = 0..steps) and ``u(k) ∈ U`` by the closed loop.

        A signed distance for each (unit-normalised) constraint row; 0 when all hold.
        """
        return max(V.Rows(X).violation(self.x), V.Rows(U).violation(self.u))


def _signal(name, value, steps, n, scale_name, scale):
    """An additive signal given as an array (steps, n), a numpy Generator with a scale, or None."""
    if value is None:
        return np.zeros((steps, n))
    if isinstance(value, np.random.Generator):
        if scale is None:
            raise TypeError(
                f"{name} is a numpy Generator: give {scale_name}= "
                "(bound of the uniform distribution)"
            )
        try:
            s = np.broadcast_to(np.asarray(scale, dtype=float), (n,))
        except (TypeError, ValueError):
            raise DimensionError(
                f"{scale_name} must be a number or a vector of length {n}"
            ) from None
        s = V.vector(scale_name, s, n)
        if np.any(s < 0):
            raise ParameterError(f"{scale_name} must be >= 0, got {scale!r}")
        return value.uniform(-1.0, 1.0, size=(steps, n)) * s
    arr = V.matrix(name, value)
    if n == 1 and arr.shape == (1, steps):
        arr = arr.T
    if arr.shape != (steps, n):
        raise DimensionError(
            f"{name} must have one row per step, shape {(steps, n)}, got {arr.shape}"
        )
    return arr


def simulate(
    controller,
    A,
    B,
    x0,
    r,
    *,
    C=None,
    disturbance=None,
    disturbance_scale=None,
    noise=None,
    noise_scale=None,
) -> ClosedLoopResult:
    """Run algorithm 4: at each step ``k`` measure, call ``controller.step``, apply ``u(k)``.

    The plant is ``x(k+1) = A x(k) + B u(k) + w(k)`` and the controller sees
    ``x(k) + v(k)``.  Each step gets the previous step's result, so a step
    whose QP the solver does not solve falls back to the shifted plan
    completed by the terminal law (see :meth:`TrackingRHSC.step`).

    Parameters
    ----------
    controller : TrackingRHSC or TrackingMPC
        Anything with ``step(x, r, previous=...)`` returning a StepResult and
        attributes ``n``, ``m``, ``p``, ``C``.
    A, B : array_like
        The plant (may differ from the controller's model).
    x0 : array_like, shape (n,)
        Initial state.
    r : array_like, shape (steps, p)
        Reference, one row per step (a 1-D array when ``p = 1``).
    C : array_like, optional
        Output matrix for ``y``; default ``controller.C``.
    disturbance : array (steps, n), numpy.random.Generator, or None
        Additive state disturbance ``w(k)``.  A Generator draws ``w(k)``
        uniformly from ``[-disturbance_scale, disturbance_scale]^n``.
    disturbance_scale : float or array (n,)
        Bound of the uniform disturbance (with a Generator).
    noise, noise_scale :
        The same for the measurement noise ``v(k)``.

    Returns
    -------
    ClosedLoopResult

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingRHSC, simulate
    >>> ex = examples.siso()
    >>> cl = simulate(TrackingRHSC(ex.design, ex.X, ex.U, 5), ex.A, ex.B, [0, 0], np.full(30, 0.5))
    >>> cl.x.shape, cl.u.shape, cl.y.shape, cl.all_optimal, round(float(cl.y[-1, 0]), 6)
    ((31, 2), (30, 1), (30, 1), True, 0.5)
    """
    n, m, p = controller.n, controller.m, controller.p
    A = V.matrix("A", A, (n, n))
    B = V.matrix("B", B)
    if B.shape != (n, m):
        B = B.T if B.T.shape == (n, m) else B
    B = V.matrix("B", B, (n, m))
    C = V.matrix("C", controller.C if C is None else C, (p, n))
    x = V.vector("x0", x0, n)
    try:
        R = np.asarray(r, dtype=float)
    except (TypeError, ValueError):
        raise DimensionError("r must be a numeric array with one row per step") from None
    if R.ndim == 1 and p == 1:
        R = R[:, None]
    R = V.matrix("r", R)
    if R.shape[1] != p:
        raise DimensionError(f"r must have one row per step and {p} column(s), got shape {R.shape}")
    steps = R.shape[0]
    if steps == 0:
        raise DimensionError("r has no rows: nothing to simulate")
    W = _signal("disturbance", disturbance, steps, n, "disturbance_scale", disturbance_scale)
    Vn = _signal("noise", noise, steps, n, "noise_scale", noise_scale)
    xs, us, rt, results = [x], [], [], []
    prev: StepResult | None = None
    for k in range(steps):
        res = controller.step(x + Vn[k], R[k], previous=prev)
        results.append(res)
        us.append(res.u)
        rt.append(np.full(p, np.nan) if res.r_tilde is None else res.r_tilde)
        x = A @ x + B @ res.u + W[k]
        xs.append(x)
        prev = res
    X = np.array(xs)
    return ClosedLoopResult(
        x=X,
        u=np.array(us),
        y=X[:-1] @ C.T,
        r=R,
        r_tilde=np.array(rt),
        w=W,
        v=Vn,
        results=tuple(results),
    )
