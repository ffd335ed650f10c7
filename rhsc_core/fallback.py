"""The one fallback engine of both controller packages: which plan a step applies, and streaks.

Every controller step ends the same way.  The solver returns a point (or nothing) and a status;
the controller knows a *fallback plan*: the previous plan shifted by one step and completed by
the terminal law ((4.8)/(4.13) for RHSC, the LQR of (2.22) for the tracking MPC) or by the
equivalent control (3.33) for the nonlinear RHSC.  When the previous plan was admissible and the
model is exact, the fallback plan is admissible and its cost is lower than the previous optimum
(theorems 3.1, 4.1, 4.2, (3.30)), which is why it is the certified substitute for a failed solve.
:func:`select_plan` makes the choice by one rule for both packages:

1. The solver's point is applied when the solver claims a solution (status ``"optimal"`` or
   ``"suboptimal"``), the point passes the feasibility check, and (when the controller asks for
   the comparison, as the nonlinear ones do: local solvers) it costs no more than the fallback
   plan.  A converged point that fails the check or costs more is reported ``"suboptimal"``.
2. Otherwise the fallback plan is applied when it is admissible.  Within a streak (from the
   second consecutive failure on, under the default policy) a feasible point of a solver that
   did not converge (its last iterate at an iteration or time limit) replaces it when it costs
   no more than the fallback plan: it is equally admissible, keeps the cost decrease of the
   stability proofs, and is computed from the current state, whereas the fallback plan's
   inputs were planned steps ago.
3. Without an admissible fallback plan a feasible solver point is applied.
4. When neither is admissible, the plan with the smaller violation is applied and the step is
   reported ``admissible=False``.

Streaks: consecutive fallbacks apply inputs planned steps ago (open loop).  Each step carries
``fallback_streak``; :class:`FallbackPolicy` warns (:class:`FallbackStreakWarning`) when a
streak reaches ``warn_after`` and, when ``max_streak`` is set, raises
:class:`FallbackStreakError` once a streak exceeds it.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from invsets import _validate as check

from . import status as S
from .errors import ConfigurationError, FallbackStreakError, FallbackStreakWarning

__all__ = [
    "FallbackPolicy",
    "Plan",
    "Choice",
    "select_plan",
    "streak_before",
    "next_streak",
    "enforce_streak",
]


@dataclass(frozen=True)
class FallbackPolicy:
    """What a controller does when its solver does not deliver an optimal plan.

    Parameters
    ----------
    iterate_after : int or None
        After this many consecutive fallbacks, a step whose solver stopped without converging
        (iteration/time limit, failure) applies the solver's last point instead of the fallback
        plan when that point is feasible and costs no more (default 1: the first failure applies
        the certified fallback plan, the following ones a fresher feasible iterate when there is
        one).  ``None`` always applies the fallback plan.
    warn_after : int or None
        Emit one :class:`~rhsc_core.FallbackStreakWarning` when this many consecutive steps
        applied the fallback plan (default 5; ``None`` never warns).
    max_streak : int or None
        Raise :class:`~rhsc_core.FallbackStreakError` when more than this many consecutive steps
        would apply the fallback plan (default ``None``: no cap).  :func:`rhsc_core.simulate`
        attaches the steps run so far to the error (``partial``).

    Examples
    --------
    >>> from rhsc_core import FallbackPolicy
    >>> FallbackPolicy()
    FallbackPolicy(iterate_after=1, warn_after=5, max_streak=None)
    """

    iterate_after: int | None = 1
    warn_after: int | None = 5
    max_streak: int | None = None

    def __post_init__(self):
        v = self.iterate_after
        if v is not None:
            v = check.nonneg_int(v, "FallbackPolicy.iterate_after", error=ConfigurationError)
            object.__setattr__(self, "iterate_after", v)
        for name in ("warn_after", "max_streak"):
            v = getattr(self, name)
            if v is not None:
                v = check.positive_int(v, f"FallbackPolicy.{name}", error=ConfigurationError)
                object.__setattr__(self, name, v)


@dataclass(frozen=True)
class Plan:
    """A candidate plan: predicted states and inputs, auxiliary variables, cost, violation."""

    x: np.ndarray
    u: np.ndarray
    aux: np.ndarray
    cost: float
    violation: float

    def admissible(self, tol: float) -> bool:
        return bool(math.isfinite(self.cost) and self.violation <= tol)


@dataclass(frozen=True)
class Choice:
    """The outcome of :func:`select_plan`."""

    plan: Plan
    status: str
    fallback: bool
    admissible: bool
    note: str
    candidate: Plan | None


def select_plan(
    status: str,
    solution: Plan | None,
    candidate: Plan | Callable[[], Plan | None] | None,
    *,
    tol: float,
    policy: FallbackPolicy,
    compare_costs: bool,
    cost_rtol: float = 1e-9,
    streak: int = 0,
) -> Choice:
    """Choose the plan a step applies (rules 1-4 of :mod:`rhsc_core.fallback`).

    Parameters
    ----------
    status : str
        The solver's outcome in the vocabulary of :mod:`rhsc_core.status`.
    solution : Plan or None
        The solver's point (``None`` when it returned none).
    candidate : Plan, callable returning a Plan, or None
        The fallback plan, or a function that builds it (called only when needed).
    tol : float
        Feasibility tolerance of the check.
    policy : FallbackPolicy
    compare_costs : bool
        Rule 1's cost comparison (local solvers); convex QPs skip it.
    streak : int
        Consecutive fallbacks before this step (``previous.fallback_streak``).
    """
    sol_ok = solution is not None and solution.admissible(tol)
    converged = status in S.CONVERGED
    cand_cache: list = []

    def cand() -> Plan | None:
        if not cand_cache:
            cand_cache.append(candidate() if callable(candidate) else candidate)
        return cand_cache[0]

    def no_costlier(a: Plan, b: Plan) -> bool:
        return a.cost <= b.cost * (1.0 + cost_rtol) + 1e-14

    if converged and sol_ok:
        c = cand() if compare_costs else None
        if c is None or not c.admissible(tol) or no_costlier(solution, c):
            return Choice(solution, status, False, True, "", c)
        return Choice(
            c,
            S.SUBOPTIMAL,
            True,
            True,
            f"the solver's point costs {solution.cost:.6g}, more than the fallback plan "
            f"({c.cost:.6g}), which was applied",
            c,
        )
    if converged:  # a claimed solution that fails the check
        status = S.SUBOPTIMAL
        why = (
            "the solver returned no point"
            if solution is None
            else f"the solver's point violates a constraint by {solution.violation:.3g}"
        )
    else:
        why = f"the solver stopped: {status}"
    c = cand()
    if c is not None and c.admissible(tol):
        fresh = policy.iterate_after is not None and streak >= policy.iterate_after
        if fresh and sol_ok and no_costlier(solution, c):
            return Choice(
                solution, status, False, True,
                f"{why}; after {streak} fallback(s) in a row its last point, feasible and no "
                "costlier than the fallback plan, was applied", c,
            )
        return Choice(c, status, True, True, f"{why}; the fallback plan was applied", c)
    if sol_ok:
        return Choice(solution, status, False, True, f"{why}; its point is feasible and was applied", c)
    options = [(p, fb) for p, fb in ((solution, False), (c, True)) if p is not None]
    if not options:
        raise RuntimeError("select_plan: neither a solver point nor a fallback plan")
    plan, fb = min(options, key=lambda o: (o[0].violation if math.isfinite(o[0].violation) else math.inf))
    return Choice(
        plan, status, fb, False,
        f"{why}; no admissible plan (least violation {plan.violation:.3g}, "
        f"{'fallback plan' if fb else 'solver point'} applied)", c,
    )


def streak_before(previous) -> int:
    """Consecutive fallbacks up to and including ``previous`` (0 without one)."""
    if previous is None or not bool(getattr(previous, "fallback", False)):
        return 0
    return int(getattr(previous, "fallback_streak", 1))


def next_streak(previous, fallback: bool) -> int:
    """``fallback_streak`` of a step: the previous streak plus one when it falls back, else 0."""
    return streak_before(previous) + 1 if fallback else 0


def enforce_streak(policy: FallbackPolicy, result, stacklevel: int = 3):
    """Apply the streak part of ``policy`` to a finished step (warn, or raise past the cap)."""
    k = result.fallback_streak
    if not k:
        return
    if policy.max_streak is not None and k > policy.max_streak:
        raise FallbackStreakError(
            f"{k} consecutive steps fell back (FallbackPolicy.max_streak = {policy.max_streak}); "
            f"last solver status {result.status!r} ({result.solver_status}): the applied inputs "
            f"were planned {k} steps ago. Give the solver more time or iterations, or check the "
            "model",
            result,
        )
    if policy.warn_after is not None and k == policy.warn_after:
        hint = (
            "the measured state is outside the feasible set of the problem (disturbances, noise "
            "or model error beyond what the sets allow?)"
            if result.status == S.INFEASIBLE
            else "raise the solver's time or iteration limit"
        )
        warnings.warn(
            f"{k} consecutive steps applied the fallback plan (last solver status "
            f"{result.status!r}: {result.solver_status}); the inputs come from a plan made {k} "
            f"steps ago: {hint}, or set FallbackPolicy(max_streak=...) to stop such runs",
            FallbackStreakWarning,
            stacklevel=stacklevel,
        )
