"""Diagnostics of the invariant-set iterations: :class:`InvariantSetInfo`, the
:class:`FiniteDeterminationWarning` and its message (:func:`_warning_text`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._spectral import _fmt_eigs


class FiniteDeterminationWarning(UserWarning):
    """The MPI iteration stopped on its tolerance, not on exact finite determination."""


@dataclass(frozen=True)
class InvariantSetInfo:
    """Diagnostics of an invariant-set iteration.

    Attributes
    ----------
    converged : bool
        The stopping test was met (possibly only up to ``tol``).
    reason : str
        ``"finitely determined"`` (the last step's rows were all redundant
        without tolerance), ``"tolerance"`` (some were redundant only up to
        ``tol``), ``"empty"`` (the set became empty), or ``"max_iter"``.
    iterations : int
        Number of steps ``k = 1, 2, ...`` run, each adding the rows of
        ``F A^k x <= ...``.  The step that finds nothing left to add counts, so a
        finitely determined iteration that stops at step ``k`` has
        ``O_{k-1} = O_k``: its determinedness index is ``k - 1``
        (:attr:`determinedness_index`).
    max_violation : float
        When converged: the largest amount by which a row dropped as redundant
        still cut the set (``<= tol``; ``<= 1e-10`` for an exact stop); it
        bounds how far ``A x + c`` can leave the set for ``x`` in it.  A
        negative value ``-d`` means that no dropped row cut the set: each was
        redundant with a margin of at least ``d``.  With ``reason ==
        "max_iter"``: the largest cut of the last step.
    unit_eigenvalues : tuple of complex
        Eigenvalues of ``A`` of modulus 1 (within ``1e-9``).
    unstable_eigenvalues : tuple of complex
        Eigenvalues of ``A`` of modulus ``> 1 + 1e-9``.
    n_lps : int
        LPs solved.
    facets_per_iteration : tuple of int
        Number of rows of the set after each step.
    tol, contraction, exact : as passed.
    """

    converged: bool
    reason: str
    iterations: int
    max_violation: float
    unit_eigenvalues: tuple
    n_lps: int
    facets_per_iteration: tuple = field(repr=False)
    tol: float = 0.0
    contraction: float | None = None
    exact: bool = False
    unstable_eigenvalues: tuple = ()

    @property
    def exactly_invariant(self) -> bool:
        """True when the iteration stopped without using the tolerance.

        With ``exact=True`` this is a proof (rational arithmetic throughout).  In floating point
        it says that no row was dropped with a cut above the LP accuracy (1e-10): the set is then
        invariant up to rounding, and :func:`invsets.certify_invariance` of its float
        H-representation can still fail by about 1e-16.  For a certified set use ``exact=True``
        (with ``contraction=`` where A has eigenvalues of modulus 1)."""
        return self.reason == "finitely determined"

    @property
    def determinedness_index(self) -> int | None:
        """The smallest ``t`` with ``O_t = O_{t+1}`` (then ``O_t`` is the MPI set), i.e.
        ``iterations - 1``, when the iteration was finitely determined; ``None`` otherwise.

        >>> import numpy as np
        >>> from invsets import Polytope, max_positive_invariant
        >>> _, inf = max_positive_invariant(0.5 * np.eye(2), Polytope.box([-1, -1], [1, 1]), info=True)
        >>> inf.iterations, inf.determinedness_index   # the box itself is invariant: t* = 0
        (1, 0)
        """
        return self.iterations - 1 if self.reason == "finitely determined" else None


def _face_distance(P) -> float:
    """The size a violation is compared with in the warning: the smallest distance from the
    Chebyshev centre of ``P`` to its facets (its inradius), or nan when it has none."""
    try:
        _, r = P.chebyshev_center()
    except Exception:  # noqa: BLE001 - empty, unbounded or degenerate: no relative figure
        return float("nan")
    return float(r) if np.isfinite(r) and r > 0 else float("nan")


def _warning_text(inf, tol, exact, size=float("nan")) -> str:
    """The :class:`FiniteDeterminationWarning` message for a stop on the tolerance or the bound;
    ``size`` (the set's inradius) turns the violation into a relative figure when it is large."""
    v = inf.max_violation
    if inf.reason == "max_iter":
        bound = "" if exact else f" > tol={tol:g}"
        msg = (
            f"max_positive_invariant: no convergence after {inf.iterations} steps "
            f"(last step still cut the set by {v:.3g}{bound}); the result is an "
            "outer approximation of the MPI set, not invariant. "
        )
    elif v > 0:
        msg = (
            f"max_positive_invariant stopped on its tolerance after {inf.iterations} steps: the set is "
            f"invariant only up to about {v:.2g} (tol={tol:g}). "
        )
        if np.isfinite(size) and v > 1e-3 * size:
            # tol is a distance: against a small set it is a large error (a box of half-width
            # 1e-5 with tol=1e-6 was invariant only to 10 % of its size)
            msg += (f"That is {v / size:.1%} of the set's inradius ({size:.2g}): pass a smaller tol, "
                    "or rescale the problem. ")
    else:
        msg = (
            f"max_positive_invariant stopped after {inf.iterations} steps with no row dropped as redundant "
            f"cutting the set (largest cut {v + 0.0:.2g} <= 0), but with a margin within the numerical accuracy "
            f"(tol={tol:g}) of zero, so exact invariance is not claimed. "
        )
    unit, unstable = inf.unit_eigenvalues, inf.unstable_eigenvalues
    kinds = ([f"of modulus 1 ({_fmt_eigs(unit)})"] if unit else []) + (
        [f"of modulus > 1 ({_fmt_eigs(unstable)})"] if unstable else [])
    if kinds:
        msg += (f"A has eigenvalue(s) {' and '.join(kinds)}, so the exact MPI set is generally not "
                "finitely determined. ")
        if unstable or any(abs(e - 1.0) > 1e-7 for e in unit):
            msg += ("contraction= does not apply (it needs every eigenvalue other than 1 strictly inside "
                    "the unit circle).")
        elif inf.contraction is None:
            msg += "Pass contraction=λ<1 for an exactly invariant set."
    return msg.rstrip()
