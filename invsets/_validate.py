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

from .errors import ParameterError

__all__ = ["nonneg_float", "positive_float", "positive_int", "nonneg_int", "open_unit", "choice"]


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
