"""The argument checks of both controller packages (one module; errors from :mod:`invsets.errors`).

Arrays are checked by :func:`invsets._validate.as_matrix` / :func:`~invsets._validate.as_vector`;
this module adds what controllers need: sets (:func:`polytope`, :func:`origin_interior`),
horizons, reference windows, the type checks of results and settings, and :class:`Rows`, the
normalised rows used to measure constraint violations.
"""

from __future__ import annotations

import numpy as np

from invsets import Polytope
from invsets import _validate as check
from invsets.errors import (
    ArgumentTypeError,
    AssumptionError,
    EmptySetError,
    NonFiniteError,
    DimensionError,
    UnboundedSetError,
)

from .errors import ConfigurationError

__all__ = [
    "matrix",
    "vector",
    "readonly",
    "polytope",
    "origin_interior",
    "horizon",
    "system",
    "instance",
    "reference_window",
    "Rows",
]

matrix = check.as_matrix
vector = check.as_vector
readonly = check.readonly


def instance(name: str, value, cls, what: str | None = None):
    """``value`` if it is a ``cls``; else :class:`~invsets.errors.ArgumentTypeError`."""
    if not isinstance(value, cls):
        what = what or cls.__name__
        raise ArgumentTypeError(f"{name} must be {what}, got {type(value).__name__}")
    return value


def polytope(name: str, P, n: int, bounded: bool = True) -> Polytope:
    """A non-empty :class:`~invsets.Polytope` in ``R^n`` (bounded unless ``bounded=False``)."""
    instance(name, P, Polytope, "an invsets.Polytope")
    if P.n != n:
        raise DimensionError(f"{name} must live in R^{n}, but it lives in R^{P.n}")
    if P.is_empty:
        raise EmptySetError(f"{name} is empty: no feasible point")
    if bounded and not P.is_bounded:
        raise UnboundedSetError(f"{name} must be bounded (a polytope)")
    return P


def origin_interior(name: str, P: Polytope) -> None:
    """Section 4.2.1: the origin must lie in the interior of 𝒳 and 𝒰."""
    Pm = P.minimal()
    if Pm.Ae.shape[0] or not np.all(np.asarray(Pm.b) > 0):
        raise AssumptionError(
            f"{name} must contain the origin in its interior (section 4.2.1); shift the "
            "coordinates so that the operating point is at 0"
        )


def system(A, B, C=None):
    """``(A, B, C)`` of ``x+ = A x + B u``, ``y = C x`` checked: ``A`` square, ``B`` and ``C``
    with one row / column per state (``C`` may be ``None``)."""
    A = matrix("A", A)
    n = A.shape[0]
    if A.shape != (n, n):
        raise DimensionError(f"A must be square, got shape {A.shape}")
    B = matrix("B", B)
    if B.shape[0] != n:
        raise DimensionError(f"B must have {n} rows (one per state), got shape {B.shape}")
    if C is not None:
        C = matrix("C", C)
        if C.shape[1] != n:
            raise DimensionError(f"C must have {n} columns (one per state), got shape {C.shape}")
    return A, B, C


def horizon(N, name: str = "the horizon N") -> int:
    """An integer ``N >= 1``."""
    return check.positive_int(N, name, error=ConfigurationError)


def reference_window(r, p: int, rows: int | None, default=None) -> np.ndarray:
    """Reference rows ``r_k .. r_{k+rows-1}`` of shape ``(rows, p)`` (all rows given for
    ``rows=None``).

    ``r`` is ``None`` (``default``, zeros if that is ``None`` too), a vector of ``p`` entries
    (constant), or a preview with one row per step (held at its last row beyond its end; a 1-D
    array is a preview when ``p == 1``).
    """
    if r is None:
        r = np.zeros(p) if default is None else default
    try:
        R = np.asarray(r, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(
            f"r must be numeric: a vector of {p} entries or rows of {p} ({exc})"
        ) from None
    if R.ndim == 0 or (R.ndim == 1 and R.size == p):
        R = R.reshape(1, p)
    elif R.ndim == 1 and p == 1:
        R = R.reshape(-1, 1)
    if R.ndim != 2 or R.shape[1] != p or R.shape[0] < 1:
        raise DimensionError(
            f"r must be a vector of {p} entries or a preview of shape (rows, {p}), "
            f"got shape {np.shape(r)}"
        )
    if not np.all(np.isfinite(R)):
        raise NonFiniteError("r contains NaN or inf")
    if rows is None:
        return R
    if R.shape[0] < rows:
        R = np.vstack([R, np.repeat(R[-1:], rows - R.shape[0], axis=0)])
    return R[:rows]


class Rows:
    """``{w : F w <= f, Fe w = fe}`` with unit-norm rows, for signed-distance violations."""

    def __init__(self, P: Polytope):
        P = P.minimal()
        A, b, Ae, be = (np.asarray(v, dtype=float) for v in (P.A, P.b, P.Ae, P.be))
        na = np.linalg.norm(A, axis=1)
        keep = na > 0
        A, b, na = A[keep], b[keep], na[keep]
        self.F, self.f = A / na[:, None], b / na
        ne = np.linalg.norm(Ae, axis=1) if Ae.shape[0] else np.zeros(0)
        ne[ne == 0] = 1.0
        self.Fe = Ae / ne[:, None] if Ae.shape[0] else Ae
        self.fe = be / ne if be.shape[0] else be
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
