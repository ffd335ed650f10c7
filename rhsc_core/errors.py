"""Errors and warnings of the controller platform, in the toolkit's hierarchy (:mod:`invsets.errors`).

Everything else the controllers raise on purpose comes from :mod:`invsets.errors`
(``DimensionError``, ``ArgumentTypeError``, ``NonFiniteError``, ``AssumptionError``,
``EmptySetError``, ``UnboundedSetError``, ``ParameterError``).
"""

from __future__ import annotations

from invsets.errors import InvsetsError, ParameterError

__all__ = [
    "ConfigurationError",
    "FallbackStreakError",
    "FallbackStreakWarning",
    "TerminalSetWarning",
]


class ConfigurationError(ParameterError):
    """A keyword argument or setting has a value outside its documented range.

    Examples: ``N=0``, ``formulation="big"``, ``SolverSettings(max_iter=0)``,
    ``FallbackPolicy(warn_after=0)``.  A subclass of :class:`invsets.errors.ParameterError`,
    so ``except ParameterError`` catches it too.
    """


class FallbackStreakError(InvsetsError, RuntimeError):
    """More consecutive steps fell back than :attr:`FallbackPolicy.max_streak` allows.

    Attributes
    ----------
    result : rhsc_core.StepResult
        The step that exceeded the cap (its plan is the fallback plan).
    """

    def __init__(self, message: str, result=None):
        super().__init__(message)
        self.result = result


class FallbackStreakWarning(UserWarning):
    """Several consecutive steps applied the fallback plan: the inputs come from an old plan."""


class TerminalSetWarning(UserWarning):
    """A terminal set that may not serve its purpose: not invariant under the closed loop the
    controller assumes (measured violation in the message), or used for a reference it was not
    built for."""
