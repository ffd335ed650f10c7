"""The one error class :mod:`rhsc_linear` adds to the hierarchy of :mod:`invsets.errors`.

Everything else this package raises on purpose comes from :mod:`invsets.errors`
(``DimensionError``, ``NonFiniteError``, ``AssumptionError``, ``EmptySetError``,
``UnboundedSetError``); all of them derive from :class:`invsets.InvsetsError`.
"""

from __future__ import annotations

from invsets.errors import ParameterError

__all__ = ["ConfigurationError"]


class ConfigurationError(ParameterError):
    """A keyword argument or setting has a value outside its documented range.

    Examples: ``N=0``, ``formulation="big"``, ``SolverSettings(max_iter=0)``,
    ``SolverSettings(check_tol=nan)``.  It is the :class:`invsets.errors.ParameterError`
    of this package (a subclass), so ``except ParameterError`` catches it too.
    """
