"""The closed loop of algorithms 2-4, for every controller of both packages.

:func:`simulate` measures, asks the controller for ``u(k)`` (handing it the previous step's
result for the warm start and the fallback), applies ``u(k)`` to the plant and repeats.  The
plant is any callable ``x_next = plant(x, u)``; :func:`linear_plant` builds one from ``(A, B)``
and a :class:`~rhsc_nonlinear.NonlinearModel` is used through its ``step``.  Hooks give the
applications what they need: ``measure`` (noise, estimators), a reference that may be a
callable of the step, the estimate and the previous step, ``u_prev``, disturbances and
``progress``.

Nothing is lost when a run stops: if the plant, a hook or the controller raises at step ``k``,
or the user presses Ctrl-C, the exception propagates unchanged (a ``KeyboardInterrupt`` stays a
``KeyboardInterrupt``) with the attribute ``partial``, a :class:`ClosedLoopResult` of the steps
``0 .. k-1`` (``complete=False``), and ``step = k``.
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Callable

import numpy as np

from invsets import _validate as check
from invsets.errors import ArgumentTypeError, DimensionError, NonFiniteError, ParameterError
from invsets.interop.control import discrete_system, is_system

from . import validate as V
from .result import ClosedLoopResult, StepResult

__all__ = ["simulate", "linear_plant"]


def linear_plant(A, B, c=None) -> Callable:
    """The plant ``x(k+1) = A x(k) + B u(k) (+ c)`` as a callable for :func:`simulate`.

    >>> import numpy as np
    >>> f = linear_plant([[1.0, 1.0], [0.0, 1.0]], [[0.5], [1.0]])
    >>> f(np.zeros(2), np.ones(1)).tolist()
    [0.5, 1.0]
    """
    A = V.matrix("A", A)
    B = V.matrix("B", B)
    if B.shape[0] != A.shape[0] and B.shape[1] == A.shape[0]:
        B = B.T
    A, B, _ = V.system(A, B)
    n = A.shape[0]
    c = np.zeros(n) if c is None else V.vector("c", c, n)
    m = B.shape[1]

    def plant(x, u):
        return A @ x + B @ np.reshape(u, m) + c

    plant.A, plant.B, plant.c = A, B, c  # introspection (and the check against the controller)
    return plant


def _plant(plant, n, m):
    if is_system(plant):  # a discrete-time python-control StateSpace: its (A, B)
        s = discrete_system(plant, func="simulate", zero_D=False)
        plant = (s.A, s.B)
    if isinstance(plant, tuple) and len(plant) in (2, 3):
        plant = linear_plant(*plant)
    step = getattr(plant, "step", None)
    if not callable(plant) and callable(step):  # a NonlinearModel
        plant = step
    if not callable(plant):
        raise ArgumentTypeError(
            "plant must be a callable x_next = plant(x, u), a NonlinearModel, or a tuple (A, B); "
            f"got {type(plant).__name__}"
        )
    pA, pB = getattr(plant, "A", None), getattr(plant, "B", None)
    if pA is not None and np.shape(pA) != (n, n):
        raise DimensionError(f"the plant's A has shape {np.shape(pA)}, the controller has n = {n}")
    if pB is not None and np.shape(pB) != (n, m):
        raise DimensionError(
            f"the plant's B has shape {np.shape(pB)}, the controller has (n, m) = {(n, m)}"
        )
    return plant


def _legacy_linear(plant) -> bool:
    """A bare matrix where the plant belongs: the former ``simulate(controller, A, B, x0, r)``."""
    if callable(plant) or isinstance(plant, tuple) or hasattr(plant, "step"):
        return False
    try:
        return np.ndim(plant) == 2
    except (TypeError, ValueError):
        return False


def _signal(name, value, steps, n, scale_name, scale):
    """An additive signal given as an array (steps, n), a numpy Generator with a scale, or None."""
    if value is None:
        return None
    if isinstance(value, np.random.Generator):
        if scale is None:
            raise ArgumentTypeError(
                f"{name} is a numpy Generator: give {scale_name}= (bound of the uniform "
                "distribution)"
            )
        try:
            s = np.broadcast_to(np.asarray(scale, dtype=float), (n,))
        except (TypeError, ValueError):
            raise DimensionError(f"{scale_name} must be a number or a vector of length {n}") from None
        s = V.vector(scale_name, s, n)
        if np.any(s < 0):
            raise ParameterError(f"{scale_name} must be >= 0, got {scale!r}")
        return value.uniform(-1.0, 1.0, size=(steps, n)) * s
    arr = V.matrix(name, value)
    if n == 1 and arr.shape == (1, steps):
        arr = arr.T
    if arr.shape[1] != n or arr.shape[0] < steps:
        raise DimensionError(
            f"{name} must have one row per step, shape {(steps, n)}, got {arr.shape}"
        )
    return arr


def _reference(r, p, steps):
    """``(steps, R)``: the number of steps and the rows of an array reference (``None`` for a
    callable or the controller's default)."""
    if callable(r):
        if steps is None:
            raise ParameterError("simulate: with a callable reference, give steps=")
        return steps, None
    R, constant = None, True
    if r is not None:
        try:
            R = np.asarray(r, dtype=float)
        except (TypeError, ValueError):
            raise DimensionError(
                f"r must be numeric: a vector of {p} entries, rows of {p}, or a callable"
            ) from None
        constant = R.ndim == 0 or (R.ndim == 1 and p > 1)
        if R.ndim == 0 or (R.ndim == 1 and R.size == p and p > 1):
            R = R.reshape(1, p)
        elif R.ndim == 1 and p == 1:
            R = R.reshape(-1, 1)
        R = V.matrix("r", R)
        if R.shape[1] != p:
            raise DimensionError(
                f"r must have one row per step and {p} column(s), got shape {np.shape(r)}"
            )
        if R.shape[0] == 0:
            raise DimensionError("r has no rows: nothing to simulate")
    if steps is None:
        if constant:
            warnings.warn(
                "simulate: steps= not given with a constant reference; running 50 steps (the "
                "former default of rhsc_nonlinear.simulate). Pass steps= explicitly",
                DeprecationWarning,
                stacklevel=3,
            )
            steps = 50
        else:
            steps = R.shape[0]
    return steps, R


class _Progress:
    def __init__(self, progress, steps):
        self.fn = progress if callable(progress) else None
        self.bar = bool(progress) and not callable(progress)
        self.steps = steps
        self.t0 = time.perf_counter()
        self.shown = -1

    def __call__(self, k, res):
        if self.fn is not None:
            self.fn(k, self.steps, res)
        elif self.bar:
            pct = (100 * (k + 1)) // self.steps
            if pct // 5 != self.shown or k + 1 == self.steps:
                self.shown = pct // 5
                el = time.perf_counter() - self.t0
                bar = "#" * (pct // 5) + "." * (20 - pct // 5)
                end = "\n" if k + 1 == self.steps else "\r"
                sys.stderr.write(f"\rsimulate [{bar}] {k + 1}/{self.steps} steps, {el:.1f} s{end}")
                sys.stderr.flush()


def simulate(
    controller,
    plant,
    x0,
    r=None,
    steps: int | None = None,
    *,
    measure: Callable | None = None,
    u_prev=None,
    output: Callable | None = None,
    disturbance=None,
    disturbance_scale=None,
    noise=None,
    noise_scale=None,
    progress=None,
    C=None,
) -> ClosedLoopResult:
    """Run ``controller`` in closed loop with ``plant`` (algorithms 2, 3 and 4 of the thesis).

    At each step ``k``: ``x_hat = measure(x(k), k)``; the reference window ``R_k`` (an array's
    rows from ``k`` on, or ``r(k, x_hat, previous)``); ``res = controller.step(x_hat, R_k,
    u_prev=u(k-1), previous=res_{k-1})``; ``x(k+1) = plant(x(k), res.u) + w(k)``.

    Parameters
    ----------
    controller : rhsc_linear or rhsc_nonlinear controller
        Anything with ``step(x, r, *, u_prev=, previous=)`` returning a
        :class:`~rhsc_core.StepResult`, attributes ``n``, ``m``, ``p`` and ``output(x)``.
    plant : callable, NonlinearModel or tuple
        ``x_next = plant(x, u)``; a :class:`~rhsc_nonlinear.NonlinearModel` (its ``step``);
        ``(A, B)`` for ``x+ = A x + B u`` (see :func:`linear_plant`); a discrete-time
        python-control ``StateSpace`` (its ``A, B``; continuous time is refused with the hint to
        discretise, see :mod:`invsets.interop`).  It may differ from the controller's model
        (robustness studies).
    x0 : array_like (n,)
        Initial state.
    r : array_like or callable, optional
        ``None`` (the controller's default reference), a constant vector of ``p`` entries, one
        row per step (the controller sees the rows from ``k`` on as its preview; the last row is
        held), or a callable ``r(k, x_hat, previous) -> window`` (a vector or rows ``r_k ..``;
        ``previous`` is the previous StepResult or ``None``).
    steps : int, optional
        Number of steps; by default the number of rows of an array reference (required for a
        constant or callable reference).
    measure : callable, optional
        ``x_hat = measure(x, k)``: what the controller sees (noise, an estimator).  Default: the
        state itself (plus ``noise``).
    u_prev : array_like (m,), optional
        ``u(-1)`` for rate bounds and the delta-input cost.
    output : callable, optional
        ``y = output(x)`` recorded in the result; default ``controller.output``.  ``C=`` (a
        matrix) is the linear shorthand ``output = lambda x: C @ x``.
    disturbance, noise : array (steps, n), numpy.random.Generator or None
        Additive state disturbance ``w(k)`` and measurement noise ``v(k)`` (with a Generator:
        uniform in ``[-scale, scale]^n``, ``disturbance_scale`` / ``noise_scale``).
    progress : bool or callable, optional
        ``True`` draws a progress bar on stderr; a callable is called as
        ``progress(k, steps, step_result)`` after every step.  Silent by default.

    Returns
    -------
    ClosedLoopResult

    Raises
    ------
    DimensionError, NonFiniteError, ArgumentTypeError, ParameterError
        Bad arguments, or a plant/hook value of the wrong shape or not finite (with the step).
    Any exception of the plant, a hook or the controller, and KeyboardInterrupt
        Re-raised unchanged, with ``partial`` (the steps before the failing one, a
        :class:`ClosedLoopResult` with ``complete=False``) and ``step`` attached.

    Examples
    --------
    >>> import numpy as np
    >>> from invsets import examples
    >>> from rhsc_linear import TrackingRHSC
    >>> from rhsc_core import simulate
    >>> ex = examples.siso()
    >>> cl = simulate(TrackingRHSC(ex.design, ex.X, ex.U, 5), (ex.A, ex.B), [0, 0], np.full(30, 0.5))
    >>> cl.x.shape, cl.u.shape, cl.y.shape, cl.all_optimal, round(float(cl.y[-1, 0]), 6)
    ((31, 2), (30, 1), (30, 1), True, 0.5)
    """
    n, m, p = int(controller.n), int(controller.m), int(controller.p)
    if _legacy_linear(plant):
        # the former rhsc_linear form simulate(controller, A, B, x0, r, *, C=...)
        warnings.warn(
            "simulate(controller, A, B, x0, r) is deprecated; write "
            "simulate(controller, (A, B), x0, r)",
            DeprecationWarning,
            stacklevel=2,
        )
        plant, x0, r, steps = (plant, x0), r, steps, None
    if not callable(getattr(controller, "step", None)):
        raise ArgumentTypeError(
            f"controller must have a step(x, r, *, u_prev=, previous=) method, got "
            f"{type(controller).__name__}"
        )
    if steps is not None:
        steps = check.positive_int(steps, "steps", func="simulate")
    plant = _plant(plant, n, m)
    x = V.vector("x0", x0, n)
    steps, R = _reference(r, p, steps)
    W = _signal("disturbance", disturbance, steps, n, "disturbance_scale", disturbance_scale)
    Vn = _signal("noise", noise, steps, n, "noise_scale", noise_scale)
    if measure is not None and not callable(measure):
        raise ArgumentTypeError(f"measure must be callable measure(x, k), got {type(measure).__name__}")
    if output is None and C is not None:
        Cm = V.matrix("C", C, (p, n))
        output = lambda xx: Cm @ xx  # noqa: E731
    if output is None:
        output = controller.output
    up = None if u_prev is None else V.vector("u_prev", u_prev, m)
    default_r = getattr(controller, "reference", None)
    prog = _Progress(progress, steps) if progress else None

    X, Xh, Vk, Uapp, Y, Rk, Wk, results = [x], [], [], [], [], [], [], []
    prev: StepResult | None = None

    def result(complete: bool) -> ClosedLoopResult:
        k = len(results)
        return ClosedLoopResult(
            x=np.array(X[: k + 1]).reshape(k + 1, n),
            u=np.array(Uapp[:k]).reshape(k, m),
            y=np.array(Y[:k]).reshape(k, p),
            r=np.array(Rk[:k]).reshape(k, p),
            x_hat=np.array(Xh[:k]).reshape(k, n),
            w=np.array(Wk[:k]).reshape(k, n),
            v=np.array(Vk[:k]).reshape(k, n),
            results=tuple(results),
            y_final=V.vector("output(x)", output(X[k]), p) if complete else None,
            complete=complete,
        )

    k = 0
    try:
        for k in range(steps):
            xk = X[k]
            if measure is not None:
                xh = V.vector(f"measure(x, {k})", measure(xk.copy(), k), n)
            else:
                xh = xk
            if Vn is not None:
                xh = xh + Vn[k]
            vk = xh - xk if measure is not None else (np.zeros(n) if Vn is None else Vn[k])
            if R is None and callable(r):
                Rw = r(k, xh.copy(), prev)
            elif R is None:
                Rw = default_r
            else:
                Rw = R[min(k, R.shape[0] - 1) :] if R.shape[0] > 1 else R[0]
            Rw = V.reference_window(Rw, p, None)
            res = controller.step(xh, Rw, u_prev=up, previous=prev)
            if not isinstance(res, StepResult):
                raise ArgumentTypeError(
                    f"controller.step returned {type(res).__name__}, not a rhsc_core.StepResult"
                )
            yk = V.vector("output(x)", output(xk), p)
            try:
                xn = V.vector("the plant f(x, u)", plant(xk.copy(), np.array(res.u)), n)
            except DimensionError as exc:
                raise DimensionError(f"{exc} (step {k}, x = {xk.tolist()})") from None
            except NonFiniteError:
                raise NonFiniteError(
                    f"the plant returned NaN or inf at step {k}: x = {xk.tolist()}, "
                    f"u = {res.u.tolist()}"
                ) from None
            wk = np.zeros(n) if W is None else W[k]
            # commit step k only when all of it succeeded
            results.append(res)
            Xh.append(xh)
            Vk.append(vk)
            Uapp.append(np.array(res.u))
            Y.append(yk)
            Rk.append(Rw[0])
            Wk.append(wk)
            X.append(xn + wk)
            prev, up = res, np.array(res.u)
            if prog is not None:
                prog(k, res)
        return result(True)
    except BaseException as exc:
        try:
            partial = result(False)
        except Exception:  # noqa: BLE001 - never hide the original exception
            partial = None
        _attach(exc, partial, len(results))
        raise


def _attach(exc: BaseException, partial: ClosedLoopResult, k: int) -> None:
    """Give ``exc`` the attributes ``partial`` and ``step`` (and a note) without changing it."""
    try:
        exc.partial = partial
        exc.step = k
    except (AttributeError, TypeError):  # an exception type without a __dict__
        return
    note = f"simulate: stopped at step {k}; steps 0..{k - 1} are in the exception's .partial"
    if hasattr(exc, "add_note"):
        exc.add_note(note)
