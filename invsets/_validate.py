"""Checks of option values (tolerances, iteration bounds, factors, method names), shared by
:mod:`invsets`, :mod:`rhsc_linear` and :mod:`rhsc_nonlinear`.

Each check returns the value in its canonical type (``float`` or ``int``) or raises
:class:`invsets.errors.ParameterError` (or the subclass given as ``error=``) with a message
that names the function, the parameter, the value received and what is allowed.  Booleans are
never accepted as numbers (``True`` is an ``int`` in Python, but ``tol=True`` is a mistake).
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .errors import DimensionError, NonFiniteError, ParameterError

__all__ = [
    "nonneg_float",
    "positive_float",
    "positive_int",
    "nonneg_int",
    "open_unit",
    "choice",
    "readonly",
    "as_matrix",
    "as_vector",
]


def _where(func: str | None, name: str) -> str:
    return f"{func}: {name}" if func else name


def _real(value, name, func, allowed, error, hint=""):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r} ({type(value).__name__}){hint}")
    v = float(value)
    if not math.isfinite(v):
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r}{hint}")
    return v


def nonneg_float(value, name: str = "tol", *, func: str | None = None, hint: str = "",
                 error=ParameterError) -> float:
    """A finite real number ``>= 0`` as a float."""
    allowed = "a finite number >= 0"
    v = _real(value, name, func, allowed, error, hint)
    if v < 0:
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r}{hint}")
    return v


def positive_float(value, name: str = "tol", *, func: str | None = None, hint: str = "",
                   error=ParameterError) -> float:
    """A finite real number ``> 0`` as a float."""
    allowed = "a finite number > 0"
    v = _real(value, name, func, allowed, error, hint)
    if not v > 0:
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r}{hint}")
    return v


def positive_int(value, name: str = "max_iter", *, func: str | None = None, error=ParameterError) -> int:
    """An integer ``>= 1`` (a Python or numpy integer, not a float or a bool) as an int."""
    return _int(value, name, func, 1, error)


def nonneg_int(value, name: str = "N", *, func: str | None = None, error=ParameterError) -> int:
    """An integer ``>= 0`` (a Python or numpy integer, not a float or a bool) as an int."""
    return _int(value, name, func, 0, error)


def _int(value, name, func, minimum, error):
    allowed = f"an integer >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r} ({type(value).__name__})")
    if value < minimum:
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r}")
    return int(value)


def open_unit(value, name: str = "contraction", *, func: str | None = None, hint: str = "",
              error=ParameterError) -> float:
    """A real number strictly between 0 and 1 as a float."""
    allowed = "a number strictly between 0 and 1"
    v = _real(value, name, func, allowed, error, hint)
    if not 0.0 < v < 1.0:
        raise error(f"{_where(func, name)} must be {allowed}, got {value!r}{hint}")
    return v


def choice(value, name: str, choices, *, func: str | None = None, error=ParameterError):
    """One of the strings ``choices``."""
    if not (isinstance(value, str) and value in choices):
        raise error(f"{_where(func, name)} must be one of {tuple(choices)}, got {value!r}")
    return value


# -- arrays: the one set of array checks of the toolkit (rhsc_core.validate builds on these) ------


def readonly(a, dtype=float):
    """A read-only copy of ``a`` as an array (``None`` stays ``None``)."""
    if a is None:
        return None
    a = np.array(a, dtype=dtype, copy=True)
    a.setflags(write=False)
    return a


def _finite(a: np.ndarray) -> bool:
    """All entries finite (a sum is the cheap test for small arrays; confirmed elementwise)."""
    return math.isfinite(float(a.sum())) or bool(np.isfinite(a).all())


def _numeric(name, value, what):
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"{name} must be numeric: {what} ({exc})") from None


def as_matrix(name: str, M, shape=None) -> np.ndarray:
    """``M`` as a finite 2-D float array, of ``shape`` if given.

    Scalars and vectors become one-row matrices; a vector with as many entries as a required
    ``(k, 1)`` or ``(1, k)`` shape is reshaped to it.  Raises :class:`DimensionError` for
    non-numeric input and wrong shapes, :class:`NonFiniteError` for NaN or inf.
    """
    a = _numeric(name, M, "a matrix")
    if shape is not None:
        shape = tuple(int(s) for s in shape)
        if a.shape != shape and a.ndim <= 2 and a.size == shape[0] * shape[1] and 1 in shape:
            a = a.reshape(shape)
    if a.ndim < 2:
        a = np.atleast_2d(a)
    if a.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got an array of shape {a.shape}")
    if shape is not None and a.shape != shape:
        raise DimensionError(f"{name} must have shape {shape}, got {a.shape}")
    if not _finite(a):
        raise NonFiniteError(f"{name} contains NaN or inf")
    return a


def as_vector(name: str, v, size: int) -> np.ndarray:
    """``v`` as a finite float vector of length ``size`` (a scalar when ``size == 1``, a row or
    column matrix of ``size`` entries are accepted)."""
    a = _numeric(name, v, f"a vector of length {size}")
    if a.ndim == 0 and size == 1:
        a = a.reshape(1)
    elif a.ndim == 2 and 1 in a.shape:
        a = a.ravel()
    if a.shape != (size,):
        raise DimensionError(f"{name} must be a vector of length {size}, got shape {a.shape}")
    if not _finite(a):
        raise NonFiniteError(f"{name} contains NaN or inf: {a.tolist()}")
    return a
