"""Equivalent control (3.14), (3.34): the input with ``s_{k+1} = Ψ(f(x_k, u), r) = 0``.

Explicit when the user supplies it (the oscillator's (3.59)); otherwise by root
finding on ``s_{k+1}(u)``:

* SISO (``m == p == 1``): the interval 𝒰 = [lo, hi] is scanned on a grid for a
  sign change of ``s_{k+1}``, and :func:`scipy.optimize.brentq` refines the
  bracket closest to the initial guess.
* MIMO (``m == p``): :func:`scipy.optimize.root` (Powell hybrid, with the
  decoupling-matrix Jacobian ``∂s_{k+1}/∂u``) from the guess and from the
  Chebyshev centre and vertices of 𝒰.

A state at which no solution lies in 𝒰 is outside 𝒳ᵉᵠ (3.16)/(3.36); that is
:class:`~rhsc_nonlinear.errors.EquivalentControlError`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq, root

from invsets import Polytope
from invsets.errors import AssumptionError, DimensionError

from .errors import EquivalentControlError
from .sliding import SlidingSurface

__all__ = ["equivalent_control"]


def equivalent_control(
    surface: SlidingSurface,
    x,
    R1,
    U: Polytope,
    *,
    explicit: Callable | None = None,
    u_guess=None,
    tol: float = 1e-9,
    grid: int = 33,
) -> np.ndarray:
    """The equivalent control ``u_eq`` at ``x`` (3.14)/(3.34), inside 𝒰.

    Parameters
    ----------
    surface : SlidingSurface
    x : array_like, shape (n,)
    R1 : array_like
        References ``r_{k+1} .. r_{k+1+l}`` (rows) that ``s_{k+1}`` involves; one
        row (or a vector of length ``p``) for a constant reference.
    U : Polytope
        Input constraints 𝒰.
    explicit : callable, optional
        ``explicit(x, R1) -> u``, a closed form such as (3.59).  Its value is
        checked against 𝒰 (not re-solved).
    u_guess : array_like, optional
        Start of the root search (previous input); Chebyshev centre of 𝒰 by default.
    tol : float
        Membership tolerance for 𝒰 and residual tolerance ``|s_{k+1}| <= tol (1 + |Ψ scale|)``
        accepted from the MIMO root finder.
    grid : int
        Number of grid points of the SISO bracket scan.

    Returns
    -------
    numpy.ndarray, shape (m,)

    Raises
    ------
    EquivalentControlError
        When no ``u`` in 𝒰 solves ``s_{k+1} = 0``: ``x`` is outside 𝒳ᵉᵠ.
    AssumptionError
        Root finding with ``m != p`` (give ``explicit``).
    """
    mdl = surface.model
    x = np.asarray(x, dtype=float).reshape(mdl.n)
    R1 = surface._window(R1)
    if explicit is not None:
        u = explicit_value(explicit, x, R1, mdl.m)
        if not np.all(np.isfinite(u)):
            raise EquivalentControlError(
                f"the explicit equivalent control is not finite at x = {x.tolist()}"
            )
        if not U.contains(u, tol):
            raise EquivalentControlError(
                f"u_eq = {np.round(u, 9).tolist()} at x = {np.round(x, 9).tolist()} lies outside U: "
                "x is not in X_eq (3.16)"
            )
        return u
    if mdl.m != mdl.p:
        raise AssumptionError(
            f"root finding for (3.34) needs a square system (m = p), got m = {mdl.m}, p = {mdl.p}; "
            "pass the equivalent control explicitly"
        )
    if mdl.m == 1:
        return _siso(surface, x, R1, U, u_guess, tol, grid)
    return _mimo(surface, x, R1, U, u_guess, tol)


def explicit_value(explicit: Callable, x, R1, m: int) -> np.ndarray:
    """``explicit(x, R1)`` as a float vector of ``m`` entries (NaN/inf are left to the caller).

    Raises
    ------
    DimensionError
        When it returns ``None``, something non-numeric, or the wrong number of entries.
    """
    v = explicit(x, R1)
    if v is None:
        raise DimensionError(
            f"equivalent_control(x, R1) returned None at x = {np.asarray(x).tolist()}; "
            f"it must return the input u ({m} entries)"
        )
    try:
        u = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"equivalent_control(x, R1) must return numbers ({exc})") from None
    if u.size != m:
        raise DimensionError(
            f"equivalent_control(x, R1) must return {m} entries (one per input), "
            f"got shape {u.shape} at x = {np.asarray(x).tolist()}"
        )
    return u.reshape(m)


def _siso(surface, x, R1, U, u_guess, tol, grid) -> np.ndarray:
    V = U.vertices[:, 0]
    lo, hi = float(V.min()), float(V.max())

    def g(u: float) -> float:
        return float(surface.next_sliding(x, np.array([u]), R1)[0])

    us = np.linspace(lo, hi, max(int(grid), 2))
    gs = np.array([g(u) for u in us])
    zero = np.flatnonzero(gs == 0.0)
    brackets = np.flatnonzero(np.sign(gs[:-1]) * np.sign(gs[1:]) < 0)
    target = float(
        np.mean([lo, hi]) if u_guess is None else np.asarray(u_guess, dtype=float).ravel()[0]
    )
    candidates = [float(us[i]) for i in zero]
    if brackets.size:
        i = brackets[np.argmin(np.abs(0.5 * (us[brackets] + us[brackets + 1]) - target))]
        candidates.append(brentq(g, us[i], us[i + 1], xtol=1e-14, rtol=4 * np.finfo(float).eps))
    if not candidates:
        raise EquivalentControlError(
            f"no u in U = [{lo:g}, {hi:g}] solves s_{{k+1}} = 0 (3.14) at x = {np.round(x, 9).tolist()}: "
            f"s_{{k+1}} ranges over [{gs.min():.6g}, {gs.max():.6g}] on U, so x is outside X_eq (3.16)"
        )
    u = min(candidates, key=lambda c: abs(c - target))
    return np.array([u])


def _mimo(surface, x, R1, U, u_guess, tol) -> np.ndarray:
    mdl = surface.model
    c, _ = U.chebyshev_center()
    starts = [np.asarray(c, dtype=float)]
    if u_guess is not None:
        starts.insert(0, np.asarray(u_guess, dtype=float).reshape(mdl.m))
    if U.is_bounded:
        starts.extend(U.vertices)

    def fun(u):
        s, D = surface.next_sliding_and_input_jacobian(x, u, R1)
        return s, D

    best = None
    for u0 in starts:
        sol = root(fun, u0, jac=True, method="hybr", options={"xtol": 1e-13})
        s = fun(sol.x)[0]
        res = float(np.max(np.abs(s)))
        if res <= tol * (1.0 + float(np.max(np.abs(sol.x)))):
            if U.contains(sol.x, tol):
                return np.array(sol.x, dtype=float)
            best = sol.x if best is None else best
    where = (
        f"the root u = {np.round(best, 9).tolist()} lies outside U"
        if best is not None
        else "root finding did not converge from the centre or the vertices of U"
    )
    raise EquivalentControlError(
        f"no u in U solves s_{{k+1}} = 0 (3.34) at x = {np.round(x, 9).tolist()}: {where}; "
        "x is outside X_eq (3.36)"
    )
