"""Solver settings of the controllers: one frozen dataclass, passed explicitly."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

import numpy as np

from invsets import _validate as check

from .errors import ConfigurationError

__all__ = ["SolverSettings", "BACKENDS"]

#: The four ways a controller can solve its QP (see :class:`SolverSettings`).
BACKENDS = ("clarabel", "daqp", "cvxpy", "cvxpy-rebuild")


@dataclass(frozen=True)
class SolverSettings:
    """How a controller solves its QP.

    Parameters
    ----------
    backend : {"clarabel", "daqp", "cvxpy", "cvxpy-rebuild"}
        ``"clarabel"`` (default): the QP is assembled once as sparse Clarabel
        data ``(P, q, A, b, cones)``; each step only the parameter-dependent
        vectors ``q`` and ``b`` are updated in the persistent solver
        (``DefaultSolver.update``) and solved.  ``"daqp"``: the same QP
        condensed once to the inputs (the states eliminated,
        :mod:`rhsc_linear.condensed`) and solved by the dual active-set solver
        DAQP in a persistent ``daqp.Model`` (proximal-point iterations for the
        semi-definite Hessians of (4.22)/(4.23)); the fastest back end for the
        horizons of the thesis (``benchmarks/results/rhsc_linear.md``).  Not the
        default: unscaled (2e-6 relative error where Clarabel's scaled QP has
        3e-9 on an input in units 10⁴ smaller), warm-started from the previous
        working set (identical runs agree to ~1e-10, not bit for bit) and no
        infeasibility certificate (``docs/tutorial_linear_rhsc.md`` section 7).  ``"cvxpy"``: the same problem
        written in cvxpy with ``Parameter`` objects, built once and re-solved
        through cvxpy's DPP fast path with Clarabel.  ``"cvxpy-rebuild"``: the
        naive baseline of the benchmark, which builds a fresh cvxpy problem
        with the measured state and reference as constants every step.
        All three solve the same optimisation problem.
    max_iter : int
        Clarabel's iteration limit (default 200); DAQP's ``iter_limit`` for
        ``"daqp"``.  ``max_iter=1`` makes every solve stop unsolved, which
        exercises the fallback.
    tol_gap_abs, tol_gap_rel, tol_feas : float
        Clarabel's stopping tolerances (defaults 1e-8); ``tol_feas`` is also
        DAQP's ``primal_tol`` on the unit-normalised rows.
    time_limit : float
        Clarabel's time limit per solve in seconds (default: none).
    check_tol : float
        A solution reported as solved is accepted only if it violates no QP
        constraint by more than ``check_tol`` (default 1e-6); the same
        threshold decides whether a fallback plan is ``admissible``.

    Examples
    --------
    >>> from rhsc_linear import SolverSettings
    >>> SolverSettings().backend, SolverSettings(max_iter=1).max_iter
    ('clarabel', 1)
    >>> SolverSettings().replace(backend="cvxpy").backend
    'cvxpy'
    """

    backend: str = "clarabel"
    max_iter: int = 200
    tol_gap_abs: float = 1e-8
    tol_gap_rel: float = 1e-8
    tol_feas: float = 1e-8
    time_limit: float = math.inf
    check_tol: float = 1e-6

    def __post_init__(self) -> None:
        err = ConfigurationError
        check.choice(self.backend, "SolverSettings.backend", BACKENDS, error=err)
        # stored as plain int / float (numpy scalars and fractions are accepted and converted)
        object.__setattr__(
            self, "max_iter", check.positive_int(self.max_iter, "SolverSettings.max_iter", error=err)
        )
        for name in ("tol_gap_abs", "tol_gap_rel", "tol_feas", "check_tol"):
            v = check.positive_float(getattr(self, name), f"SolverSettings.{name}", error=err)
            object.__setattr__(self, name, v)
        tl = self.time_limit
        if isinstance(tl, (bool, np.bool_)) or not isinstance(tl, numbers.Real) or not float(tl) > 0:
            raise ConfigurationError(
                f"SolverSettings.time_limit must be > 0 (math.inf for none), "
                f"got {self.time_limit!r}"
            )
        object.__setattr__(self, "time_limit", float(tl))  # numpy scalars stored as float

    def replace(self, **changes) -> SolverSettings:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)

    def clarabel(self):
        """The ``clarabel.DefaultSettings`` (quiet; presolve off, so data can be updated)."""
        import clarabel

        s = clarabel.DefaultSettings()
        s.verbose = False
        s.presolve_enable = False
        s.max_iter = self.max_iter
        s.tol_gap_abs = self.tol_gap_abs
        s.tol_gap_rel = self.tol_gap_rel
        s.tol_feas = self.tol_feas
        s.time_limit = self.time_limit
        return s

    def cvxpy_options(self) -> dict:
        """Keyword arguments for ``Problem.solve(solver="CLARABEL", **options)``."""
        opts = dict(
            max_iter=self.max_iter,
            tol_gap_abs=self.tol_gap_abs,
            tol_gap_rel=self.tol_gap_rel,
            tol_feas=self.tol_feas,
        )
        if math.isfinite(self.time_limit):
            opts["time_limit"] = self.time_limit
        return opts
