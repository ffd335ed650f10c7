"""Checks of a user's terminal set against the closed loop the controller assumes.

A terminal set serves its purpose (persistent feasibility, theorems 3.1, 4.1, 4.2) only if it
is positively invariant under the terminal dynamics and admissible for the constraints there:

* linear controllers -- an affine map ``w+ = A_cl w`` with constraints ``M_i w ∈ P_i``
  ((4.11) for 𝒯 with ``A_eq`` of (4.10); (4.16) for 𝒮̄ with ``A + B K̄``; (2.26) for the
  tracking MPC).  :func:`check_linear` certifies invariance exactly with
  :func:`invsets.certify_invariance` (vertices in rational arithmetic) and measures the
  admissibility at the vertices: an exact verdict, with the worst violation in floating point;
* the nonlinear RHSC -- ``x+ = f(x, u_eq(x, r))`` with ``u_eq ∈ 𝒰`` (3.14), (3.17).  No exact
  test exists for a general ``f``; :func:`check_sampled` evaluates the map at the vertices of
  the set, at its Chebyshev centre and at points sampled uniformly inside it (fixed seed), and
  reports the worst distance of an image outside the set.  A clean sampled check is evidence,
  not a proof.

Both return a :class:`TerminalCheck`; the controllers raise or warn (``terminal_check=``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from invsets import Polytope, certify_invariance
from invsets.errors import AssumptionError, InvsetsError

from .errors import ConfigurationError, TerminalSetWarning
from .validate import Rows

__all__ = ["TerminalCheck", "check_linear", "check_sampled", "TERMINAL_CHECKS", "report"]

#: Values of the controllers' ``terminal_check=`` option.
TERMINAL_CHECKS = ("raise", "warn", "off")


@dataclass(frozen=True)
class TerminalCheck:
    """The outcome of a terminal-set check.

    Attributes
    ----------
    invariance_violation : float
        Largest distance (unit-normalised rows) of an image ``A_cl w`` or ``f(x, u_eq)`` outside
        the set, over the vertices (linear) or the sample points (nonlinear); ``inf`` where the
        terminal law does not exist (no ``u_eq`` in 𝒰).
    constraint_violation : float
        Largest violation of the constraints the terminal law must respect in the set.
    method : str
        ``"exact certificate"`` or ``"sampled (k points)"``.
    certified : bool
        The exact certificate proved invariance (always ``False`` for sampled checks).
    worst_point : ndarray or None
        A point of the set where the largest violation occurs.
    tol : float
        The tolerance the verdict used.
    """

    invariance_violation: float
    constraint_violation: float
    method: str
    certified: bool
    worst_point: np.ndarray | None
    tol: float

    @property
    def ok(self) -> bool:
        return max(self.invariance_violation, self.constraint_violation) <= self.tol

    def describe(self, what: str) -> str:
        pt = "" if self.worst_point is None else f" (worst at {np.round(self.worst_point, 6).tolist()})"
        return (
            f"{what} is not invariant under the closed loop the controller assumes: largest "
            f"violation {self.invariance_violation:.3g} of invariance and "
            f"{self.constraint_violation:.3g} of the constraints{pt}, by {self.method}, "
            f"tolerance {self.tol:g}"
        )


def check_linear(P: Polytope, A_cl, constraints, tol: float) -> TerminalCheck:
    """Exact invariance of ``P`` under ``w+ = A_cl w`` and admissibility ``M w ∈ Q`` at its vertices.

    ``constraints`` is a sequence of ``(M, Q)`` pairs (``Q`` a Polytope).
    """
    cert = certify_invariance(P, np.asarray(A_cl, dtype=float))
    V = np.asarray(P.vertices, dtype=float)
    worst_c, worst_pt = 0.0, None
    for M, Q in constraints:
        rows = Rows(Q)
        img = V @ np.asarray(M, dtype=float).T
        for i, w in enumerate(img):
            v = rows.violation(w)
            if v > worst_c:
                worst_c, worst_pt = v, V[i]
    inv = float(cert.max_violation) if math.isfinite(cert.max_violation) else math.inf
    if inv > worst_c and V.shape[0]:
        img = V @ np.asarray(A_cl, dtype=float).T
        own = Rows(P)
        worst_pt = V[int(np.argmax([own.violation(w) for w in img]))]
    return TerminalCheck(max(inv, 0.0), worst_c, "exact certificate", bool(cert.invariant), worst_pt, tol)


def check_sampled(P: Polytope, step: Callable, samples: int, tol: float, seed: int = 0) -> TerminalCheck:
    """Sampled invariance of ``P`` under ``x+ = step(x)`` (vertices, centre, uniform samples).

    ``step(x)`` returns ``(x_next, constraint_violation)``, the second the violation of the
    constraints by the terminal law at ``x`` (e.g. the distance of ``u_eq`` from 𝒰).  It may
    raise an error of the toolkit (no terminal law at ``x``): that point counts as an infinite
    violation.
    """
    pts = [np.asarray(P.vertices, dtype=float)]
    c, _ = P.chebyshev_center()
    pts.append(np.asarray(c, dtype=float).reshape(1, -1))
    pts.append(_uniform(P, samples, seed))
    pts = np.vstack(pts)
    own = Rows(P)
    worst, worst_c, worst_pt = 0.0, 0.0, None
    for x in pts:
        try:
            xn, cv = step(x)
            xn = np.asarray(xn, dtype=float)
            v = own.violation(xn) if np.all(np.isfinite(xn)) else math.inf
        except InvsetsError:
            v, cv = math.inf, math.inf
        if max(v, cv) > max(worst, worst_c):
            worst_pt = x
        worst, worst_c = max(worst, v), max(worst_c, float(cv))
    return TerminalCheck(worst, worst_c, f"sampled ({pts.shape[0]} points)", False, worst_pt, tol)


def _uniform(P: Polytope, count: int, seed: int) -> np.ndarray:
    """``count`` points of ``P`` by rejection from its bounding box (fixed seed)."""
    V = np.asarray(P.vertices, dtype=float)
    lo, hi = V.min(axis=0), V.max(axis=0)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(50):
        cand = rng.uniform(lo, hi, size=(4 * count, P.n))
        out.extend(cand[P.contains(cand)])
        if len(out) >= count:
            break
    return np.array(out[:count]).reshape(-1, P.n)


def report(check: TerminalCheck, mode: str, what: str) -> None:
    """Raise (``mode="raise"``) or warn (``"warn"``) when ``check`` failed."""
    if mode not in TERMINAL_CHECKS:
        raise ConfigurationError(f"terminal_check must be one of {TERMINAL_CHECKS}, got {mode!r}")
    if check.ok or mode == "off":
        return
    msg = check.describe(what) + (
        "; pass a terminal set computed for this controller (the default), or "
        "terminal_check='warn'/'off' to use it anyway"
    )
    if mode == "raise":
        raise AssumptionError(msg)
    warnings.warn(msg, TerminalSetWarning, stacklevel=4)
