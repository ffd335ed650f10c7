"""Sets of the nonlinear regulation case (thesis section 3.3.1).

For ``x+ = f(x, u)`` with equivalent control ``u_eq(x)`` solving
``Ψ(f(x, u_eq), r) = 0`` (3.14), the equivalent dynamics ``f_eq`` (3.15) are
valid in

    ``𝒳ᵉᵠ = {x in X : u_eq(x) exists and lies in U}``                    (3.16)

which is in general not a polytope.  The terminal set 𝒮 (3.17) is the MPI set
of ``f_eq`` in 𝒳ᵉᵠ and 𝒮̄ (3.18) its intersection with the sliding surface
``Ψ(x, r) = 0``.

Polyhedral inner approximation (:func:`convex_inner_approximation`): when
𝒳ᵉᵠ is **convex** (this must be established for the system at hand; for the
oscillator of section 3.5 see :func:`invsets.examples.oscillator_sets`), the
convex hull of finitely many of its points lies inside it.  The points are
found on rays from an interior point: along each ray the membership interval
is ``[0, t*]`` (convexity), ``t*`` is bracketed by bisection on the exact
indicator, and the inner end of the final bracket -- a point at which the
indicator was evaluated and found true -- is kept.  Hence every vertex of the
result is a verified member and the hull is contained in 𝒳ᵉᵠ.  The error is
``O(h^2)`` in the angular spacing ``h`` of the rays for a smooth boundary.
Any MPI set computed inside the inner approximation is invariant and
constraint-admissible for the true system, hence contained in the true 𝒮.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import _validate as check
from ..errors import DimensionError, EmptySetError
from ..geometry.polytope import Polytope

__all__ = ["convex_inner_approximation", "sliding_surface_set"]


def _directions(n: int, k: int, rng) -> np.ndarray:
    if n == 1:
        return np.array([[1.0], [-1.0]])
    if n == 2:
        t = np.linspace(0.0, 2 * np.pi, k, endpoint=False)
        return np.column_stack([np.cos(t), np.sin(t)])
    D = rng.standard_normal((k, n))
    D = np.vstack([D, np.eye(n), -np.eye(n)])
    return D / np.linalg.norm(D, axis=1)[:, None]


def convex_inner_approximation(indicator: Callable[[np.ndarray], bool], X: Polytope, center,
                               n_directions: int = 256, rel_precision: float = 1e-12,
                               seed: int = 0) -> Polytope:
    """Polytope inside the convex set ``{x in X : indicator(x)}`` (see the module docstring).

    Parameters
    ----------
    indicator : callable
        ``indicator(x) -> bool`` for one point ``x``; the exact membership test.
    X : Polytope
        A bounded polytope containing the set.
    center : array_like
        A point with ``indicator(center)`` true and inside ``X``.
    n_directions : int
        Number of rays (evenly spaced in 2-D, random plus ± unit vectors otherwise), an
        integer ``>= 1``.
    rel_precision : float
        Bisection stops when the bracket is shorter than this times the ray length
        (a number in (0, 1)), or when it can no longer be halved in floating point.
    seed : int
        Seed of the random directions (``n >= 3``).

    Returns
    -------
    Polytope
        ``conv`` of verified member points: contained in the set when it is convex.

    Raises
    ------
    ParameterError
        ``n_directions`` or ``rel_precision`` outside the values allowed above.
    """
    fn = "convex_inner_approximation"
    n_directions = check.positive_int(n_directions, "n_directions", func=fn)
    rel_precision = check.open_unit(rel_precision, "rel_precision", func=fn, hint=" (default 1e-12)")
    c = np.asarray(center, dtype=float).ravel()
    if c.shape != (X.n,):
        raise DimensionError(f"center must have length {X.n}")
    if not X.is_bounded:
        raise DimensionError("convex_inner_approximation needs a bounded X")
    if not (X.contains(c) and indicator(c)):
        raise EmptySetError("convex_inner_approximation: the center is not a member of the set")
    can = X._canon()
    pts = [c]
    for d in _directions(X.n, n_directions, np.random.default_rng(seed)):
        ad = can.A @ d
        with np.errstate(divide="ignore"):
            tx = np.min(np.where(ad > 1e-15, (can.b - can.A @ c) / ad, np.inf))
        lo, hi = 0.0, float(tx)
        if indicator(c + hi * d) and X.contains(c + hi * d):
            pts.append(c + hi * d)
            continue
        while hi - lo > rel_precision * max(tx, 1e-300):
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:  # adjacent floats: the bracket cannot shrink any more
                break
            if indicator(c + mid * d):
                lo = mid
            else:
                hi = mid
        p = c + lo * d
        if indicator(p) and X.contains(p):
            pts.append(p)
    return Polytope.from_vertices(np.array(pts))


def sliding_surface_set(S: Polytope, psi_row, psi_offset) -> Polytope:
    """``𝒮̄ = 𝒮 ∩ {x : psi_row @ x = psi_offset}`` (3.18) for an affine sliding surface ``Ψ``."""
    g = np.atleast_2d(np.asarray(psi_row, dtype=float))
    h = np.atleast_1d(np.asarray(psi_offset, dtype=float))
    if g.shape[1] != S.n or g.shape[0] != h.shape[0]:
        raise DimensionError(f"psi_row must have {S.n} columns and match psi_offset")
    return (S & Polytope(np.zeros((0, S.n)), np.zeros(0), g, h)).minimal()
