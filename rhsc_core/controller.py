"""What every controller of both packages shares: immutability, the step signature, one
``with_settings``, the output map, and the last part of a step (streaks, the result).

A controller of :mod:`rhsc_linear` or :mod:`rhsc_nonlinear` is an immutable object built once
(its optimisation problem assembled once) whose

``step(x, r=None, *, u_prev=None, previous=None) -> StepResult``

solves one receding-horizon problem.  ``r`` is ``None`` (the controller's default reference), a
vector of ``p`` entries, or a preview window with one row per step from ``r_k`` on (controllers
that need one reference use its first row); ``u_prev`` is ``u(k-1)`` (rate bounds,
delta-input cost; other controllers check and ignore it); ``previous`` is the previous step's
:class:`~rhsc_core.StepResult` (warm start, fallback, streak count).  There is no hidden state.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from invsets.errors import DimensionError

from . import validate as V
from .fallback import Choice, FallbackPolicy, enforce_streak, next_streak
from .result import StepResult

__all__ = ["Controller"]


class Controller:
    """Base class of :class:`~rhsc_linear.TrackingRHSC`, :class:`~rhsc_linear.TrackingMPC`,
    :class:`~rhsc_nonlinear.RHSC` and :class:`~rhsc_nonlinear.DeltaInputMPC`.

    Subclasses set ``n, m, p``, ``settings`` (a frozen dataclass with ``replace``-able fields),
    ``fallback_policy`` and implement ``output(x)``, ``step(...)`` and
    ``_rebuild(settings, fallback_policy)``.
    """

    _frozen = False

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen", False):
            raise AttributeError(
                f"{type(self).__name__} is immutable; use with_settings() or build a new one"
            )
        object.__setattr__(self, name, value)

    def _freeze(self) -> None:
        self.__dict__["_frozen"] = True

    # -- settings --------------------------------------------------------------------------------
    def with_settings(self, settings=None, **changes):
        """The same controller (same model, sets and terminal set) with some settings changed.

        Keyword arguments are fields of the controller's settings class (``SolverSettings`` or
        ``NLPSettings``), plus ``fallback_policy=`` (a :class:`~rhsc_core.FallbackPolicy`).
        A whole settings object as ``settings`` (the former linear form) is still accepted with
        a :class:`DeprecationWarning`.
        """
        base = settings
        if base is not None:
            warnings.warn(
                "with_settings(settings=...) is deprecated; pass the fields to change, e.g. "
                "with_settings(max_iter=1)",
                DeprecationWarning,
                stacklevel=2,
            )
            V.instance("settings", base, type(self.settings))
        policy = changes.pop("fallback_policy", None)
        if policy is not None:
            V.instance("fallback_policy", policy, FallbackPolicy, "a rhsc_core.FallbackPolicy")
        settings = dataclasses.replace(base or self.settings, **changes)
        return self._rebuild(settings, policy or self.fallback_policy)

    def _rebuild(self, settings, fallback_policy):  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    @staticmethod
    def _policy(fallback_policy) -> FallbackPolicy:
        if fallback_policy is None:
            return FallbackPolicy()
        return V.instance(
            "fallback_policy", fallback_policy, FallbackPolicy, "a rhsc_core.FallbackPolicy"
        )

    # -- step helpers ------------------------------------------------------------------------------
    def output(self, x) -> np.ndarray:  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    def _previous(self, previous, M: int):
        """Check ``previous`` (a StepResult of a controller planning ``M`` steps) or ``None``."""
        if previous is None:
            return None
        V.instance("previous", previous, StepResult, "a rhsc_core.StepResult")
        if previous.x_pred.shape != (M + 1, self.n) or previous.u_pred.shape != (M, self.m):
            raise DimensionError(
                f"previous has a plan of shape {previous.x_pred.shape}/{previous.u_pred.shape}, "
                f"this controller plans {(M + 1, self.n)}/{(M, self.m)}: pass a result of the "
                "same controller"
            )
        return previous

    def _u_prev(self, u_prev, previous):
        if u_prev is not None:
            return V.vector("u_prev", u_prev, self.m)
        if previous is not None:
            return np.asarray(previous.u, dtype=float)
        return None

    def _result(self, choice: Choice, previous, **fields) -> StepResult:
        """The StepResult of a step whose plan ``choice`` selected; streak policy applied."""
        plan = choice.plan
        res = StepResult(
            u=plan.u[0],
            status=choice.status,
            fallback=choice.fallback,
            admissible=choice.admissible,
            cost=float(plan.cost),
            x_pred=plan.x,
            u_pred=plan.u,
            fallback_streak=next_streak(previous, choice.fallback),
            constraint_violation=float(plan.violation),
            **fields,
        )
        enforce_streak(self.fallback_policy, res, stacklevel=4)
        return res
