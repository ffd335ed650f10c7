"""The exception hierarchy of the toolkit.

Every error raised on purpose by :mod:`invsets`, :mod:`rhsc_linear` and
:mod:`rhsc_nonlinear` derives from :class:`InvsetsError`, so a caller can catch
the whole family with one ``except``.  Each subclass also derives from the
built-in exception a Python user would expect (``ValueError`` for bad values,
``RuntimeError`` for algorithms that did not finish), so generic handlers keep
working.

A solver reporting that a problem is *infeasible* is not an error: it is a
status in a result object.  Exceptions are for input that cannot be processed
and for requests that cannot be honoured (the vertices of an unbounded set,
say).
"""

from __future__ import annotations

__all__ = [
    "InvsetsError",
    "DimensionError",
    "NonFiniteError",
    "EmptySetError",
    "UnboundedSetError",
    "NotConvergedError",
    "AssumptionError",
    "SolverError",
    "FormatError",
    "ParameterError",
    "ArgumentTypeError",
]


class InvsetsError(Exception):
    """Base class of every exception raised on purpose by this toolkit."""


class DimensionError(InvsetsError, ValueError):
    """Arrays of the wrong shape, or sets living in different spaces."""


class NonFiniteError(InvsetsError, ValueError):
    """NaN or infinite entries where finite numbers are required."""


class EmptySetError(InvsetsError, ValueError):
    """An operation needs a non-empty set and was given an empty one."""


class UnboundedSetError(InvsetsError, ValueError):
    """An operation needs a bounded set (a polytope) and was given an unbounded polyhedron."""


class NotConvergedError(InvsetsError, RuntimeError):
    """An iterative algorithm stopped at its iteration bound without meeting its stopping test."""


class AssumptionError(InvsetsError, ValueError):
    """A standing assumption of the theory does not hold (e.g. assumption 4.1 of the thesis)."""


class SolverError(InvsetsError, RuntimeError):
    """A numerical back end (LP, cddlib) failed in a way that no fallback could repair."""


class FormatError(InvsetsError, ValueError):
    """A file given to :func:`invsets.Polytope.load` is not in the documented format."""


class ParameterError(InvsetsError, ValueError):
    """An option outside its allowed values: a tolerance that is not a positive finite number, an
    iteration bound that is not a positive integer, a contraction factor outside (0, 1), an
    unknown method name."""


class ArgumentTypeError(DimensionError, TypeError):
    """An argument of the wrong kind: a list where a :class:`~invsets.Polytope` is needed, a
    dict where a result object is expected, a non-callable plant.

    It is a :class:`TypeError`, so generic handlers keep working, and a
    :class:`DimensionError` (the class the controller packages used for these mistakes before
    they shared one validator module), so ``except DimensionError`` keeps catching it.
    """
