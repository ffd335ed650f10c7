"""Input checks shared by the controllers and the simulator (errors from :mod:`invsets.errors`)."""

from __future__ import annotations

import numpy as np

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import (
    AssumptionError,
    DimensionError,
    EmptySetError,
    NonFiniteError,
    UnboundedSetError,
)

from .errors import ConfigurationError


def matrix(name, M, shape=None) -> np.ndarray:
    try:
        M = np.asarray(M, dtype=float)
    except (TypeError, ValueError):
        raise DimensionError(f"{name} must be a numeric matrix") from None
    if M.ndim < 2:
        M = np.atleast_2d(M)
    if M.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got an array of shape {M.shape}")
    if shape is not None and M.shape != tuple(shape):
        raise DimensionError(f"{name} must have shape {tuple(shape)}, got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise NonFiniteError(f"{name} contains NaN or inf")
    return M


def vector(name, v, size: int) -> np.ndarray:
    try:
        v = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise DimensionError(f"{name} must be a numeric vector of length {size}") from None
    if v.ndim == 0 and size == 1:
        v = v.reshape(1)
    if v.ndim != 1 or v.shape[0] != size:
        raise DimensionError(f"{name} must be a vector of length {size}, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise NonFiniteError(f"{name} contains NaN or inf: {v.tolist()}")
    return v


def horizon(N) -> int:
    return check.positive_int(N, "the horizon N", error=ConfigurationError)


def polytope(name, P, n: int, bounded: bool = True) -> Polytope:
    if not isinstance(P, Polytope):
        raise TypeError(f"{name} must be an invsets.Polytope, got {type(P).__name__}")
    if P.n != n:
        raise DimensionError(f"{name} must live in R^{n}, but it lives in R^{P.n}")
    if P.is_empty:
        raise EmptySetError(f"{name} is empty: no feasible point")
    if bounded and not P.is_bounded:
        raise UnboundedSetError(f"{name} must be bounded (a polytope)")
    return P


def origin_interior(name, P: Polytope) -> None:
    """Section 4.2.1: the origin must lie in the interior of 𝒳 and 𝒰."""
    Pm = P.minimal()
    if Pm.Ae.shape[0] or not np.all(np.asarray(Pm.b) > 0):
        raise AssumptionError(
            f"{name} must contain the origin in its interior (section 4.2.1); "
            "shift the coordinates "
            "so that the operating point is at 0"
        )


class Rows:
    """``{w : F w <= f, Fe w = fe}`` with unit-norm rows, for signed-distance violations."""

    def __init__(self, P: Polytope):
        P = P.minimal()
        A, b, Ae, be = (np.asarray(v, dtype=float) for v in (P.A, P.b, P.Ae, P.be))
        na = np.linalg.norm(A, axis=1)
        na[na == 0] = 1.0
        self.F, self.f = A / na[:, None], b / na
        ne = np.linalg.norm(Ae, axis=1) if Ae.shape[0] else np.zeros(0)
        ne[ne == 0] = 1.0
        self.Fe, self.fe = (
            (Ae / ne[:, None] if Ae.shape[0] else Ae),
            (be / ne if be.shape[0] else be),
        )
        self.polytope = P

    def violation(self, W) -> float:
        """Largest violation over the points given as rows of ``W`` (0 if all are inside)."""
        W = np.atleast_2d(W)
        v = 0.0
        if self.F.shape[0]:
            v = max(v, float(np.max(W @ self.F.T - self.f)))
        if self.Fe.shape[0]:
            v = max(v, float(np.max(np.abs(W @ self.Fe.T - self.fe))))
        return v
