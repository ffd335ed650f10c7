"""Exceptions of the nonlinear RHSC layer, in the toolkit's hierarchy (:mod:`invsets.errors`).

Shapes and non-finite numbers raise :class:`invsets.errors.DimensionError` and
:class:`invsets.errors.NonFiniteError` directly; the two classes below refine
:class:`invsets.errors.AssumptionError` for the thesis' standing assumptions of
chapter 3.
"""

from __future__ import annotations

from invsets.errors import AssumptionError, InvsetsError

__all__ = ["RelativeDegreeError", "EquivalentControlError", "DerivativeError"]


class RelativeDegreeError(AssumptionError):
    """The model's relative degree does not match the difference operator (assumption 3.1/3.2).

    An operator with ``l + 1`` coefficients needs an output of relative degree
    ``d = l + 1``: ``e_{k+j}`` must not depend on the inputs for ``j <= l`` and
    ``e_{k+d}`` must depend on ``u_k`` everywhere in 𝒳 (section 3.2).
    """


class EquivalentControlError(AssumptionError):
    """No input in 𝒰 solves ``s_{k+1} = 0`` (3.14)/(3.34): the state is outside 𝒳ᵉᵠ (3.16)/(3.36)."""


class DerivativeError(InvsetsError, ValueError):
    """User-given Jacobians (``f_jac``, ``h_jac``) disagree with finite differences of ``f``, ``h``."""
