"""Discrete nonlinear prediction models ``x+ = f(x, u)``, ``y = h(x)`` (3.1)-(3.2), (3.8)-(3.9).

A :class:`NonlinearModel` wraps the user's two functions, checks every value
they return (shape, finiteness) and supplies the Jacobians the NLP needs: the
user's own (``f_jac``, ``h_jac``) when given, central finite differences
otherwise.

Conventions: ``x`` has ``n`` entries, ``u`` has ``m``, ``y`` has ``p``;
``f_jac(x, u)`` returns ``(A, B)`` with ``A = ∂f/∂x`` of shape ``(n, n)`` and
``B = ∂f/∂u`` of shape ``(n, m)``; ``h_jac(x)`` returns ``C = ∂h/∂x`` of shape
``(p, n)``.  A scalar ``h`` is accepted when ``p == 1``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from invsets import _validate as check
from invsets.errors import ArgumentTypeError, DimensionError, NonFiniteError

__all__ = ["NonlinearModel"]

_EPS3 = float(np.finfo(float).eps ** (1.0 / 3.0))  # central-difference step scale


_as_vector = check.as_vector
_as_matrix = check.as_matrix
_F64 = np.dtype(float)


def _checked(name, v, size):
    """``v`` as a checked float vector of ``size`` entries; a float64 array of that shape with
    finite entries (the usual case, ~10^3 calls per step) passes without the general checks."""
    if type(v) is np.ndarray and v.dtype == _F64 and v.shape == (size,) and math.isfinite(v.sum()):
        return v
    return _as_vector(name, v, size)


@dataclass(frozen=True)
class NonlinearModel:
    """The prediction model ``x_{k+1} = f(x_k, u_k)``, ``y_k = h(x_k)`` (3.8)-(3.9).

    Parameters
    ----------
    f : callable
        ``f(x, u) -> x_next``, ``x`` of shape ``(n,)``, ``u`` of shape ``(m,)``.
    h : callable
        ``h(x) -> y`` of shape ``(p,)`` (a float when ``p == 1``).
    n, m, p : int
        State, input and output dimensions.
    f_jac : callable, optional
        ``f_jac(x, u) -> (A, B)``, the Jacobians ``∂f/∂x`` ``(n, n)`` and
        ``∂f/∂u`` ``(n, m)``.  Central finite differences when omitted.
    h_jac : callable, optional
        ``h_jac(x) -> C``, ``∂h/∂x`` of shape ``(p, n)``.  Central finite
        differences when omitted.
    name : str
        Used in messages.

    Raises
    ------
    DimensionError
        When a dimension is not a positive integer or a function is not callable.

    Examples
    --------
    >>> import numpy as np
    >>> from rhsc_nonlinear import NonlinearModel
    >>> mdl = NonlinearModel(lambda x, u: np.array([x[0] + 0.1 * x[1], x[1] + 0.1 * u[0]]),
    ...                      lambda x: x[0], n=2, m=1, p=1)
    >>> mdl.step([0.0, 1.0], [2.0]).tolist()
    [0.1, 1.2]
    >>> A, B = mdl.jacobians([0.0, 1.0], [2.0])
    >>> np.round(A, 6).tolist(), np.round(B, 6).tolist()
    ([[1.0, 0.1], [0.0, 1.0]], [[0.0], [0.1]])
    """

    f: Callable
    h: Callable
    n: int
    m: int
    p: int
    f_jac: Callable | None = None
    h_jac: Callable | None = None
    name: str = "model"

    def __post_init__(self) -> None:
        for dim in ("n", "m", "p"):
            v = getattr(self, dim)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise DimensionError(f"NonlinearModel.{dim} must be a positive integer, got {v!r}")
            object.__setattr__(self, dim, int(v))
        for fn in ("f", "h"):
            if not callable(getattr(self, fn)):
                raise DimensionError(
                    f"NonlinearModel.{fn} must be callable, got {getattr(self, fn)!r}"
                )
        for fn in ("f_jac", "h_jac"):
            v = getattr(self, fn)
            if v is not None and not callable(v):
                raise ArgumentTypeError(f"NonlinearModel.{fn} must be callable or None, got {v!r}")

    @property
    def analytic_derivatives(self) -> bool:
        """True when both ``f_jac`` and ``h_jac`` were given."""
        return self.f_jac is not None and self.h_jac is not None

    # -- evaluation with checks -------------------------------------------------------------------
    def step(self, x, u) -> np.ndarray:
        """``f(x, u)`` as a checked float vector of length ``n``.

        Raises
        ------
        DimensionError, NonFiniteError
            When ``f`` returns the wrong shape or NaN/inf (the message names the point).
        """
        x = np.asarray(x, dtype=float).reshape(self.n)
        u = np.asarray(u, dtype=float).reshape(self.m)
        try:
            return _checked(f"{self.name}: f(x, u)", self.f(x, u), self.n)
        except NonFiniteError as exc:
            raise NonFiniteError(f"{exc} at x = {x.tolist()}, u = {u.tolist()}") from None

    def output(self, x) -> np.ndarray:
        """``h(x)`` as a checked float vector of length ``p``."""
        x = np.asarray(x, dtype=float).reshape(self.n)
        try:
            return _checked(f"{self.name}: h(x)", self.h(x), self.p)
        except NonFiniteError as exc:
            raise NonFiniteError(f"{exc} at x = {x.tolist()}") from None

    def jacobians(self, x, u, *, x_scale=None, u_scale=None) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B) = (∂f/∂x, ∂f/∂u)`` at ``(x, u)``: ``f_jac`` or central differences.

        ``x_scale``, ``u_scale`` (positive, one entry per coordinate, default 1)
        are the typical sizes of the coordinates: the difference step of
        coordinate ``j`` is ``eps^(1/3) * max(scale_j, |z_j|)``.
        """
        x = np.asarray(x, dtype=float).reshape(self.n)
        u = np.asarray(u, dtype=float).reshape(self.m)
        if self.f_jac is not None:
            out = self.f_jac(x, u)
            if not (isinstance(out, (tuple, list)) and len(out) == 2):
                raise DimensionError(f"{self.name}: f_jac(x, u) must return a pair (A, B)")
            return (
                _as_matrix(f"{self.name}: f_jac A", out[0], (self.n, self.n)),
                _as_matrix(f"{self.name}: f_jac B", out[1], (self.n, self.m)),
            )
        z = np.concatenate([x, u])
        scale = None
        if x_scale is not None or u_scale is not None:
            scale = np.concatenate(
                [
                    np.ones(self.n) if x_scale is None else np.asarray(x_scale, dtype=float),
                    np.ones(self.m) if u_scale is None else np.asarray(u_scale, dtype=float),
                ]
            )
        J = self._central(lambda zz: self.step(zz[: self.n], zz[self.n :]), z, self.n, scale)
        return J[:, : self.n], J[:, self.n :]

    def output_jacobian(self, x) -> np.ndarray:
        """``C = ∂h/∂x`` at ``x``: ``h_jac`` or central differences."""
        x = np.asarray(x, dtype=float).reshape(self.n)
        if self.h_jac is not None:
            return _as_matrix(f"{self.name}: h_jac", self.h_jac(x), (self.p, self.n))
        return self._central(self.output, x, self.p)

    @staticmethod
    def _central(fun, z: np.ndarray, rows: int, scale=None) -> np.ndarray:
        J = np.empty((rows, z.size))
        for j in range(z.size):
            hj = _EPS3 * max(1.0 if scale is None else float(scale[j]), abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += hj
            zm[j] -= hj
            J[:, j] = (fun(zp) - fun(zm)) / (zp[j] - zm[j])
        return J

    def rollout(self, x0, U) -> np.ndarray:
        """States ``x_0 .. x_M`` (rows) under the inputs ``U`` (rows ``u_0 .. u_{M-1}``)."""
        U = np.asarray(U, dtype=float).reshape(-1, self.m)
        X = np.empty((U.shape[0] + 1, self.n))
        X[0] = np.asarray(x0, dtype=float).reshape(self.n)
        f, n, name = self.f, self.n, f"{self.name}: f(x, u)"
        for i, u in enumerate(U):
            try:
                X[i + 1] = _checked(name, f(X[i], u), n)
            except NonFiniteError as exc:
                raise NonFiniteError(f"{exc} at x = {X[i].tolist()}, u = {u.tolist()}") from None
        return X

    def check_derivatives(self, x, u) -> float:
        """Largest relative gap between the user's Jacobians and central differences at ``(x, u)``.

        The gap is ``max |J_user - J_fd| / max(1, max |J_fd|)`` over ``f_jac`` and
        ``h_jac``; 0.0 when no analytic Jacobians were given.  The controller
        raises :class:`~rhsc_nonlinear.errors.DerivativeError` when it exceeds
        its ``derivative_rtol`` setting at one of its sample points.
        """
        x = np.asarray(x, dtype=float).reshape(self.n)
        u = np.asarray(u, dtype=float).reshape(self.m)
        gaps = [0.0]
        if self.f_jac is not None:
            A, B = self.jacobians(x, u)
            J = self._central(
                lambda zz: self.step(zz[: self.n], zz[self.n :]), np.concatenate([x, u]), self.n
            )
            ref = np.hstack([A, B])
            gaps.append(float(np.max(np.abs(ref - J)) / max(1.0, float(np.max(np.abs(J))))))
        if self.h_jac is not None:
            C = self.output_jacobian(x)
            Cn = self._central(self.output, x, self.p)
            gaps.append(float(np.max(np.abs(C - Cn)) / max(1.0, float(np.max(np.abs(Cn))))))
        return max(gaps)
