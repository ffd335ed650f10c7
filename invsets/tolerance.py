"""The one tolerance policy of the toolkit.

All geometric decisions (is a point inside, is a row redundant, is a set
empty, are two sets equal) compare a *normalised* residual with a threshold.
Inequality rows are scaled to unit Euclidean norm before any comparison, so
the residual ``a_i x - b_i`` is a signed distance to the hyperplane.  The
threshold is ``atol + rtol * scale`` where ``scale`` is the magnitude of the
quantity being compared (``|b_i|`` for a row), see :meth:`Tolerance.bound`.

Every public function that makes such a decision takes ``tol=`` (a
:class:`Tolerance`, a float that sets both ``atol`` and ``rtol``, or ``None``
for :data:`DEFAULT_TOL`).

>>> from invsets import Tolerance, DEFAULT_TOL
>>> DEFAULT_TOL
Tolerance(atol=1e-09, rtol=1e-09)
>>> Tolerance(atol=1e-6, rtol=1e-3).bound(10.0)
0.010001
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ArgumentTypeError, NonFiniteError

__all__ = ["Tolerance", "DEFAULT_TOL", "as_tolerance"]


@dataclass(frozen=True)
class Tolerance:
    """Absolute and relative tolerance for geometric decisions.

    Parameters
    ----------
    atol : float
        Absolute part of the threshold, in the units of normalised rows
        (a distance).  Default ``1e-9``.
    rtol : float
        Relative part, multiplied by the magnitude of the compared quantity.
        Default ``1e-9``.
    """

    atol: float = 1e-9
    rtol: float = 1e-9

    def __post_init__(self) -> None:
        for name in ("atol", "rtol"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise NonFiniteError(
                    f"Tolerance.{name} must be a finite number >= 0, got {value!r}"
                )

    def bound(self, scale=0.0):
        """Threshold ``atol + rtol * |scale|`` (works elementwise on numpy arrays)."""
        return self.atol + self.rtol * abs(scale)


DEFAULT_TOL = Tolerance()


def as_tolerance(tol: Tolerance | float | None) -> Tolerance:
    """Normalise the ``tol=`` argument of public functions.

    ``None`` gives :data:`DEFAULT_TOL`; a number ``t`` gives
    ``Tolerance(atol=t, rtol=t)``; a :class:`Tolerance` is returned unchanged.
    """
    if tol is None:
        return DEFAULT_TOL
    if isinstance(tol, Tolerance):
        return tol
    if isinstance(tol, (int, float)) and not isinstance(tol, bool):
        return Tolerance(atol=float(tol), rtol=float(tol))
    raise ArgumentTypeError(f"tol must be a Tolerance, a float or None, got {type(tol).__name__}")
