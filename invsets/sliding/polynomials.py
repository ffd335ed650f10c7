"""The Schur polynomials of the sliding variables (4.6), (3.4): one implementation for both the
linear design (:class:`invsets.SlidingDesign`) and the nonlinear difference operators
(:class:`rhsc_nonlinear.DifferenceOperator`).

Coefficients are in **ascending** powers, ``(alpha_0, .., alpha_l)`` for
``sum_j alpha_j z^j`` (ascending time order of ``e_{k+j}``).
"""

from __future__ import annotations

import numpy as np

from ..errors import AssumptionError

__all__ = ["polynomial_roots", "is_schur", "polynomial_from_roots"]


def polynomial_roots(coeffs) -> np.ndarray:
    """Roots of ``sum_j coeffs[j] z^j`` (none for a constant)."""
    c = np.asarray(coeffs, dtype=float).ravel()
    return np.roots(c[::-1]) if c.size > 1 else np.zeros(0)


def is_schur(coeffs) -> bool:
    """All roots strictly inside the unit circle (a constant is Schur).

    >>> is_schur([-0.6, 1.0]), is_schur([0.5, -2.5, 1.0])
    (True, False)
    """
    r = polynomial_roots(coeffs)
    return bool(r.size == 0 or np.max(np.abs(r)) < 1.0)


def polynomial_from_roots(roots, sign: float = 1.0) -> list[float]:
    """Ascending coefficients of ``sign * prod_j (z - roots_j)`` (real, or conjugate pairs).

    >>> polynomial_from_roots([0.5, 0.2])
    [0.1, -0.7, 1.0]
    """
    roots = list(roots)
    coeffs = np.poly(np.asarray(roots, dtype=complex)) if len(roots) else np.array([1.0])
    if np.max(np.abs(np.imag(coeffs))) > 1e-12:
        raise AssumptionError(f"poles {roots} do not come in complex-conjugate pairs")
    return [float(sign) * float(v) for v in np.real(coeffs)[::-1]]
